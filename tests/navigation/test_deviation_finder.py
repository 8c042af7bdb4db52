"""As-built deviations, in the twin: the robot plans on the demo building's design and surveys the
as-built floor (``bimnav demo-building --as-built``), stopping every 2 m in every room; the deviations
it reports are scored against the two files' known differences — the wall in the design and not in the
as-built file (by GlobalId), the wall in the as-built file and not in the design (by geometry), the door
the layout says the pallets block — and on the as-designed world the same survey reports none.

The done-when claim (precision and recall ≥ 0.9 over seeds 0–4) is checked here on this stop-and-look
survey: seed 0 in every run, seeds 1–4 with the slow tests (one survey per world and seed, shared by the
module's tests); ``bimnav experiment as-built --seeds 5`` checks it with whole survey missions. The oracle
(:func:`bimnav.experiments.as_built.known_differences`) reads the two files, not the finder."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from shapely import wkt
from shapely.geometry import Point, box

from bimnav.building import demo as layout
from bimnav.experiments.as_built import known_differences, precision_recall
from bimnav.geometry import Pose2D
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import PlanningGrid, Site, SiteStore, plan_cascade
from bimnav.navigation.deviation_finder import DeviationFinder
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED, EXTRA_PARTITION, WALL_NOT_BUILT
from bimnav.navigation.element_finder import ElementFinder
from bimnav.sim import Simulator, as_built_world
from bimnav.sim._raycast import FREE
from conftest import scans_standing_at

SEEDS = [0, *(pytest.param(seed, marks=pytest.mark.slow) for seed in (1, 2, 3, 4))]
SPACING_M = 2.0
DWELL_S = 0.5


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    where = tmp_path_factory.mktemp("deviations")
    design = write_demo_building(where / "design.ifc")
    return design, load_building(design), load_building(write_demo_building(where / "asbuilt.ifc", as_built=True))


def survey(design, world, seed: int, store_path) -> Site:
    """Plan on ``design``, stand the robot in ``world`` at stops ``SPACING_M`` apart over every room (where
    it fits in both models), feed every scan to the element and deviation finders; the site they wrote."""
    site = Site(design, store=SiteStore(store_path))
    grid = site.grid()
    sim = Simulator(as_built_world(world, grid, band_m=site.robot.obstacle_band_m), Pose2D(2.0, 12.0, 0.0), seed=seed)
    elements, deviations = ElementFinder(site, grid), DeviationFinder(site, grid)
    fits = np.isfinite(PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m).costs)
    clear = sim.world.static == FREE
    stops = ((x, y, 0.3 * i) for i, (x, y) in enumerate(_stops(design, grid, fits, clear)))
    for pose, scan in scans_standing_at(sim, stops, dwell_s=DWELL_S):
        elements.observe(pose, scan, scan.time_s)
        deviations.observe(pose, scan, scan.time_s)
    elements.update(sim.time_s)
    deviations.update(sim.time_s)
    return site


def _stops(design, grid, fits, clear):
    margin = 8  # cells: 0.4 m of free floor round a stop in the world surveyed
    for space in design.spaces:
        x0, y0, x1, y1 = space.footprint.bounds
        for x in np.arange(x0 + SPACING_M / 2, x1, SPACING_M):
            for y in np.arange(y0 + SPACING_M / 2, y1, SPACING_M):
                r, c = grid.frame.to_cell(x, y)
                if space.footprint.contains(Point(x, y)) and fits[r, c] and \
                        clear[max(r - margin, 0):r + margin + 1, max(c - margin, 0):c + margin + 1].all():
                    yield float(x), float(y)


@pytest.fixture(scope="module")
def surveyed(files, tmp_path_factory):
    """``surveyed(world, seed)``: the site after the survey of ``"as_built"`` or ``"design"``, run once."""
    _, design, as_built = files
    done: dict[tuple[str, int], Site] = {}

    def get(world: str, seed: int) -> Site:
        if (world, seed) not in done:
            path = tmp_path_factory.mktemp(f"{world}-{seed}") / "site.db"
            done[world, seed] = survey(design, as_built if world == "as_built" else design, seed, path)
        return done[world, seed]

    return get


@pytest.mark.parametrize("seed", SEEDS)
def test_the_survey_of_the_as_built_floor_finds_its_deviations(files, surveyed, seed):
    _, design, as_built = files
    known = known_differences(design, as_built)
    assert [k for k, _ in known] == [WALL_NOT_BUILT, EXTRA_PARTITION, DOOR_BLOCKED]  # the oracle is not empty
    found = surveyed("as_built", seed).deviations()
    precision, recall = precision_recall(found, known)
    assert precision >= 0.9 and recall >= 0.9, (seed, precision, recall, [(d.kind, d.summary) for d in found])


@pytest.mark.parametrize("seed", SEEDS)
def test_the_same_survey_of_the_floor_as_designed_finds_none(surveyed, seed):
    assert surveyed("design", seed).deviations() == []


def test_each_deviation_names_its_element_and_carries_its_evidence(files, surveyed):
    _, design, _ = files
    by_kind = {d.kind: d for d in surveyed("as_built", 0).deviations()}
    wall = by_kind[WALL_NOT_BUILT]
    walls = {w.id: w.name for w in design.walls}
    assert walls[wall.element] == layout.AS_BUILT_NOT_BUILT
    assert wall.global_ids[0] == wall.element
    assert {design.space(s).long_name for s in wall.global_ids[1:]} == {"BUREAU 202", "BUREAU 203"}
    evidence = wall.evidence
    assert evidence["beams_through"] > 10 * evidence["beams_returned"] and len(evidence["poses"]) >= 3
    line = wkt.loads(wall.footprint_wkt)
    assert all(line.buffer(0.3).contains(Point(p)) for p in evidence["points"])  # where the beams crossed it
    assert 0.5 < wall.confidence <= 1.0
    door = by_kind[DOOR_BLOCKED]
    assert design.door(door.element).name == layout.AS_BUILT_BLOCKED_DOOR
    assert set(door.global_ids[1:]) == set(design.door(door.element).spaces)
    pallets = next(b for b in layout.AS_BUILT_BOXES if b.name == "PALLETS-D04")
    (cx, cy), (sx, sy) = pallets.centre, pallets.size_m
    assert box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2).buffer(0.2).contains(
        Point(np.mean(door.evidence["points"], axis=0)))
    partition = by_kind[EXTRA_PARTITION]
    assert partition.element is None and design.space(partition.global_ids[0]).long_name == "HALL CENTRAL"
    assert {walls[w] for w in partition.global_ids[1:]} == {"W-HALL-N", "W-HALL-S-GLASS"}  # the walls it joins (x = 22 m)


def test_a_restarted_site_keeps_the_deviations_and_closes_the_blocked_door(files, surveyed):
    _, design, _ = files
    site = surveyed("as_built", 0)
    again = Site(design, store=SiteStore(site.store.path))
    assert again.deviations() == site.deviations()
    door = design.door(layout.AS_BUILT_BLOCKED_DOOR).id
    assert door in again.conditions.closed_doors and door not in again.store.closed_doors()
    assert again.grid().occupied[again.grid().door_cells[door]].all()


def test_an_element_across_a_doorway_is_the_door_found_closed_and_clearing_it_opens_the_door(files):
    """A hand-made oracle: an element recorded across D05's opening (a closed leaf) is a closed door; once
    it is cleared the deviation goes, and the door opens to the planner again."""
    _, design, _ = files
    site = Site(design)
    grid = site.grid()
    finder = DeviationFinder(site, grid)
    d05 = design.door("D05")
    x, y = d05.centre
    site.record_new_element("new-1", box(x - 0.1, y - 0.8, x + 0.1, y + 0.8), storey=grid.storey, scans=20, poses=4,
                            points=300, first_s=1.0, last_s=9.0)
    finder.update(10.0)
    (found,) = site.deviations()
    assert (found.kind, found.element) == (DOOR_CLOSED, d05.id) and found.evidence["elements"] == ["new-1"]
    assert d05.id in site.conditions.closed_doors and grid.occupied[grid.door_cells[d05.id]].all()
    site.clear_new_element("new-1")
    finder.update(11.0)
    assert site.deviations() == [] and d05.id not in site.conditions.closed_doors
    assert not grid.occupied[grid.door_cells[d05.id]].any()


def test_a_route_planned_after_the_survey_goes_round_the_blocked_door_and_the_pallets(files, surveyed):
    """Nobody tells the planner: a site reopened on the survey's state plans round D04 and the pallets.
    The oracle is the as-built world itself: every cell of the path leaves the robot's inscribed radius
    clear of what stands there (walls as built, the pallets); planned before the survey, the same route
    runs into them."""
    _, design, as_built = files
    door = design.door(layout.AS_BUILT_BLOCKED_DOOR).id
    before, after = Site(design), Site(design, store=SiteStore(surveyed("as_built", 0).store.path))
    grid = after.grid()
    radius_m = after.robot.inscribed_radius_m
    standing = as_built_world(as_built, grid, band_m=after.robot.obstacle_band_m, walkers=False).static != FREE
    clearance_m = ndimage.distance_transform_edt(~standing) * grid.frame.resolution_m

    def path_clear(site: Site, start: str, goal: str) -> tuple[bool, tuple[str, ...]]:
        route = site.planner.route(start, goal)
        planning = PlanningGrid.from_grid(site.grid(), radius_m=radius_m)
        cells = plan_cascade(route, design, planning).cells
        return bool(clearance_m[cells[:, 0], cells[:, 1]].min() >= radius_m - grid.frame.resolution_m), route.doors

    clear, doors = path_clear(before, "CORRIDOR NORD", "CORRIDOR EST")
    assert door in doors and not clear  # as designed, the way is through D04, and the pallets stand there
    clear, doors = path_clear(after, "CORRIDOR NORD", "CORRIDOR EST")
    assert door not in doors and clear
    clear, doors = path_clear(after, "SALLE D'ESSAI", "SALLE DE REUNION")  # along CORRIDOR SUD, past PALLETS-SUD
    assert clear and {design.door(d).name for d in doors} == {"D11", "D13"}


def test_the_surveys_deviations_go_into_a_bcf_that_bcf_client_reads_back(files, surveyed, tmp_path):
    """The BCF of a real survey's state: a topic per deviation, each selecting the element concerned and
    its rooms, with a snapshot."""
    bcf_v3 = pytest.importorskip("bcf.v3.bcfxml")
    from bimnav.app.exports.bcf import write_bcf

    site = surveyed("as_built", 0)
    read = bcf_v3.BcfXml.load(write_bcf(tmp_path / "survey.bcf", site))
    topics = {t.topic.title: t for t in read.topics.values() if t.topic.topic_type == "As-built deviation"}
    assert set(topics) == {"Wall not built: W-B202-B203", "Door found blocked: D04",
                           "Partition not in the model in HALL CENTRAL"}
    for deviation in site.deviations():
        (viewpoint,) = next(t for title, t in topics.items() if title.startswith(deviation.title)).viewpoints.values()
        assert viewpoint.get_selected_guids() == list(deviation.global_ids)
        assert viewpoint.snapshot.startswith(b"\x89PNG")


def test_pallets_just_before_a_doorway_block_the_door_rather_than_close_it(files):
    """Hand-made: an element 0.3 m out from D05's wall face (the pose estimate may put it 0.1 m nearer)
    leaves no way through: blocked, not closed."""
    _, design, _ = files
    site = Site(design)
    grid = site.grid()
    d05 = design.door("D05")
    (x, y), (nx, _) = d05.centre, d05.normal
    near = x + nx * (d05.wall_thickness_m / 2 + 0.2)
    far = near + nx * 1.2
    site.record_new_element("new-1", box(min(near, far), y - 1.2, max(near, far), y + 1.2), storey=grid.storey,
                            scans=20, poses=4, points=300, first_s=1.0, last_s=9.0)
    DeviationFinder(site, grid).update(10.0)
    assert [(d.kind, d.element) for d in site.deviations()] == [(DOOR_BLOCKED, d05.id)]


def test_a_wall_seen_where_the_estimates_drift_puts_it_is_no_partition(files):
    """Hand-made: a thin 2 m element 0.35 m off W-B201-B202 and parallel to it (the wall's returns, the
    pose estimate 0.3 m off) is no partition; the same element across BUREAU 201 is one."""
    _, design, _ = files
    for x0, y0, x1, y1, partition in ((11.3, 15.0, 11.4, 17.0, False), (6.0, 17.0, 8.0, 17.1, True)):
        site = Site(design)
        grid = site.grid()
        site.record_new_element("new-1", box(x0, y0, x1, y1), storey=grid.storey, scans=20, poses=4, points=300,
                                first_s=1.0, last_s=9.0)
        DeviationFinder(site, grid).update(10.0)
        assert [d.kind for d in site.deviations()] == ([EXTRA_PARTITION] if partition else [])
