#!/usr/bin/env bash
# Regenerate docs/cli.md from the parser (a test checks that it is current); docs/cli.md is replaced only
# when the reference was written whole.
set -euo pipefail
cd "$(dirname "$0")/.."
written="$(mktemp docs/cli.md.XXXXXX)"
trap 'rm -f "$written"' EXIT
.venv/bin/python -c "from bimnav.cli import cli_reference; print(cli_reference(), end='')" > "$written"
chmod 644 "$written"
mv "$written" docs/cli.md
