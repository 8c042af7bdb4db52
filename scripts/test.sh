#!/usr/bin/env bash
# The whole test suite: set up (with test dependencies), lint (ruff) and type-check (mypy), then run
# pytest (tests/ and the docstring examples of src/bimnav).
#   bash scripts/test.sh                 everything: the rest in parallel (pytest-xdist, one worker per
#                                        core) and beside it, in one process of its own, the tests that
#                                        run in real time or against the wall clock (marked serial: DDS,
#                                        the control rate), which the workers yield the processor to
#   bash scripts/test.sh -m "not slow"   pytest's own arguments: one process, as given (here without the
#                                        end-to-end tests: missions, experiments, browser, DDS)
set -euo pipefail
cd "$(dirname "$0")/.."
# Python's bytecode kept in __pycache__ (ignored by git): where the environment turns that off, every test
# worker and every command the tests start would compile bimnav's modules and the tests' afresh
unset PYTHONDONTWRITEBYTECODE
bash scripts/setup.sh test
.venv/bin/ruff check src tests benchmarks scripts
if [ "$#" -gt 0 ]; then
    .venv/bin/mypy
    exec .venv/bin/python -m pytest "$@"
fi
# one building cache (bimnav.ifc.cache) for the whole run, its parts and the commands they start: a
# model any of them read, the others open; not the user's cache
BIMNAV_CACHE_DIR="$(mktemp -d -t bimnav-test-cache-XXXXXX)"
export BIMNAV_CACHE_DIR
trap 'rm -rf "$BIMNAV_CACHE_DIR"' EXIT
# numba's kernels compiled into their caches, in two halves at once beside mypy: on a fresh checkout every
# test worker, and each of the first command-line runs the tests start, would compile them at once
.venv/bin/python scripts/warm_kernels.py missions &
warm_missions=$!
.venv/bin/python scripts/warm_kernels.py rest &
warm_rest=$!
status=0
.venv/bin/mypy || status=$?
wait "$warm_missions" || status=$?
wait "$warm_rest" || status=$?
[ "$status" -eq 0 ] || exit "$status"
# the tests marked serial run in real time (DDS, the control rate) and use about a third of a core: they
# run beside the rest, whose workers (one per core) yield the processor to them (nice 19); their report
# follows the parallel part's
serial_log="$(mktemp -t bimnav-serial-XXXXXX.log)"
.venv/bin/python -m pytest -m serial --durations=10 >"$serial_log" 2>&1 &
serial=$!
trap 'kill "$serial" 2>/dev/null || true; rm -rf "$BIMNAV_CACHE_DIR" "$serial_log"' EXIT
nice -n 19 .venv/bin/python -m pytest -m "not serial" --numprocesses=auto --maxprocesses=4 --maxschedchunk=2 --dist=loadgroup --durations=20 || status=$?
wait "$serial" || status=$?
cat "$serial_log"
exit "$status"
