#!/usr/bin/env bash
# The whole test suite (tests/ and the docstring examples of src/bimnav): set up (with test
# dependencies), then run pytest with the arguments given.
#   bash scripts/test.sh                 everything (about 7 minutes on 2 cores)
#   bash scripts/test.sh -m "not slow"   without the end-to-end tests (missions, experiments, browser): ~2 minutes
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
exec .venv/bin/python -m pytest "$@"
