"""What a task's % complete is measured on (bimnav.building.progress_basis), worked out by hand: which
elements count and how long each is (a rotated wall too), and the % of a set from their states, observed
or extrapolated, against the sums written out."""

from __future__ import annotations

import math

import pytest
from shapely import affinity
from shapely.geometry import box

from bimnav.building import Building, Column, Wall, WallKind
from bimnav.building.progress_basis import EXTRAPOLATED, OBSERVED, THIN_M, extent, measured_lengths, percent_built


def _wall(id_: str, shape, *, glass: bool = False, kind: WallKind = WallKind.WALL) -> Wall:
    return Wall(id_, id_, None, shape, 0.0, 3.0, ("Glass" if glass else "Concrete",), glass, kind)


def test_the_opaque_walls_and_columns_count_by_length_and_glass_and_thin_ones_do_not():
    turned = affinity.rotate(box(0.0, 0.0, 3.0, 0.2), 30.0, origin=(0.0, 0.0))  # 3 m long, at 30°
    building = Building("b", "IFC4", "-", (), (), (), (
        _wall("w", turned), _wall("glass", box(0, 1, 2, 1.1), glass=True),
        _wall("panel", box(0, 2, 1, 2.2), kind=WallKind.CURTAIN_PANEL),
        _wall("mullion", box(0, 3, 0.05, 3.1), kind=WallKind.CURTAIN_MULLION),
        _wall("lining", box(0, 4, 2, 4 + THIN_M / 2)), _wall("thick-mullion", box(0, 5, 0.15, 5.15),
                                                           kind=WallKind.CURTAIN_MULLION)),
        columns=(Column("c", "c", None, box(5, 5, 5.3, 5.5), 0.0, 3.0),))
    lengths = measured_lengths(building)
    assert set(lengths) == {"w", "c", "thick-mullion"}  # a mullion 0.15 m square is seen either way
    assert lengths["w"] == pytest.approx(3.0) and lengths["c"] == pytest.approx(0.5)
    length, thickness = extent(turned)
    assert (length, thickness) == (pytest.approx(3.0), pytest.approx(0.2))
    assert math.isclose(extent(box(0, 0, 0.2, 3.0))[0], 3.0)  # whichever way it runs


def test_a_percent_is_the_length_built_of_those_observed_and_says_when_it_stands_for_others():
    lengths = {"a": 4.0, "b": 2.0, "c": 1.0}
    seen = percent_built(["a", "b", "c", "door"], {"a": "built", "b": "not_built", "c": "not_observed"}, lengths)
    assert (seen.percent, seen.basis, seen.observed_share, seen.measured) == (
        pytest.approx(100 * 4 / 6), EXTRAPOLATED, pytest.approx(6 / 7), 3)
    whole = percent_built(["a", "b", "c"], {"a": "built", "b": "not_built", "c": "built"}, lengths)
    assert (whole.percent, whole.basis, whole.observed_share) == (pytest.approx(100 * 5 / 7), OBSERVED, 1.0)
    unseen = percent_built(["c"], {"c": "not_observed"}, lengths)
    assert (unseen.percent, unseen.basis, unseen.observed_share) == (None, None, 0.0)
    none = percent_built(["door"], {"door": "not_judged"}, lengths)
    assert (none.percent, none.basis, none.observed_share, none.measured) == (None, None, None, 0)
