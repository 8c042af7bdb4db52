"""How the report gives a figure: N, a bootstrap 95 % interval of the mean, the worst case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.experiments.report import show, spread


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
