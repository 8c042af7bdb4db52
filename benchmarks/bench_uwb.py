"""UWB fit speed: one Trust Region Reflective fit of a beacon from a window of ranges (the paper's 70
positions, a soft-L1 loss) and one from a survey's 600 ranges (a Huber loss, NLOS ranges among them)
— bimnav's compiled fit (``bimnav.uwb._trf``) against ``scipy.optimize.least_squares(method="trf")`` on
the same residuals and Jacobian, interleaved, median of several repeats; and ``bimnav locate-assets``'s
work on a real log (shared/uwb/rcv_uwb, every anchor), reported.

    python benchmarks/bench_uwb.py [--repeat N]
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
from functools import partial  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from _timing import compare, print_table  # noqa: E402
from bimnav.uwb.trilateration import _Ranges  # noqa: E402

SHARED = Path(__file__).resolve().parents[2] / "shared" / "uwb" / "rcv_uwb"


def _problem(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Tag positions on a zigzag round a beacon at (4, 1.5, 1.2) and their ranges: 3 cm noise, a
    0.2 m bias, one range in eight a metre or two long (NLOS)."""
    rng = np.random.default_rng(seed)
    turn = np.linspace(0, 6 * np.pi, count)
    reach = np.where(np.arange(count) % 2, 1.0, 2.5)
    tags = np.column_stack([4 + reach * np.cos(turn), 1.5 + reach * np.sin(turn), np.full(count, 0.3)])
    ranges = np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1) + 0.2 + rng.normal(0, 0.03, count)
    ranges[::8] += rng.uniform(1.0, 2.0, len(ranges[::8]))
    return tags, ranges


def _scipy_fit(model: _Ranges, start: np.ndarray, **options) -> np.ndarray:
    return least_squares(model.residuals, start, jac=model.jacobian, method="trf", **options).x


def _twenty(fit) -> None:
    for _ in range(20):
        fit()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    for count, loss, f_scale in ((70, "soft_l1", 0.1), (600, "huber", 0.1)):
        tags, ranges = _problem(count)
        model = _Ranges(tags, ranges - 0.2, 1.2)
        start = np.array([3.0, 0.8])
        ours, theirs = model.fit(start, loss=loss, f_scale=f_scale).x, _scipy_fit(model, start, loss=loss,
                                                                                  f_scale=f_scale)
        assert np.allclose(ours, theirs, atol=1e-7), (ours, theirs)  # the same answer, or no race
        options = {"loss": loss, "f_scale": f_scale}
        medians = compare({
            f"scipy.optimize.least_squares(trf), {count} ranges, {loss}":
                partial(_twenty, partial(_scipy_fit, model, start, **options)),
            f"bimnav.uwb._trf, {count} ranges, {loss}": partial(_twenty, partial(model.fit, start, **options)),
        }, repeat=args.repeat)
        medians = {name: median / 20 for name, median in medians.items()}  # per fit
        print_table(f"One Trust Region Reflective fit, {count} ranges ({loss} loss), median s per fit",
                    medians, reference=next(iter(medians)), goal="reported (the same fit, to 1e-7 m)")
    if (SHARED / "ranges.csv").exists():
        from bimnav.app.services.locate_assets import locate_assets
        from bimnav.app.services.uwb_files import read_anchors

        heights = {k: v[0] for k, v in read_anchors(SHARED / "anchors.csv", z_only=True).items()}
        (whole,) = compare({"locate": lambda: locate_assets(SHARED / "ranges.csv", anchors_z=heights)},
                           repeat=3).values()
        anchors = locate_assets(SHARED / "ranges.csv", anchors_z=heights)["anchors"]
        print(f"\nbimnav locate-assets on shared/uwb/rcv_uwb (reported): {len(anchors)} anchors in {whole:.2f} s")


if __name__ == "__main__":
    main()
