"""The whole-floor survey: start, follow, Stop, Resume; the runs kept, and what changed between two."""

from __future__ import annotations

from fastapi import APIRouter
from shapely import wkt

from bimnav.app.server.dependencies import FleetOf, Session, controlled, problems
from bimnav.app.server.fleet_survey import start_survey
from bimnav.app.server.survey_models import Changes, SurveyGiven, SurveyRuns, SurveyStart, SurveyView
from bimnav.app.server.views import survey_view
from bimnav.app.services.changes import compare, select_runs
from bimnav.app.services.survey import SurveyRequest

router = APIRouter(prefix="/api/survey", tags=["survey"])


@router.get("", summary="The survey going on (rooms done and left, each room's share seen, time left), or the last")
def survey(fleet: FleetOf) -> SurveyView:
    return survey_view(fleet, next(iter(fleet.robots)))


@router.post("", summary="Start a whole-floor survey from where the robot stands, back to the dock: by a robot, "
                         "by any, or split across robots", **controlled(400, 404, 409))
def start(request: SurveyStart, fleet: FleetOf) -> SurveyGiven:
    robots = start_survey(fleet, SurveyRequest(rooms=tuple(request.rooms), storey=request.storey,
                                               stale_hours=request.stale_hours, coverage=request.coverage,
                                               dock=request.dock), request.robot)
    return SurveyGiven(robots=robots, **survey_view(fleet, robots[0]).model_dump())


@router.post("/stop", summary="Stop the survey; the site state keeps it to resume", **controlled())
def stop(session: Session, fleet: FleetOf) -> SurveyView:
    session.stop()
    return survey_view(fleet, next(iter(fleet.robots)))


@router.post("/resume", summary="Go on with the survey cut short: its rooms not yet seen", **controlled(400, 404, 409))
def resume(session: Session, fleet: FleetOf) -> SurveyView:
    session.surveys.resume()
    return survey_view(fleet, next(iter(fleet.robots)))


@router.get("/runs", summary="The survey runs kept in the site state, in order")
def runs(session: Session) -> SurveyRuns:
    with session.lock:
        kept = session.site.survey_runs()
    return SurveyRuns(runs=[{
        "run": r["run"], "started_s": r["started_s"], "finished_s": r["finished_s"], **{
            key: r["record"].get(key) for key in ("outcome", "dock", "distance_m", "log")},
        "rooms": len(r["record"].get("rooms", [])),
        "reached": sum(bool(x.get("reached")) for x in r["record"].get("rooms", []))}
        for r in kept])


@router.get("/changes", summary="What changed between two survey runs (by default the last two)",
            responses=problems(400, 422))
def changes(session: Session, since: int | None = None, until: int | None = None) -> Changes:
    with session.lock:
        kept = session.site.survey_runs()
    before, after = select_runs(kept, since, until)
    return Changes(since=before["run"], until=after["run"], changes=[
        c.to_dict() | _drawn(c.footprint_wkt) for c in compare(before["record"], after["record"])])


def _drawn(footprint: str | None) -> dict:
    """Where the page draws a change: its footprint's exterior rings, and a point on it."""
    if not footprint:
        return {"outline": [], "at": None}
    shape = wkt.loads(footprint)
    parts = getattr(shape, "geoms", [shape])
    rings = [[(round(x, 3), round(y, 3)) for x, y in p.exterior.coords] for p in parts if hasattr(p, "exterior")]
    at = shape.representative_point()
    return {"outline": rings, "at": (round(at.x, 3), round(at.y, 3))}
