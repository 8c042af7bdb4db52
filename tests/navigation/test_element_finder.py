"""Newly seen elements, in the twin: the demo's boxes (not in the BIM) become elements of the site state
where the scenario put them, its walker never does, the planner's grid blocks them, and they are
cleared once the robot sees their place empty. The oracle is the scenario itself: the boxes' true
footprints and the walker's true position at each scan."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import wkt
from shapely.geometry import LineString, box

from bimnav.building import demo as layout
from bimnav.geometry import Pose2D
from bimnav.grid import planning_costs
from bimnav.navigation import GroundTruthPose, MissionRuntime, Site, SiteStore
from bimnav.navigation.element_finder import ElementFinder, ElementFinderConfig
from bimnav.sim import Simulator, build_world
from bimnav.sim.scenario import demo_world
from conftest import scans_standing_at

BOXES = {b.name: box(b.centre[0] - b.size_m[0] / 2, b.centre[1] - b.size_m[1] / 2, b.centre[0] + b.size_m[0] / 2,
                     b.centre[1] + b.size_m[1] / 2) for b in layout.SCENARIO.boxes}
(WALKER,) = layout.SCENARIO.walkers
WALKER_LINE = LineString([WALKER.a, WALKER.b])


def look(sim: Simulator, finder: ElementFinder, poses, *, dwell_s: float = 1.0) -> int:
    """Stand the robot at each pose for ``dwell_s``, giving the finder every new scan; returns how many
    scans had a return within 0.2 m of the walker's disc."""
    walker_seen = 0
    for pose, scan in scans_standing_at(sim, poses, dwell_s=dwell_s):
        finder.observe(pose, scan, scan.time_s)
        walker_seen += _sees_walker(pose, scan)
    return walker_seen


def _sees_walker(pose: Pose2D, scan) -> bool:
    wx, wy = WALKER.position(scan.time_s)
    ok = np.isfinite(scan.ranges_m)
    angles = scan.angles_rad[ok] + pose.yaw_rad
    xs, ys = pose.x_m + scan.ranges_m[ok] * np.cos(angles), pose.y_m + scan.ranges_m[ok] * np.sin(angles)
    return bool(np.any(np.hypot(xs - wx, ys - wy) < WALKER.radius_m + 0.2))


def elements(site: Site) -> list[dict]:
    return [e | {"footprint": wkt.loads(e["footprint_wkt"])} for e in site.new_elements()]


def assert_the_boxes_and_only_they(found: list[dict]) -> None:
    """One element per box, each on its box (within 4 cells: the twin rasterizes a box onto every cell it
    touches, the lidar's noise, the footprint's half cell), none elsewhere."""
    by_box = {name: [e for e in found if e["footprint"].intersects(true)] for name, true in BOXES.items()}
    assert all(len(matched) == 1 for matched in by_box.values()), by_box
    for name, (element,) in by_box.items():
        assert BOXES[name].buffer(0.2).contains(element["footprint"]), (name, element["footprint_wkt"])
        assert element["poses"] >= 3 and element["scans"] >= 8
    assert len(found) == len(BOXES)


def test_the_boxes_become_elements_the_walker_does_not_and_an_empty_place_clears_them(demo_building, tmp_path):
    site = Site(demo_building, store=SiteStore(tmp_path / "site.db"))
    grid = site.grid()
    sim = Simulator(demo_world(demo_building, grid), Pose2D(9.0, 4.0, math.pi / 2), seed=0)
    finder = ElementFinder(site, grid)
    free_before = ~grid.occupied.copy()
    look(sim, finder, [(x, 4.0, math.pi / 2) for x in (8.0, 8.5, 9.0, 9.5, 10.0)])  # in SALLE D'ESSAI
    walker_seen = look(sim, finder, [(37.5, 4.0 + 0.5 * i, 0.0) for i in range(24)] * 2, dwell_s=1.5)  # CORRIDOR EST
    assert walker_seen > 100  # the lidar did see the person, over and over
    found = elements(site)
    assert_the_boxes_and_only_they(found)
    assert not any(e["footprint"].distance(WALKER_LINE) < 1.5 for e in found)

    # the planner respects them: on the runtime's grid and on every grid the site hands out later
    radius_m = site.robot.inscribed_radius_m
    for blocked in (grid, Site(demo_building, store=SiteStore(tmp_path / "site.db")).grid()):
        costs = planning_costs(blocked, radius_m=radius_m, keepout=False)
        for e in found:
            centre = e["footprint"].centroid
            assert blocked.occupied[blocked.frame.to_cell(centre.x, centre.y)]
            assert not np.isfinite(costs[blocked.frame.to_cell(centre.x, centre.y)])

    # the boxes are taken away: the robot looks again and the elements, and their blocks, are gone
    clean = build_world(demo_building, Site(demo_building).grid())
    look(Simulator(clean, Pose2D(9.0, 4.0, math.pi / 2), seed=1), finder,
         [(x, 4.0, math.pi / 2) for x in (8.0, 8.5, 9.0, 9.5, 10.0)])
    assert site.new_elements() == [] and finder.elements == {}
    assert np.array_equal(~grid.occupied, free_before)


@pytest.mark.slow  # two whole missions
def test_missions_past_the_boxes_and_the_walker_find_the_boxes_only(demo_building):
    """The runtime's own finder, fed the scans at its pose estimate; its planning costs block what it found."""
    site = Site(demo_building)
    grid = site.grid()
    sim = Simulator(demo_world(demo_building, grid), Pose2D(2.0, 12.0, 0.0), seed=0)
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim), elements=ElementFinderConfig())
    seen = {"last": -1.0, "walker": 0}

    def record(r: MissionRuntime) -> None:
        scan = r.last_scan
        if scan is not None and scan.time_s > seen["last"]:
            seen["last"] = scan.time_s
            seen["walker"] += _sees_walker(sim.true_pose(), scan)

    for goal in ("SALLE D'ESSAI", "CORRIDOR EST"):
        runtime.move(goal)
        report = runtime.run(max_time_s=400, on_tick=record)
        assert report.outcome == "SUCCEEDED", report.reason
    assert seen["walker"] > 20
    found = elements(site)
    assert_the_boxes_and_only_they(found)
    assert sim.collisions == 0
    costs = runtime.planning.costs  # the mission's costs followed the site
    for e in found:
        centre = e["footprint"].centroid
        assert not np.isfinite(costs[grid.frame.to_cell(centre.x, centre.y)])


class _LooksAfresh(ElementFinder):
    """The finder with no memory of its last look: every look labels the evidence again."""

    def update(self, now_s: float) -> None:
        self._confirmed = None
        super().update(now_s)


def test_a_look_at_unchanged_evidence_records_what_a_fresh_look_would(demo_building, tmp_path):
    """The finder skips a look whose confirmed cells are those of the last one: scan for scan, the site's
    elements are those of a finder that looks afresh every time (the boxes found, grown, then cleared)."""
    records = {}
    for name, kind in (("skips", ElementFinder), ("afresh", _LooksAfresh)):
        site = Site(demo_building, store=SiteStore(tmp_path / f"{name}.db"))
        grid = site.grid()
        sim = Simulator(demo_world(demo_building, grid), Pose2D(9.0, 4.0, math.pi / 2), seed=0)
        finder = kind(site, grid)
        after = []
        for pose, scan in scans_standing_at(sim, [(x, 4.0, math.pi / 2) for x in (8.0, 8.5, 9.0, 9.5, 10.0)] * 2,
                                            dwell_s=1.0):
            finder.observe(pose, scan, scan.time_s)
            after.append(site.new_elements())
        clean = Simulator(build_world(demo_building, Site(demo_building).grid()), Pose2D(9.0, 4.0, math.pi / 2), seed=1)
        for pose, scan in scans_standing_at(clean, [(x, 4.0, math.pi / 2) for x in (8.0, 8.5, 9.0, 9.5, 10.0)],
                                            dwell_s=1.0):
            finder.observe(pose, scan, scan.time_s)
            after.append(site.new_elements())
        records[name] = after
    assert records["skips"] == records["afresh"]
    counts = [len(found) for found in records["afresh"]]
    assert max(counts) == len(BOXES) and counts[-1] == 0  # found, then cleared: the case is not empty


def test_an_earlier_run_s_elements_are_cleared_where_gone_and_kept_where_still_there(demo_building, tmp_path):
    """The site state holds two elements from an earlier run: one on BOX-HIGH (still there) and one where
    nothing stands now (the pallets taken away). A new finder, on the next run's grid, looks again."""
    state = tmp_path / "site.db"
    earlier = Site(demo_building, store=SiteStore(state))
    storey = earlier.grid().storey
    gone = box(8.8, 6.4, 9.4, 7.0)
    for element_id, footprint in (("new-1", BOXES["BOX-HIGH"]), ("new-2", gone)):
        earlier.record_new_element(element_id, footprint, storey=storey, scans=30, poses=5, points=300, first_s=-100.0,
                                   last_s=-90.0)  # before this run, whose clock starts at 0
    earlier.close()
    site = Site(demo_building, store=SiteStore(state))
    grid = site.grid()
    centre = grid.frame.to_cell(gone.centroid.x, gone.centroid.y)
    assert grid.occupied[centre]  # the planner keeps out of yesterday's pallets …
    finder = ElementFinder(site, grid)
    assert set(finder.elements) == {"new-1", "new-2"}
    world = demo_world(demo_building, Site(demo_building).grid())  # the world has no pallets there
    sim = Simulator(world, Pose2D(9.0, 4.0, math.pi / 2), seed=0)
    look(sim, finder, [(x, 4.0, math.pi / 2) for x in (8.0, 8.5, 9.0, 9.5, 10.0)])
    found = {e["id"]: e for e in elements(site)}
    assert "new-2" not in found and not grid.occupied[centre]  # … until the robot sees their place empty
    assert [i for i, e in found.items() if e["footprint"].intersects(BOXES["BOX-HIGH"])] == ["new-1"]
    (low,) = [i for i, e in found.items() if e["footprint"].intersects(BOXES["BOX-LOW"])]
    assert low not in ("new-1", "new-2") and int(low.split("-")[1]) > 2  # a number never handed out before
    assert found["new-1"]["first_s"] == -100.0  # the first sighting stays the earlier run's


@pytest.mark.parametrize(("empty", "returning", "cleared"), [(0.8, 0.0, True),  # a corner no beam crossed
                                                              (0.8, 0.05, False),  # some of it still returns
                                                              (0.6, 0.0, False)])  # too little of it seen
def test_an_earlier_element_is_cleared_once_most_of_it_is_seen_empty_and_none_of_it_returns(
        demo_building, tmp_path, empty, returning, cleared):
    site = Site(demo_building, store=SiteStore(tmp_path / "site.db"))
    grid = site.grid()
    site.record_new_element("new-1", box(8.8, 6.4, 9.4, 7.0), storey=grid.storey, scans=30, poses=5, points=300,
                            first_s=-100.0, last_s=-90.0)
    finder = ElementFinder(site, grid)
    rows, cols = np.nonzero(finder.elements["new-1"].cells)
    order = np.argsort(rows * grid.frame.cols + cols)  # row by row: the part seen empty is one side of it
    n = len(order)
    finder.log_odds[rows[order[:int(empty * n)]], cols[order[:int(empty * n)]]] = -1.0
    finder.log_odds[rows[order[n - int(returning * n):]], cols[order[n - int(returning * n):]]] = 1.0
    finder.update(1.0)
    assert ("new-1" not in {e["id"] for e in site.new_elements()}) is cleared
