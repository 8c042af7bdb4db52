"""What viewers see of a session: each view built from the session under its lock, as the API's
models (:mod:`bimnav.app.server.models`), rounded for the wire."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from bimnav.app.server import fleet_models, models, survey_models
from bimnav.app.server.model3d_models import ScanView
from bimnav.app.server.session import OperatorSession
from bimnav.app.server.study import describe
from bimnav.building import Space
from bimnav.building.robot_spec import RobotSpec
from bimnav.geometry import Pose2D
from bimnav.geometry.polygons import polygon_to_coords
from bimnav.grid.cache import PerObject
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, MissionState

if TYPE_CHECKING:
    from bimnav.app.server.fleet import Fleet


def state(session: OperatorSession) -> models.State:
    """The robot's pose, the mission and the route."""
    with session.lock:
        runtime = session.runtime
        pose = runtime.poses.pose()
        return models.State(
            time_s=round(session.robot.time_s, 3),
            robot=models.RobotPose(x=round(pose.x_m, 3), y=round(pose.y_m, 3), yaw=round(pose.yaw_rad, 4),
                                   speed=round(session.drive.speed_mps(), 3)),
            localization=localization(session, pose),
            link=models.RobotLinkState(kind=session.backend.kind, silent=session.silence is not None,
                                       reason=session.silence),
            mission=models.MissionProgress(**runtime.progress(), mode=runtime.mode, interrupted=session.interrupted),
            route=None if runtime.route is None else models.Route.model_validate(runtime.route.to_dict()),
            survey=survey(session.beacons.survey),
            version=session.version,
            loop_rate_hz=round(session.loop_rate_hz, 1),
        )


def storey_state(session: OperatorSession) -> models.StoreyState:
    with session.lock:
        return models.StoreyState(**dict(state(session)), storey=session.storey)


def localization(session: OperatorSession, estimate: Pose2D) -> models.LocalizationState:
    """What the robot steers on, how it is doing, and (the robot being simulated) its true pose."""
    poses, truth = session.runtime.poses, session.drive.true_pose()
    estimator: dict = {}
    if isinstance(poses, LocalizedPose):
        estimator = {"dead_reckoning": poses.dead_reckoning, "lost": poses.lost, "kidnaps": poses.kidnaps,
                     "jumps_rejected": poses.rejected}
    if truth is not None:
        estimator |= {"truth": _pose(truth), "error_m": round(math.dist(truth.xy, estimate.xy), 3)}
    return models.LocalizationState(source=session.localization, **estimator)


def survey(survey: BeaconSurvey | None) -> models.SurveyState | None:
    if survey is None:
        return None
    found = {}
    if survey.result is not None:
        r = survey.result
        found = {"x": round(r.x_m, 3), "y": round(r.y_m, 3), "std_x": round(r.std_x_m, 3),
                 "std_y": round(r.std_y_m, 3), "windows": r.detections}
    return models.SurveyState(beacon=survey.beacon_id, phase=survey.phase, reason=survey.reason,
                              ranges=len(survey.samples), **found)


def path(session: OperatorSession) -> models.PathView:
    with session.lock:
        path = session.runtime.path
        points = [] if path is None else [(round(x, 3), round(y, 3)) for x, y in path.points[::4]]
        return models.PathView(points=points, version=session.version)


def trail(session: OperatorSession) -> models.Trail:
    with session.lock:
        return models.Trail(points=[(round(x, 3), round(y, 3)) for x, y in session.trail])


def scan(session: OperatorSession) -> ScanView:
    """The latest sweep's returns in the map frame, placed at the robot's estimate (what it steers on, as
    the map draws it), with the height of the scan plane."""
    with session.lock:
        sweep, pose = session.runtime.last_scan, session.runtime.poses.pose()
        height, storey = session.site.robot.lidar_height_m, session.storey
    if sweep is None:
        return ScanView(time_s=None, storey=storey, height_m=height, points=[])
    hit = np.isfinite(sweep.ranges_m)
    ranges, angles = sweep.ranges_m[hit], sweep.angles_rad[hit] + pose.yaw_rad
    xs, ys = pose.x_m + ranges * np.cos(angles), pose.y_m + ranges * np.sin(angles)
    return ScanView(time_s=round(sweep.time_s, 3), storey=storey, height_m=height,
                    points=[(round(float(x), 3), round(float(y), 3)) for x, y in zip(xs, ys)])


def site_map(session: OperatorSession) -> models.SiteMap:
    """What to draw of the storey shown: walls, glass, columns and doors."""
    b, storey = session.building, session.storey
    walls = [w for w in b.walls if w.storey == storey]
    closed = session.site.conditions.closed_doors
    return models.SiteMap(
        building=b.name, storey=storey, bounds=session.grid.frame.bounds,
        walls=[polygon_to_coords(w.footprint) for w in walls if not w.is_glass],
        glass=[polygon_to_coords(w.footprint) for w in walls if w.is_glass]
        + [polygon_to_coords(w.footprint) for w in b.windows if w.storey == storey],
        columns=[polygon_to_coords(c.footprint) for c in b.columns if c.storey == storey],
        doors=[models.MapDoor(id=d.id, name=d.name, label=d.label, centre=d.centre, width_m=d.width_m,
                              spaces=list(d.spaces), closed=d.id in closed)
               for d in b.doors if d.storey == storey],
        storeys=[models.StoreyRef(id=s.id, name=s.name) for s in b.storeys if s.id in _storeys_with_rooms(b)],
    )


def _storeys_with_rooms(building) -> frozenset[str]:
    """The ids of the storeys that have rooms, found in one pass over the rooms (not one per storey: a big
    model's 156 storeys of 5,148 rooms took 1.5 s that way), kept while the building lives."""
    return _ROOMS_ON.get(building, "storeys", lambda: frozenset(s.storey for s in building.spaces if s.storey))


def rooms(session: OperatorSession, storey: str | None = None, *, outlines: bool = True) -> models.Rooms:
    """The rooms with their attributes: area, materials, scan age, hazard, assets; every room of the building, or
    those of ``storey`` (its id or name; one the building lacks: :class:`bimnav.errors.UnknownRoomError`);
    without ``outlines``, each room's outline left empty (a big model's every room, for the names of those on
    other storeys)."""
    building = session.building
    wanted = None if storey is None else building.storey(storey).id
    with session.lock:
        now = session.runtime.now_s()
        conditions = session.site.conditions
        in_room: dict[str | None, list[str]] = {}
        for asset in session.site.assets():
            in_room.setdefault(asset["space"], []).append(asset["id"])
        out = []
        for space in _by_label(building):
            if wanted is not None and space.storey != wanted:
                continue
            scanned = conditions.last_scanned_s.get(space.id)
            out.append(models.Room.model_construct(
                **_fixed(building, space), outline=_outline(building, space) if outlines else [],
                hazard=space.id in conditions.hazards, scan_age_s=None if scanned is None else round(now - scanned, 1),
                assets=in_room.get(space.id, [])))
        return models.Rooms(rooms=out, version=session.version)


_ROOMS_ON = PerObject(per_object=4)  # what a building's rooms give the views, made once per building


def _by_label(building) -> list[Space]:
    return _ROOMS_ON.get(building, "by label", lambda: sorted(building.spaces, key=lambda space: space.label))


def _fixed(building, space: Space) -> dict:
    """What of a room never changes (all but its outline, hazard, scan age and assets), made as it is first asked
    for: a storey's rooms do not wait for a big model's thousands."""
    made: dict[str, dict] = _ROOMS_ON.get(building, "fixed", dict)
    if space.id not in made:
        made[space.id] = dict(id=space.id, name=space.name, long_name=space.long_name, label=space.label,
                              storey=space.storey, area_m2=round(space.area_m2, 1), materials=list(space.wall_materials),
                              glazed=space.glazed_fraction, interior=tuple(round(c, 3) for c in space.interior_point),
                              derived=space.derived)
    return made[space.id]


def _outline(building, space: Space) -> list:
    made: dict[str, list] = _ROOMS_ON.get(building, "outlines", dict)  # by room, as each is first asked for
    if space.id not in made:
        made[space.id] = polygon_to_coords(space.footprint)
    return made[space.id]


def weights(session: OperatorSession) -> models.Weights:
    profile = session.site.profile
    return models.Weights(weights=profile.as_dict(), profile=profile.name)


def beacons(session: OperatorSession) -> models.Beacons:
    """The beacons heard, the assets located on the storey shown, and the survey going on."""
    with session.lock:
        panel = session.beacons
        labels = {s.id: s.label for s in session.building.spaces}
        assets = {a["id"]: models.Asset(**a, room=labels.get(a["space"])) for a in session.site.assets()}
        on_storey = {s.id for s in session.building.spaces if s.storey == session.storey}
        return models.Beacons(
            beacons=[models.HeardBeacon(id=h.id, ranges=h.ranges, last_range_m=h.last_range_m,
                                        last_heard_s=h.last_heard_s, height_m=panel.heights_m.get(h.id),
                                        asset=assets.get(h.id))
                     for h in sorted(panel.heard.values(), key=lambda h: h.id)],
            assets=[a for a in assets.values() if a.space in on_storey],
            survey=survey(panel.survey), uwb_bias_m=panel.bias_m,
        )


def study(session: OperatorSession) -> models.StudyView:
    mode = session.study
    run = mode.run
    task = describe(session.site.building, mode.task) if mode.task else None
    return models.StudyView(task=task, running=run is not None,
                            participant=run.participant if run else None, mode=run.mode if run else None)


def _pose(pose: Pose2D) -> models.Pose:
    return models.Pose(x=round(pose.x_m, 3), y=round(pose.y_m, 3), yaw=round(pose.yaw_rad, 4))


def fleet_robot(robot_id: str, session: OperatorSession, aside_for: str | None = None) -> fleet_models.FleetRobot:
    """One robot of the fleet, for the fleet panel; ``aside_for``: the room of the mission it is stepping
    aside from (the traffic control's), which stays its mission meanwhile."""
    with session.lock:
        runtime = session.runtime
        pose, progress, link = runtime.poses.pose(), runtime.progress(), session.drive.link
        path = runtime.path
        going = runtime.state not in (MissionState.IDLE,) and (runtime.route is not None or path is not None)
        if aside_for is not None:
            mission: str | None = session.building.space(aside_for).label
        else:
            mission = session.goal_label() if going else None
        return fleet_models.FleetRobot(
            id=robot_id, pose=_pose(pose), storey=progress["storey"], status=runtime.state,
            reason=progress["reason"], room=progress["room"], mission=mission,
            silent=session.silence is not None, last_heard_s=0.0 if link is None else _rounded(link.heard_ago_s()),
            profile=_profile(session.site.robot),
            path=[] if path is None else [(round(x, 3), round(y, 3)) for x, y in path.points[::8]])


def survey_view(fleet: Fleet, robot_id: str) -> survey_models.SurveyView:
    """``robot_id``'s survey (going on, stopped or last ended), and the survey split across robots."""
    session = fleet.robot(robot_id)
    with session.lock:
        split = None if fleet.survey is None else fleet.survey.status()
        return survey_models.SurveyView.model_validate({"robot": robot_id, **session.surveys.status(), "fleet": split})


def _profile(robot: RobotSpec) -> fleet_models.RobotProfile:
    return fleet_models.RobotProfile(name=robot.name, length_m=robot.length_m, width_m=robot.width_m,
                                     max_speed_mps=robot.max_speed_mps, climbs=list(robot.climbs))


def _rounded(value: float | None) -> float | None:
    return None if value is None else round(value, 2)
