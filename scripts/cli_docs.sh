#!/usr/bin/env bash
# Regenerate docs/cli.md from the parser (a test checks that it is current).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/python -c "from bimnav.cli import cli_reference; print(cli_reference(), end='')" > docs/cli.md
