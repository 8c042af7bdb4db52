"""The active UWB survey: hear a beacon, loop round its rough position, locate it — on the robot's
own pose estimate, as a real robot would."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.navigation import Site, rough_position


@pytest.mark.slow
@pytest.mark.parametrize("beacon_id", ["A1", "A2", "A3", "A4"])  # by walls and boxes, in corners
def test_a_beacon_heard_is_surveyed_and_located(demo_building, beacon_id):
    from bimnav.experiments.uwb_survey import calibrate_tag, reference_beacon, survey_beacon

    site = Site(demo_building)
    # the tag's bias as uwb-calibrate gives it, on another beacon at a known position: not the simulator's
    bias = calibrate_tag(demo_building, reference_beacon(beacon_id))
    assert abs(bias - 0.2) < 0.03
    # from CORRIDOR SUD, heading for the test room: on the way the beacon is heard, the survey takes over
    result = survey_beacon(demo_building, beacon_id, seed=4, site=site, bias_m=bias)
    assert result["phase"] == "done", result["reason"]
    assert result["rough_error_m"] < 1.5  # the rough position was rough, but near
    # the ranges heard on the way in, through walls, are left out; the experiment (uwb) gives the
    # figures over seeds 0-9, and the share of them that the robot's own pose estimate adds
    assert result["error_m"] < 0.15 and result["windows"] >= 1 and not result["bias_estimated"]
    assert result["collisions"] == 0  # past the boxes the BIM does not know, turning included
    (asset,) = site.assets()
    assert asset["id"] == beacon_id and asset["space"] == demo_building.space("SALLE D'ESSAI").id
    assert math.dist((asset["x"], asset["y"]), result["estimate"]) < 1e-9


def test_ranges_heard_along_a_straight_stretch_leave_the_rough_position_open():
    """Along a line, a whole arc of points fits the ranges: the survey must listen on, not guess."""
    beacon = np.array([3.0, 2.0])
    candidates = np.stack(np.meshgrid(np.arange(-6, 6.01, 0.25), np.arange(-6, 6.01, 0.25)), -1).reshape(-1, 2)
    line = np.column_stack([np.linspace(-1, 1, 30), np.zeros(30), np.full(30, 0.78)])
    ranges = np.linalg.norm(line[:, :2] - beacon, axis=1)
    _, spread = rough_position(line, ranges, anchor_z=0.78, candidates=candidates)
    assert spread > 3.0  # the mirror image across the line fits as well
    turned = np.vstack([line, np.column_stack([np.ones(30), np.linspace(0, 2, 30), np.full(30, 0.78)])])
    ranges = np.linalg.norm(turned[:, :2] - beacon, axis=1)
    best, spread = rough_position(turned, ranges, anchor_z=0.78, candidates=candidates)
    assert spread < 2.0 and math.dist(best, beacon) < 0.3  # after a turn it is pinned


def test_the_rough_costs_kernel_gives_the_numpy_costs_to_the_bit():
    """The coarse search's compiled cost against the numpy it replaced (a candidates × ranges array of
    misfits, sorted, the best two thirds averaged), on noisy ranges with NLOS ones among them."""
    from bimnav.navigation import _kernels

    for seed in range(10):
        rng = np.random.default_rng(seed)
        candidates = rng.uniform(-8, 8, (rng.integers(1, 400), 2))
        positions = np.column_stack([rng.uniform(-5, 5, (n := int(rng.integers(1, 300)), 2)), np.full(n, 0.3)])
        ranges = np.linalg.norm(positions[:, :2] - [1.0, 2.0], axis=1) + rng.normal(0, 0.05, n)
        ranges[rng.random(n) < 0.2] += rng.uniform(0.5, 3.0)
        horizontal = np.sqrt(np.clip(ranges ** 2 - (1.2 - positions[:, 2]) ** 2, 0, None))
        gaps = np.linalg.norm(candidates[:, None, :] - positions[None, :, :2], axis=2)
        misfit = np.sort(np.abs(gaps - horizontal[None, :]), axis=1)
        keep = max(1, 2 * n // 3)
        expected = misfit[:, :keep].mean(axis=1)
        assert np.array_equal(_kernels.rough_costs(candidates, positions[:, :2].copy(), horizontal, keep), expected)


def test_the_pruned_coarse_search_finds_what_pricing_every_candidate_finds():
    """``rough_search`` prices only the candidates that may be the best or within the slack of it: the
    same best candidate, the same rivals, each at its cost to the bit, against :func:`rough_costs` over
    every candidate — on lattices like a floor's free cells and on scattered points, ranges heard along a
    line (a whole arc fits) and round a turn, with NLOS ranges among them."""
    from bimnav.navigation import _kernels
    from bimnav.navigation.beacon_survey import AMBIGUITY_M

    pruned_share = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        if seed % 2:
            candidates = rng.uniform(-10, 10, (int(rng.integers(1, 3000)), 2))
        else:
            lattice = np.stack(np.meshgrid(np.arange(-10, 10, 0.25), np.arange(-8, 8, 0.25)), -1).reshape(-1, 2)
            candidates = lattice[rng.random(len(lattice)) < 0.7]
        n = int(rng.integers(1, 300))
        if seed % 3 == 0:  # along a straight stretch
            xy = np.column_stack([np.linspace(-2, 2, n), np.full(n, rng.uniform(-3, 3))])
        else:
            xy = rng.uniform(-6, 6, (n, 2))
        beacon = rng.uniform(-8, 8, 2)
        horizontal = np.linalg.norm(xy - beacon, axis=1) + rng.normal(0, 0.05, n)
        horizontal[rng.random(n) < 0.2] += rng.uniform(0.5, 3.0)
        keep = max(1, 2 * n // 3)
        every = _kernels.rough_costs(candidates, xy, horizontal, keep)
        found = _kernels.rough_search(candidates, xy, horizontal, keep, AMBIGUITY_M, 1.0)
        assert np.argmin(found) == np.argmin(every)
        assert np.array_equal(found <= found.min() + AMBIGUITY_M, every <= every.min() + AMBIGUITY_M)
        priced = np.isfinite(found)
        assert np.array_equal(found[priced], every[priced])
        assert (every[~priced] > every.min() + AMBIGUITY_M).all()
        pruned_share.append(1 - priced.mean())
    assert np.median(pruned_share) > 0.5  # it does prune


def test_a_long_drive_s_ranges_are_weighed_spread_over_it():
    """After thousands of ranges the coarse search weighs ROUGH_RANGES of them spread over the whole
    drive: a long straight stretch and then a turn pins the beacon (the turn's ranges are among them),
    as the drive's first ranges alone, all on the line, would not."""
    from bimnav.navigation.beacon_survey import COMPACT_M, ROUGH_RANGES

    beacon = np.array([3.0, 2.0])
    candidates = np.stack(np.meshgrid(np.arange(-8, 8.01, 0.25), np.arange(-8, 8.01, 0.25)), -1).reshape(-1, 2)
    line = np.column_stack([np.linspace(-4, 1, 2500), np.zeros(2500), np.full(2500, 0.78)])
    turn = np.column_stack([np.ones(2500), np.linspace(0, 3, 2500), np.full(2500, 0.78)])
    drive = np.vstack([line, turn])
    ranges = np.linalg.norm(drive[:, :2] - beacon, axis=1)
    assert len(ranges) > ROUGH_RANGES
    best, spread = rough_position(drive, ranges, anchor_z=0.78, candidates=candidates)
    assert spread < COMPACT_M and math.dist(best, beacon) < 0.3
    _, first_spread = rough_position(drive[:ROUGH_RANGES], ranges[:ROUGH_RANGES], anchor_z=0.78,
                                     candidates=candidates)
    assert first_spread > COMPACT_M  # the line alone leaves it open
