#!/usr/bin/env bash
# The main job: set up, then run `bimnav demo` on the built-in demo building.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/bimnav demo "$@"
