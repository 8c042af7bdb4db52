#!/usr/bin/env bash
# Every benchmark under benchmarks/, each a side-by-side table against a named peer (median and
# ratio per row); bench_scale.py also writes the log-log plot benchmarks/scale.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
# halp (Gallo's SBT in pure Python) is a peer of the benchmarks only: installed beside .venv, which holds
# exactly the test lock
peers="build/bench-peers"
[ -d "$peers/halp" ] || .venv/bin/python -m pip install -q --no-deps --target "$peers" "halp==1.0.0"
# PyVRP (the survey tour's peer) and vrplib, the one dependency of it the test lock lacks
[ -d "$peers/pyvrp" ] || .venv/bin/python -m pip install -q --no-deps --target "$peers" "pyvrp==0.14.1" "vrplib==2.2.0"
export PYTHONPATH="$PWD/$peers${PYTHONPATH:+:$PYTHONPATH}"
for bench in benchmarks/bench_*.py; do
    .venv/bin/python "$bench"
done
# bench_sim.py ran with the bridge in the loop (its default); the simulator alone too
.venv/bin/python benchmarks/bench_sim.py --localization truth
