"""Whole-floor survey planning: the poses from which the lidar sees each room's floor, the travel costs
between them, the order to drive them in, and their split across several robots (see docs/survey-planning.md)."""

from bimnav.survey.costs import TravelGrid, travel_costs, travel_grid, unreachable_from
from bimnav.survey.plan import SplitSurveyPlan, SurveyOptions, SurveyPlan, SurveyStop, plan_split_survey, plan_survey
from bimnav.survey.split import Split, split_tour
from bimnav.survey.tour import Tour, solve_tour, tour_cost
from bimnav.survey.viewpoints import RoomViewpoints, ViewpointOptions, greedy_cover, plan_viewpoints

__all__ = [
    "RoomViewpoints",
    "Split",
    "SplitSurveyPlan",
    "SurveyOptions",
    "SurveyPlan",
    "SurveyStop",
    "Tour",
    "TravelGrid",
    "ViewpointOptions",
    "greedy_cover",
    "plan_split_survey",
    "plan_survey",
    "plan_viewpoints",
    "solve_tour",
    "split_tour",
    "tour_cost",
    "travel_costs",
    "travel_grid",
    "unreachable_from",
]
