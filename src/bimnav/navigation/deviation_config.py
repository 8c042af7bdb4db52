"""When what the lidar sees is an as-built deviation: the thresholds of the deviation finder's checks
(:mod:`bimnav.navigation.deviation_finder`)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DeviationConfig:
    """When the evidence is a deviation (defaults for a 10 Hz, 360-beam lidar on a 5 cm grid)."""

    within_m: float = 6.0  # beams are judged up to this far
    tolerance_m: float = 0.25  # a return this near the wall's face is the wall
    min_incidence_cos: float = 0.35  # beams more than ~70° off the wall's normal are not judged
    near_m: float = 0.3  # walls nearer the lidar than this are not judged
    bin_m: float = 0.5
    min_bin_beams: int = 4  # beams that judged a bin
    min_bin_poses: int = 2  # distinct robot poses that saw through it …
    pose_spacing_m: float = 0.4  # … at least this far apart
    absent_ratio: float = 4.0  # beams through a bin outnumber its returns this much: absent
    min_absent_bins: int = 4  # at least 2 m of wall seen through
    min_absent_share: float = 0.8
    every: int = 2  # scans between wall judgements
    check_every: int = 20  # scans between looks at all the evidence
    partition_min_length_m: float = 1.5
    partition_max_width_m: float = 0.5
    merge_gap_m: float = 0.35  # elements this near one another are one object
    double_within_m: float = 0.6  # a wall-like element mostly this near a parallel BIM wall is that wall
    door_reach_m: float = 1.5  # elements this far round a door's opening may block it
    # the free floor this near such an element that the lidar has not seen empty may be more of it (the far
    # side of a stack, whose near faces alone were seen)
    hidden_reach_m: float = 1.0
    min_leaf_share: float = 0.5  # what stands in a doorway across this share of its width: the door, closed
    sure_scans: int = 16
    sure_poses: int = 6
    max_points: int = 200  # evidence kept per deviation
    max_poses: int = 40
