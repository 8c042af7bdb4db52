"""The navigation runtime: the site, cascade planning, path following, recovery, missions."""

from bimnav.navigation.cascade import MetricPath, PlanningGrid, plan_basic, plan_cascade
from bimnav.navigation.config import MissionConfig
from bimnav.navigation.controller import ControllerConfig, PurePursuit
from bimnav.navigation.mission import MissionReport, MissionRuntime, MissionState
from bimnav.navigation.recovery import Recovery, RecoveryPolicy
from bimnav.navigation.robot import GroundTruthPose, Localization, PoseSource, Robot
from bimnav.navigation.route_planners import BasicAStar, Mode, Plan, PlanRequest, RoutePlanner, SemanticCascade
from bimnav.navigation.site import Site, SiteChange
from bimnav.navigation.site_store import SiteStore
from bimnav.navigation.survey import BeaconSurvey, rough_position

__all__ = [
    "BasicAStar",
    "BeaconSurvey",
    "ControllerConfig",
    "GroundTruthPose",
    "Localization",
    "MetricPath",
    "MissionConfig",
    "MissionReport",
    "MissionRuntime",
    "MissionState",
    "Mode",
    "Plan",
    "PlanRequest",
    "PlanningGrid",
    "PoseSource",
    "PurePursuit",
    "Recovery",
    "RecoveryPolicy",
    "Robot",
    "RoutePlanner",
    "SemanticCascade",
    "Site",
    "SiteChange",
    "SiteStore",
    "plan_basic",
    "plan_cascade",
    "rough_position",
]
