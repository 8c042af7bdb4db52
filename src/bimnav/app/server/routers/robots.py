"""The fleet: every robot of the server, and each one's mission, pose, path and trail by its id
(``/api/robots/{robot_id}/…``; the first robot's are also today's ``/api/mission/…``, ``/api/state``, …);
a mission for ``any`` goes to the free robot that does it cheapest (:func:`bimnav.navigation.dispatch.cheapest_robot`)."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import models, views
from bimnav.app.server.dependencies import FleetOf, RobotSession, controlled, problems
from bimnav.app.server.fleet import ANY
from bimnav.app.server.fleet_models import FleetView, MissionGiven, MissionRequest
from bimnav.app.server.survey_models import SurveyView
from bimnav.errors import BimnavError

router = APIRouter(prefix="/api", tags=["fleet"])
ROBOT = "/robots/{robot_id}"


@router.get("/robots", summary="Every robot: its pose, status, mission, battery if known, and when last heard")
def robots(fleet: FleetOf) -> FleetView:
    aside = {} if fleet.traffic is None else dict(fleet.traffic.making_way)
    return FleetView(robots=[views.fleet_robot(name, session, aside.get(name)) for name, session in fleet.robots.items()])


@router.post("/missions", summary="A mission for a robot, or for any: the free robot that does it cheapest",
             **controlled(400, 404, 409))
def mission(request: MissionRequest, fleet: FleetOf) -> MissionGiven:
    target = request.target
    if request.robot == ANY and not isinstance(target, str):
        raise BimnavError("a mission for any robot goes to a room: give goal, not goal_xy")
    if target is None:
        raise BimnavError("give a goal: a room (goal) or a point (goal_xy)")
    chosen = fleet.dispatch(request.robot, target) if isinstance(target, str) else request.robot
    session = fleet.robot(chosen)
    session.move(target, mode=request.mode)
    return MissionGiven(robot=chosen, state=views.state(session))


@router.get(ROBOT + "/state", summary="One robot's pose, mission and route", responses=problems(404))
def state(session: RobotSession) -> models.State:
    return views.state(session)


@router.get(ROBOT + "/path", summary="The metric path one robot follows, world metres", responses=problems(404))
def path(session: RobotSession) -> models.PathView:
    return views.path(session)


@router.get(ROBOT + "/trail", summary="Where one robot has been", responses=problems(404))
def trail(session: RobotSession) -> models.Trail:
    return views.trail(session)


@router.get(ROBOT + "/survey", summary="One robot's survey (going on, stopped or last ended), and the split one",
            responses=problems(404))
def survey(robot_id: str, fleet: FleetOf) -> SurveyView:
    return views.survey_view(fleet, robot_id)


@router.post(ROBOT + "/mission/plan", summary="Plan one robot's mission without moving", **controlled(400, 404, 409))
def plan(request: models.PlanRequest, session: RobotSession) -> models.State:
    session.plan(request.target, mode=request.mode, via=request.via)
    return views.state(session)


@router.post(ROBOT + "/mission/move", summary="Move one robot along its plan, or to a new goal",
             **controlled(400, 404, 409))
def move(session: RobotSession, request: models.MoveRequest | None = None) -> models.State:
    request = request or models.MoveRequest()
    session.move(request.target, mode=request.mode)
    return views.state(session)


@router.post(ROBOT + "/mission/stop", summary="Stop one robot", **controlled(404))
def stop(session: RobotSession) -> models.State:
    session.stop()
    return views.state(session)


@router.post(ROBOT + "/mission/continue", summary="One robot has been carried where its hand-over asked: drive on",
             **controlled(400, 404))
def continue_handover(session: RobotSession) -> models.State:
    session.continue_handover()
    return views.state(session)


@router.post(ROBOT + "/localization", summary="Tell one robot where it is, or have it search the storey",
             **controlled(400, 404))
def localization(request: models.PoseRequest, session: RobotSession) -> models.State:
    session.localize(request.x, request.y, request.yaw, relocalize=request.relocalize)
    return views.state(session)
