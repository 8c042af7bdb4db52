"""How the reproduction report gives its figures (issue #20): each with N, a bootstrap 95 % interval
and the worst case; the first table against the paper; the study's sweep computed from its runs; a leg
that fails is not a finished run. Cheap: tiny inputs, the experiments themselves do the big runs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bimnav.experiments.report import headline, show, spread


def test_spread_gives_n_the_mean_a_bootstrap_interval_and_the_worst_case():
    rng = np.random.default_rng(3)
    data = rng.normal(10.0, 2.0, 400)
    s = spread(data, resamples=4000)
    # the oracle: for a large sample the bootstrap interval of the mean is the normal one, mean ± 1.96 sd/√n
    half = 1.96 * data.std(ddof=1) / math.sqrt(len(data))
    assert s["n"] == 400 and s["mean"] == pytest.approx(data.mean())
    assert s["low"] == pytest.approx(data.mean() - half, abs=0.15 * half)
    assert s["high"] == pytest.approx(data.mean() + half, abs=0.15 * half)
    assert s["worst"] == data.max() and spread(data, worst="min")["worst"] == data.min()
    assert spread(data) == spread(data)  # seeded: the same interval each time
    one = spread([4.0])
    assert (one["n"], one["low"], one["high"], one["worst"]) == (1, 4.0, 4.0, 4.0)
    assert spread([])["n"] == 0 and show(spread([])) == "– (N = 0)"
    assert show(spread([1.0, 1.0, 1.0]), 1, " s") == "1.0 s [1.0, 1.0], worst 1.0 s (N = 3)"
    with pytest.raises(ValueError):
        spread([1.0], worst="median")


def test_the_report_opens_with_every_number_beside_the_paper_and_counts_the_disagreements():
    from bimnav.experiments.runner import agreement_table

    summaries = {"glass": {"headline": [headline("Fig. 10 ratio", "lower", "0.2 [0.1, 0.3]", "yes")]},
                 "study": {"headline": [headline("Table 3 time", "−47 s", "+80 s", "no: semantic slower"),
                                        headline("Table 3 area", "+80.79 m²", "+0.3 m²", "partly: not significant")]}}
    table = agreement_table(summaries)
    first = table.splitlines()[0]
    assert "2 of 3" in first and "Table 3 time" in first and "Table 3 area" in first and "Fig. 10" not in first
    assert "| figure | paper | bimnav (95 % interval, worst, N) | agrees? |" in table
    assert table.count("\n| ") == 4  # the header and the three rows
    assert agreement_table({}) == ""


def test_table_1_over_seeds_agrees_with_the_paper_only_where_every_seed_beats_it():
    from bimnav.experiments.uwb import _headline, _table1_seeds

    def table(xs, ys):
        return _table1_seeds({s: {"mean_error_x_m": x, "mean_error_y_m": y} for s, (x, y) in enumerate(zip(xs, ys))})

    every = table([0.02, 0.03, 0.05], [0.04, 0.10, 0.11])  # the paper: x 0.119, y 0.115
    assert every["x"]["n"] == 3 and every["x"]["worst"] == 0.05 and every["seeds"] == [0, 1, 2]
    assert [r["agrees"] for r in _headline(every)] == ["yes: a smaller error than the paper's on every seed"] * 2
    assert "0.033 m [" in _headline(every)[0]["bimnav"] and "(N = 3)" in _headline(every)[0]["bimnav"]
    one_worse = table([0.02] * 9 + [0.2], [0.02] * 10)  # the mean's interval below 0.119, one seed above it
    assert [r["agrees"] for r in _headline(one_worse)] == ["partly: smaller on average, not on every seed",
                                                            "yes: a smaller error than the paper's on every seed"]
    missed = table([0.02, None], [0.03, None])  # a seed where no beacon was located
    assert _headline(missed)[0]["agrees"] == "no: no beacon located on 1 of 2 seeds"
    assert _headline(table([0.3, 0.4], [0.3, 0.4]))[1]["agrees"] == "no: not smaller than the paper's"


def _run(participant: int, mode: str, think: float, drive: float, mean: float, legs=()) -> dict:
    return {"participant": f"p{participant}", "mode": mode, "think_s": think, "drive_s": drive,
            "think_mean_s": mean, "completion_time_s": think + drive, "finished": True, "legs": list(legs)}


def test_the_study_sweep_moves_table_3_as_a_hand_computation_says():
    from bimnav.experiments.study_sim import OperatorModel, sensitivity

    def leg(crossed, noticed, t):
        return {"crossed": crossed, "noticed": noticed, "think_s": 0.0, "drive_s": t}

    # two operators; semantic thinks 30 s less and drives 100 s more than basic
    runs = [_run(0, "semantic", 50, 500, 4.0), _run(0, "basic", 80, 400, 4.0, [leg(True, True, 150), leg(True, False, 90)]),
            _run(1, "semantic", 70, 520, 5.0), _run(1, "basic", 100, 420, 5.0, [leg(True, False, 90), leg(False, False, 60)])]
    model = OperatorModel(notice_hazard_p=0.5, retry_p=0.25)
    sweep = sensitivity(runs, model)
    think = sweep["think_scale"]
    at = dict(zip(think["x"], think["y"]))
    assert at[1.0]["mean"] == pytest.approx(70.0)  # (−30 + 100), both operators
    assert at[2.0]["mean"] == pytest.approx(40.0)  # 2·(−30) + 100
    assert think["break_even"] == pytest.approx(100 / 30)
    retry = dict(zip(sweep["retry_p"]["x"], sweep["retry_p"]["y"]))
    # 0.75 more retry probability: 0.75 · 5 legs (four rooms and back) · 2 decisions · the operator's mean
    assert retry[1.0]["mean"] == pytest.approx(70.0 - 0.75 * 5 * 2 * 4.5)
    slip = dict(zip(sweep["semantic_slip_p"]["x"], sweep["semantic_slip_p"]["y"]))
    assert slip[0.5]["mean"] == pytest.approx(70.0 + 0.5 * 5 * 2 * 4.5)
    notice = sweep["notice_hazard_p"]
    assert notice["detour_extra_s"] == pytest.approx(150 - 90)  # noticed legs against direct ones
    at = dict(zip(notice["x"], notice["y"]))
    # operator 0: 2 crossing legs, 1 noticed; operator 1: 1 crossing, 0 noticed. At p = 1 basic gains
    # (2 − 1)·60 and (1 − 0)·60 s, so semantic − basic falls by 60 s for each
    assert at[1.0]["mean"] == pytest.approx(70.0 - 60.0)
    assert dict(zip(notice["x"], notice["crossing_runs"]))[0.5] == pytest.approx(((1 - 0.25) + (1 - 0.5)) / 2)


def test_a_leg_that_times_out_is_not_logged_as_a_finished_run(tmp_path, monkeypatch):
    """Two seconds of robot time a leg: at most 1.6 m at the Jackal's 0.8 m/s, and BUREAU 201 is some
    20 m from CORRIDOR OUEST, so no room is reached (the last leg, back to where it still stands, is)."""
    from bimnav.experiments import study_sim
    from bimnav.experiments.report import demo_model
    from bimnav.app.study import StudyLog, analyze, format_tables

    monkeypatch.setattr(study_sim, "TASK", dataclasses.replace(study_sim.TASK, limit_s=2.0))
    log = StudyLog()
    run = study_sim.operator_run(demo_model(tmp_path), "semantic", 0, log, seed=0, localization="truth")
    assert not run["finished"]
    assert [reason.split(":")[0] for reason in run["failed_legs"]] == list(study_sim.TASK.visit)
    assert all("FAILED" in reason for reason in run["failed_legs"])
    results = {row[4]: row[5] for row in log.rows if row[3] == "result"}
    assert "completion_time_s" not in results and results["failed_legs"] == len(study_sim.TASK.visit)
    rows = [dict(zip(("participant", "mode", "t_s", "kind", "name", "value"), row)) for row in log.rows]
    analysis = analyze(rows)
    assert analysis["runs"] == 0 and analysis["unfinished_runs"] == {"semantic": 1}
    assert "Runs not finished" in format_tables(analysis)


def test_a_replayed_round_trip_sees_what_its_path_passes_and_the_semantic_return_takes_another_way(tmp_path):
    from bimnav.experiments.coverage import replayed_round_trip
    from bimnav.experiments.report import demo_model
    from bimnav.app.twin import digital_twin
    from bimnav.navigation import Site
    from bimnav.navigation.cascade import plan_basic

    building = demo_model(tmp_path)
    basic = replayed_round_trip(building, "CORRIDOR OUEST", "CORRIDOR EST", "basic")
    semantic = replayed_round_trip(building, "CORRIDOR OUEST", "CORRIDOR EST", "semantic")
    # the oracle for A*: there and back is twice the one A* path between the two interior points, give or
    # take the start cell (the robot starts where it can turn, not at the interior point)
    site = Site(building)
    twin = digital_twin(site, building.space("CORRIDOR OUEST"), localization="truth")
    one_way = plan_basic(twin.runtime.obstacles.planning(keepout=False), twin.simulator.true_pose().xy,
                         building.space("CORRIDOR EST").interior_point).length_m
    assert basic["distance_m"] == pytest.approx(2 * one_way, rel=0.05)
    assert basic["return_new_rooms"] == []  # A* comes back the way it went
    assert semantic["return_new_rooms"]  # the semantic planner comes back through a room not seen
    free = float((~(twin.grid.occupied | twin.grid.unknown)).sum()) * twin.grid.frame.resolution_m ** 2
    for r in (basic, semantic):
        assert 0 < r["explored_area_m2"] <= free
        assert r["area_per_m"] == pytest.approx(r["explored_area_m2"] / r["distance_m"])
    assert semantic["return_new_area_m2"] > basic["return_new_area_m2"]


def test_the_report_is_assembled_from_its_sections_with_the_table_first(tmp_path):
    from bimnav.experiments.report import write_section
    from bimnav.experiments.runner import assemble

    write_section(tmp_path / "glass", "glass", "## Glass\n\n![a plot](glass.png)", {
        "headline": [headline("Fig. 10 ratio", "lower", "0.33", "yes")]}, paper="Fig. 10.")
    write_section(tmp_path / "study", "study", "## Study", {
        "headline": [headline("Table 3 time", "−47 s", "+83 s", "no: semantic slower")]}, paper="Tables 2–3.")
    write_section(tmp_path / "hazard", "hazard", "## Hazard", {}, paper="Fig. 11.")
    summaries = assemble(tmp_path, {"glass": 1.0, "study": 2.0, "hazard": 3.0})
    text = (tmp_path / "README.md").read_text()
    table, glass, study = text.index("| figure |"), text.index("## Glass"), text.index("## Study")
    assert table < glass < study  # the table first, the sections in the runner's order
    assert "1 of 2 reproduced numbers do not agree" in text and "Not in this table" in text and "hazard" in text
    assert "![a plot](glass/glass.png)" in text  # a section's pictures found from the report's folder
    assert summaries["study"]["headline"][0]["agrees"].startswith("no")


def test_the_storey_sweep_scores_each_goal_room_in_both_modes_and_draws_them(tmp_path):
    from bimnav.experiments.coverage import MIN_AREA_M2, _plot_storey, _storey_summary, storey_round_trips
    from bimnav.experiments.report import demo_model

    building = demo_model(tmp_path)
    start = building.space("CORRIDOR OUEST")
    pairs = storey_round_trips(building, start.id, goals=2)
    rooms = [s for s in building.spaces_on(start.storey or "") if s.id != start.id and s.area_m2 >= MIN_AREA_M2]
    assert [p["goal"] for p in pairs] == [s.label for s in rooms[:2]]
    summary = _storey_summary(pairs)
    scored = [p for p in pairs if p["basic"]["ok"] and p["semantic"]["ok"]]
    assert summary["scored"] == len(scored) and summary["area_per_m_gain"]["n"] == len(scored)
    gains = [p["semantic"]["area_per_m"] - p["basic"]["area_per_m"] for p in scored]
    assert summary["area_per_m_gain"]["mean"] == pytest.approx(np.mean(gains))
    assert summary["semantic_more_per_m"] == sum(g > 0 for g in gains)
    _plot_storey(pairs, tmp_path / "storey.png", "two goals")
    assert (tmp_path / "storey.png").read_bytes()[:4] == b"\x89PNG"


def _square(x: int) -> int:
    return x * x


def test_runs_spread_over_processes_come_back_in_order_and_as_a_single_process_computes_them(tmp_path):
    """Issue #20's 15 minutes: the experiments' independent runs go on every core; the report must not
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


def test_the_glass_section_says_which_of_the_bridge_and_the_fusing_ekf_is_lower_by_seed():
    from bimnav.experiments.glass import against_naive_text

    def summary(naive, bridge, naive_elsewhere=0.05, bridge_elsewhere=0.03):
        ratio = spread([b / n for n, b in zip(naive, bridge)])
        return {"naive": {"per_seed": [{"rmse_glass_m": v, "rmse_elsewhere_m": naive_elsewhere} for v in naive]},
                "bridge": {"per_seed": [{"rmse_glass_m": v, "rmse_elsewhere_m": bridge_elsewhere} for v in bridge]},
                "bridge_to_naive_glass_ratio": ratio}

    text = against_naive_text(summary([0.04, 0.05, 0.10], [0.06, 0.08, 0.05]))
    assert "lower of the two along the glass on 2 of 3 seeds: the paper's reason" in text
    assert text.endswith("away from the glass the bridge is the lower.")
    assert "1.20 [" in text and "worst 1.60 (N = 3)" in text  # the ratio: the mean of 1.5, 1.6, 0.5, and its worst
    bridge_lower = against_naive_text(summary([0.2, 0.3], [0.05, 0.06], 0.02, 0.03))
    assert "on 0 of 2 seeds;" in bridge_lower and "paper's reason" not in bridge_lower
    assert bridge_lower.endswith("the EKF is the lower too.")
