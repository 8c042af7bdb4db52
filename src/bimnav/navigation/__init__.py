"""The navigation runtime: cascade planning, path following, missions, site state."""

from bimnav.navigation.cascade import MetricPath, PlanningGrid, plan_basic, plan_cascade
from bimnav.navigation.controller import ControllerConfig, PurePursuit
from bimnav.navigation.mission import MissionConfig, MissionReport, MissionRuntime, MissionState
from bimnav.navigation.robot import GroundTruthPose, PoseSource, Robot
from bimnav.navigation.site_store import SiteStore
from bimnav.navigation.survey import BeaconSurvey, rough_position

__all__ = [
    "ControllerConfig",
    "GroundTruthPose",
    "BeaconSurvey",
    "MetricPath",
    "MissionConfig",
    "MissionReport",
    "MissionRuntime",
    "MissionState",
    "PlanningGrid",
    "PoseSource",
    "PurePursuit",
    "Robot",
    "SiteStore",
    "plan_basic",
    "plan_cascade",
    "rough_position",
]
