"""What stands of the model, element by element (bimnav.navigation.build_progress): the simulated robot
stands in the demo's hall in week 5 of its build series, where the north partitions stand and the south ones
are not yet built; every element it gives a verdict on has the state the week's file gives it (the oracle:
what the world was built from), the hall's own walls among them, and what a lidar cannot judge is said so.
The site keeps the states for the survey run's record."""

from __future__ import annotations

import json

import pytest
from shapely.geometry import box

from bimnav.building import Building, Space, Wall
from bimnav.geometry import Pose2D
from bimnav.ifc import load_building
from bimnav.navigation import Site, SiteStore
from bimnav.navigation.build_progress import BuildProgress, is_watched, judged
from bimnav.navigation.element_state import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED
from bimnav.sim import Simulator, as_built_world
from conftest import scans_standing_at
from small_buildings import STOREY

HALL = [(8.0, 10.5, 0.0), (13.0, 10.0, 1.0), (18.0, 11.0, 2.0), (24.0, 10.5, 3.0)]  # HALL CENTRAL, x 4-30, y 8-13


@pytest.fixture(scope="module")
def week5(tmp_path_factory):
    from bimnav.ifc.demo_schedule import write_scheduled_demo, write_week

    folder = tmp_path_factory.mktemp("week5")
    design = load_building(write_scheduled_demo(folder / "design.ifc"))
    truth = write_week(folder / "week-05.ifc", 5)
    return design, load_building(folder / "week-05.ifc"), {e["id"]: e["state"] for e in truth["elements"]}


SOUTH = [(8.0, 1.5, 0.0), (13.0, 1.5, 1.0), (18.0, 1.5, 2.0)]  # CORRIDOR SUD, along the curtain wall


def _observed(design, world, seed: int, poses=HALL):
    site = Site(design)
    grid = site.grid(design.storeys[0].id)
    progress = BuildProgress(site, grid)
    sim = Simulator(as_built_world(world, grid, band_m=site.robot.obstacle_band_m), Pose2D(*poses[0]),
                    robot=site.robot, seed=seed)
    for pose, scan in scans_standing_at(sim, poses, dwell_s=1.5):
        progress.observe(pose, scan, sim.time_s)
    return progress.states()


@pytest.mark.parametrize("seed", [0, 1])
def test_every_verdict_is_the_week_s_truth_and_the_hall_s_walls_are_judged(week5, seed):
    design, world, truth = week5
    states = _observed(design, world, seed)
    names = {w.id: w.name for w in design.walls}
    verdicts = {e: s["state"] for e, s in states.items() if s["state"] in (BUILT, NOT_BUILT)}
    assert all(truth[e] == state for e, state in verdicts.items()), \
        {names.get(e, e): (state, truth[e]) for e, state in verdicts.items() if truth[e] != state}
    by_name = {names[e]: s["state"] for e, s in states.items() if e in names}
    assert by_name["W-HALL-N"] == BUILT and by_name["W-HALL-S"] == NOT_BUILT  # CL.1 done; CL.2 a week late
    assert by_name["W-HALL-S-GLASS"] == NOT_JUDGED
    hall_n = next(s for e, s in states.items() if names.get(e) == "W-HALL-N")["evidence"]
    assert hall_n["bins_present"] >= 2 and hall_n["tolerance_m"] == 0.25


def test_a_mullion_is_seen_built_but_never_said_not_built(week5):
    design, world, truth = week5
    states = _observed(design, world, 0, SOUTH)
    mullions = {w.id for w in design.walls if w.kind.value == "curtain_mullion"}
    seen = {e: s["state"] for e, s in states.items() if e in mullions}
    assert NOT_BUILT not in seen.values() and BUILT in seen.values()
    assert all(states[e]["evidence"]["one_sided"] for e in mullions)
    assert all(truth[e] == BUILT for e, state in seen.items() if state == BUILT)
    # the south wall of the corridor, not yet built, is seen missing through its whole length
    south = next(w.id for w in design.walls if w.name == "W-SUD")
    assert states[south]["state"] == NOT_BUILT and truth[south] == NOT_BUILT


def test_what_a_lidar_cannot_judge_is_said_and_the_rest_is_watched(week5):
    design, _, _ = week5
    elements, not_judged = judged(design, design.storeys[0].id)
    assert {d.id for d in design.doors} <= set(not_judged) and {w.id for w in design.windows} <= set(not_judged)
    assert {c.id for c in design.columns} <= {e.id for e in elements}
    assert all(not w.is_glass for w in elements if hasattr(w, "is_glass"))
    assert is_watched(design) and not is_watched(load_building(design.source.replace("design", "week-05")))


def test_the_site_keeps_a_verdict_and_the_run_record_takes_the_states_seen_during_the_run(week5):
    design, _, _ = week5
    site = Site(design, store=SiteStore(":memory:"))
    site.record_element_state("old", None, BUILT, {}, 5.0)  # seen before the run
    site.record_element_state("w", None, BUILT, {"bins_present": 3}, 20.0)
    site.record_element_state("w", None, NOT_OBSERVED, {}, 30.0)  # a later look that shows nothing
    site.record_element_state("v", None, NOT_OBSERVED, {}, 30.0)
    site.record_element_state("v", None, NOT_BUILT, {"bins_absent": 2}, 40.0)
    assert site.element_states()["w"]["state"] == BUILT and site.element_states()["v"]["state"] == NOT_BUILT
    run = site.record_survey_run(10.0, 50.0, {"rooms": []})
    (record,) = [r["record"] for r in site.survey_runs() if r["run"] == run]
    assert json.loads(json.dumps(record))["element_states"].keys() == {"w", "v"}
    assert record["element_states"]["w"]["evidence"] == {"bins_present": 3}
    assert site.element_states() == {}  # the next run starts afresh


def _room(stub_m: float | None) -> Building:
    """A room 6 m by 4 m; with ``stub_m``, a stub that long (0.12 m thick) standing against its north wall."""
    walls = tuple(Wall(w, w, STOREY.id, box(*xy), 0.0, 3.0, ("Concrete",), False) for w, xy in (
        ("south", (-0.1, -0.1, 6.1, 0.1)), ("north", (-0.1, 3.9, 6.1, 4.1)),
        ("west", (-0.1, -0.1, 0.1, 4.1)), ("east", (5.9, -0.1, 6.1, 4.1))))
    if stub_m is not None:
        walls += (Wall("stub", "stub", STOREY.id, box(3.0, 3.9 - stub_m, 3.12, 3.9), 0.0, 3.0, ("Concrete",), False),)
    return Building("room", "IFC4", "-", (STOREY,), (Space("R", "1", "Room", STOREY.id, box(0.1, 0.1, 5.9, 3.9)),),
                    (), walls)


ROOM = [(1.5, 1.5, 0.5), (3.0, 1.2, 1.5), (4.5, 1.6, 2.5), (2.2, 2.6, 0.0), (4.0, 2.8, 3.0)]


@pytest.mark.parametrize(("stub_m", "seed"), [(0.39, 0), (0.39, 1), (0.55, 0)])
def test_a_stub_against_a_wall_is_judged_on_its_own_returns_not_the_wall_s(stub_m, seed):
    """Were a stub not built, the beams that hit it near the wall it abuts would return from that wall,
    within the tolerance of its face: they say nothing of it. The oracle is the world: with the stub, it is
    seen built or not observed; without it, it is never seen built (the shorter one, a single stretch, is
    seen through from enough poses to be said not built) while the wall behind it is seen built."""
    design = _room(stub_m)
    said = {}
    for built in (True, False):
        site = Site(design)
        grid = site.grid(STOREY.id)
        progress = BuildProgress(site, grid)
        world = as_built_world(_room(stub_m if built else None), grid, band_m=site.robot.obstacle_band_m)
        sim = Simulator(world, Pose2D(*ROOM[0]), robot=site.robot, seed=seed)
        for pose, scan in scans_standing_at(sim, ROOM, dwell_s=1.5):
            progress.observe(pose, scan, sim.time_s)
        states = progress.states()
        said[built] = states["stub"]["state"]
        assert states["north"]["state"] == BUILT
    assert said[True] in (BUILT, NOT_OBSERVED) and said[False] in (NOT_BUILT, NOT_OBSERVED)
    if stub_m < 0.5:  # one stretch, seen from every side
        assert (said[True], said[False]) == (BUILT, NOT_BUILT)


def _between(stub: bool, wall_a: bool, *, stub_first: bool) -> Building:
    """A room 8 m by 5 m crossed by a wall A from its west wall to x = 4.0 and a wall B from x = 4.0 to its
    east wall, 0.43 m further north; with ``stub``, the 0.55 m partition joining them (A's end under it, B's
    end against its east side), listed before or after the others (``stub_first``), as one stands in
    Office_A; with ``wall_a``, A."""
    walls = [Wall(w, w, STOREY.id, box(*xy), 0.0, 3.0, ("Concrete",), False) for w, xy in (
        ("south", (-0.1, -0.1, 8.1, 0.1)), ("north", (-0.1, 4.9, 8.1, 5.1)), ("west", (-0.1, -0.1, 0.1, 5.1)),
        ("east", (7.9, -0.1, 8.1, 5.1)), ("A", (0.1, 2.0, 4.0, 2.12)), ("B", (4.0, 2.55, 7.9, 2.67)))
        if w != "A" or wall_a]
    if stub:
        walls.insert(0 if stub_first else len(walls), Wall("stub", "stub", STOREY.id, box(3.88, 2.12, 4.0, 2.67),
                                                            0.0, 3.0, ("Concrete",), False))
    return Building("between", "IFC4", "-", (STOREY,), (Space("S", "1", "South", STOREY.id, box(0.1, 0.1, 7.9, 2.0)),
                                                        Space("N", "2", "North", STOREY.id, box(0.1, 2.67, 7.9, 4.9))),
                    (), tuple(walls))


# south-west of the stub, looking across where A should be at its west side; south-east, at its east side
BETWEEN = [(1.3, 0.5, 0.6), (1.6, 0.6, 0.6), (1.0, 0.8, 0.6), (1.9, 0.4, 0.7), (7.5, 0.4, 2.4), (7.2, 0.9, 2.4)]


def _stub_seen(stub_first: bool, built: bool, error: tuple[float, float]) -> dict:
    """What a survey from :data:`BETWEEN` says of the walls round the stub, the stub built or not and A not
    yet built, the pose estimate off by ``error``."""
    site = Site(_between(True, True, stub_first=stub_first))
    grid = site.grid(STOREY.id)
    progress = BuildProgress(site, grid)
    world = as_built_world(_between(built, False, stub_first=stub_first), grid, band_m=site.robot.obstacle_band_m)
    sim = Simulator(world, Pose2D(*BETWEEN[0]), robot=site.robot, seed=0)
    for pose, scan in scans_standing_at(sim, BETWEEN, dwell_s=1.0):
        progress.observe(Pose2D(pose.x_m + error[0], pose.y_m + error[1], pose.yaw_rad), scan, sim.time_s)
    return progress.states()


@pytest.fixture(scope="module")
def stub_between():
    return {(first, built): _stub_seen(first, built, (0.0, 0.0)) for first in (True, False) for built in (True, False)}


@pytest.mark.parametrize("stub_first", [True, False])
def test_a_stub_between_two_walls_is_judged_on_its_own_faces_whichever_the_model_lists_first(stub_between, stub_first):
    """Where the stub is not built, the beams through where it should be meet B's end right behind its west
    face, within the tolerance: they say nothing of it, whichever of the two the model lists first (the cells
    they share go to the first). The oracle is the world: the stub is said built where it stands and not
    built where it does not, A (not yet built) not built and B built; and the same beams returned from it either
    way."""
    for built in (True, False):
        states = stub_between[(stub_first, built)]
        assert states["stub"]["state"] == (BUILT if built else NOT_BUILT), states["stub"]
        assert (states["A"]["state"], states["B"]["state"]) == (NOT_BUILT, BUILT)
        other = stub_between[(not stub_first, built)]["stub"]["evidence"]
        assert states["stub"]["evidence"]["beams_returned"] == other["beams_returned"]


def test_a_stub_between_two_walls_is_never_seen_built_on_their_faces_at_the_pose_s_error():
    """The pose estimate 0.1 m off (within the tolerance): B's face near the corner it makes with the stub lands
    on the stub, where it is not built too; its returns do not make it built."""
    states = _stub_seen(True, False, (-0.1, -0.1))
    assert states["stub"]["state"] != BUILT and states["B"]["state"] == BUILT
