"""Paper Fig. 10's section: the bridge beside the EKF that fuses every pose."""

from __future__ import annotations

from bimnav.experiments.report import spread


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
