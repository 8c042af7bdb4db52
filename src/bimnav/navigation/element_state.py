"""The states a survey gives each of the model's elements (:mod:`bimnav.navigation.build_progress`)."""

from bimnav.building.progress_basis import BUILT, NOT_BUILT

# BUILT: the lidar saw it where the model has it, within the tolerance
# NOT_BUILT: a clear view of where it should be, and nothing there
NOT_OBSERVED = "not_observed"  # no clear view of it: said so, never guessed
NOT_JUDGED = "not_judged"  # what a 2-D lidar cannot judge (glass, door leaves, what is not at its height)
__all__ = ["BUILT", "NOT_BUILT", "NOT_JUDGED", "NOT_OBSERVED", "STATES"]
STATES = (BUILT, NOT_BUILT, NOT_OBSERVED, NOT_JUDGED)
