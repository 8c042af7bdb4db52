#!/usr/bin/env bash
# Every benchmark under benchmarks/, each a side-by-side table against a named peer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
for bench in benchmarks/bench_*.py; do
    .venv/bin/python "$bench"
done
