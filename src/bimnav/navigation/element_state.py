"""The states a survey gives each of the model's elements (:mod:`bimnav.navigation.build_progress`), kept
with what a task's % is measured on (:mod:`bimnav.building.progress_basis`)."""

from bimnav.building.progress_basis import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED, STATES

__all__ = ["BUILT", "NOT_BUILT", "NOT_JUDGED", "NOT_OBSERVED", "STATES"]
