"""``mark_seen``: the cells a sweep crosses, marked and listed."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.grid import GridFrame, mark_seen


def test_a_beam_along_a_row_marks_and_lists_the_cells_it_crosses_up_to_its_return():
    frame = GridFrame(0.0, 0.0, 0.1, rows=5, cols=20)
    seen = np.zeros(frame.shape, bool)
    listed = mark_seen(seen, np.ones(frame.shape, bool), frame, 0.05, 0.25, np.array([0.0]), np.array([0.95]), 5.0)
    assert listed.tolist() == [2 * 20 + c for c in range(9)]  # row 2, cells 0 … 8, in the order reached
    assert np.flatnonzero(seen).tolist() == listed.tolist()


@pytest.mark.parametrize("seed", range(5))
def test_the_cells_listed_are_exactly_the_cells_newly_marked_each_once(seed):
    rng = np.random.default_rng(seed)
    frame = GridFrame(-2.0, 1.0, 0.05, rows=90, cols=120)
    free = rng.random(frame.shape) > 0.2
    seen = rng.random(frame.shape) > 0.7  # some already seen: those are not listed again
    before = seen.copy()
    angles = rng.uniform(-np.pi, np.pi, 180)
    listed = mark_seen(seen, free, frame, 1.0, 3.2, angles, rng.uniform(0.2, 8.0, 180), 6.0)
    assert len(set(listed.tolist())) == len(listed)
    assert sorted(listed.tolist()) == np.flatnonzero(seen & ~before).tolist()
    assert (seen.reshape(-1)[listed] & free.reshape(-1)[listed]).all() and not before.reshape(-1)[listed].any()
    assert len(listed) > 100
