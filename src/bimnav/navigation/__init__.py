"""The navigation runtime: the site, cascade planning, path following, recovery, missions.

Its names are imported when first used (PEP 562): a command that needs one part (``inspect``: the
connectivity of the rooms) does not import the localization and control kernels of the rest."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bimnav.navigation.beacon_survey import BeaconSurvey, rough_position
    from bimnav.navigation.cascade import MetricPath, PlanningGrid, plan_basic, plan_cascade
    from bimnav.navigation.config import MissionConfig
    from bimnav.navigation.controller import ControllerConfig, PurePursuit
    from bimnav.navigation.mission import TERMINAL, MissionReport, MissionRuntime, MissionState
    from bimnav.navigation.mission_state import MissionStateMachine, TransitionError
    from bimnav.navigation.observers import DriveObserver
    from bimnav.navigation.recovery import Recovery, RecoveryPolicy
    from bimnav.navigation.robot_interface import GroundTruthPose, Localization, PoseSource, Robot
    from bimnav.navigation.route_planners import BasicAStar, Mode, Plan, PlanRequest, RoutePlanner, SemanticCascade
    from bimnav.navigation.site import Site, SiteChange
    from bimnav.navigation.site_store import SiteStore

_HOMES = {
    "BasicAStar": "bimnav.navigation.route_planners",
    "BeaconSurvey": "bimnav.navigation.beacon_survey",
    "ControllerConfig": "bimnav.navigation.controller",
    "DriveObserver": "bimnav.navigation.observers",
    "GroundTruthPose": "bimnav.navigation.robot_interface",
    "Localization": "bimnav.navigation.robot_interface",
    "MetricPath": "bimnav.navigation.cascade",
    "MissionConfig": "bimnav.navigation.config",
    "MissionReport": "bimnav.navigation.mission",
    "MissionRuntime": "bimnav.navigation.mission",
    "MissionState": "bimnav.navigation.mission",
    "TERMINAL": "bimnav.navigation.mission",
    "MissionStateMachine": "bimnav.navigation.mission_state",
    "Mode": "bimnav.navigation.route_planners",
    "Plan": "bimnav.navigation.route_planners",
    "PlanRequest": "bimnav.navigation.route_planners",
    "PlanningGrid": "bimnav.navigation.cascade",
    "PoseSource": "bimnav.navigation.robot_interface",
    "PurePursuit": "bimnav.navigation.controller",
    "Recovery": "bimnav.navigation.recovery",
    "RecoveryPolicy": "bimnav.navigation.recovery",
    "Robot": "bimnav.navigation.robot_interface",
    "RoutePlanner": "bimnav.navigation.route_planners",
    "SemanticCascade": "bimnav.navigation.route_planners",
    "Site": "bimnav.navigation.site",
    "SiteChange": "bimnav.navigation.site",
    "SiteStore": "bimnav.navigation.site_store",
    "TransitionError": "bimnav.navigation.mission_state",
    "plan_basic": "bimnav.navigation.cascade",
    "plan_cascade": "bimnav.navigation.cascade",
    "rough_position": "bimnav.navigation.beacon_survey",
}


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOMES[name]), name)
    globals()[name] = value
    return value

__all__ = [
    "BasicAStar",
    "BeaconSurvey",
    "ControllerConfig",
    "DriveObserver",
    "GroundTruthPose",
    "Localization",
    "MetricPath",
    "MissionConfig",
    "MissionReport",
    "MissionRuntime",
    "MissionState",
    "TERMINAL",
    "MissionStateMachine",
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
    "TransitionError",
    "plan_basic",
    "plan_cascade",
    "rough_position",
]
