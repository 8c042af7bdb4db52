"""The experiments' independent runs on several processes: in order, the same as on one, and gone
when the experiment is killed."""

from __future__ import annotations

import pytest


@pytest.mark.slow
def test_the_missions_section_is_the_same_on_two_processes_as_on_one(tmp_path):
    from bimnav.experiments import parallel
    from bimnav.experiments.missions import run_missions_experiment
    from bimnav.experiments.report import demo_model

    demo = demo_model(tmp_path)
    cases = [("demo", demo.name, demo)]
    alone = run_missions_experiment(tmp_path / "one", pairs=1, seeds=(0, 1), cases=cases)
    with parallel.workers(2):  # a run on each
        spread = run_missions_experiment(tmp_path / "two", pairs=1, seeds=(0, 1), cases=cases)
    assert spread == alone and alone["buildings"]["demo"]["runs"] == 2
    assert (tmp_path / "one" / "missions.md").read_text() == (tmp_path / "two" / "missions.md").read_text()


def _square(x: int) -> int:
    return x * x


def test_runs_spread_over_processes_come_back_in_order_and_as_a_single_process_computes_them(tmp_path):
    """The experiments' independent runs go on every core; the report must not
    change. Here the storey sweep's replayed round trips (cheap), in one process and in two."""
    from bimnav.experiments import parallel
    from bimnav.experiments.coverage import storey_round_trips
    from bimnav.experiments.report import demo_model

    assert parallel.pmap(_square, range(5)) == [0, 1, 4, 9, 16]  # no workers open: here, in order
    building = demo_model(tmp_path)
    start = building.space("CORRIDOR OUEST").id
    alone = storey_round_trips(building, start, goals=3)
    with parallel.workers(2) as count:
        assert count == 2 and parallel._pool is not None
        assert parallel.pmap(_square, range(7)) == [x * x for x in range(7)]
        with parallel.workers(2) as inner:  # an experiment inside `all`: the same processes
            assert inner == 2
        spread = storey_round_trips(building, start, goals=3)
    assert parallel._pool is None
    assert spread == alone and len(spread) == 3


def test_the_workers_end_when_the_experiment_is_killed(tmp_path):
    """A killed `bimnav experiment` (a test's timeout) must not leave its workers running its surveys."""
    import subprocess
    import sys
    import time

    script = tmp_path / "killed.py"
    script.write_text(
        "import os, pathlib, sys, threading, time\n"
        "from bimnav.experiments import parallel\n"
        "here = pathlib.Path(sys.argv[1])\n"
        "def run(x):\n"
        "    (here / f'{os.getpid()}.pid').touch()\n"
        "    while True:  # a run that never ends\n"
        "        time.sleep(1)\n"
        "def die():  # once both workers are on a run\n"
        "    while len(list(here.glob('*.pid'))) < 2:\n"
        "        time.sleep(0.05)\n"
        "    os._exit(1)\n"
        "if __name__ == '__main__':\n"
        "    with parallel.workers(2):\n"
        "        threading.Thread(target=die).start()\n"
        "        parallel.pmap(run, [1, 2])\n")
    with (tmp_path / "stderr").open("w") as stderr:  # no pipe an orphan could hold open
        out = subprocess.run([sys.executable, str(script), str(tmp_path)], stdout=subprocess.DEVNULL, stderr=stderr,
                             timeout=280)
    assert out.returncode == 1, (tmp_path / "stderr").read_text()
    workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(workers) == 2

    def alive(pid: int) -> bool:
        try:
            return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
        except FileNotFoundError:
            return False

    import os
    import signal

    try:
        for _ in range(1200):  # the SIGTERM comes as the parent goes; orphans would run their run for ever
            if not any(map(alive, workers)):
                break
            time.sleep(0.1)
        assert not any(map(alive, workers))
    finally:
        for pid in filter(alive, workers):
            os.kill(pid, signal.SIGKILL)
