"""What the routers' handlers take: the app's operator session, and the token check of control requests.

Viewing needs no token on loopback; every control request needs the session token, in the
``X-Bimnav-Token`` header only. :mod:`bimnav.app.server.guard` checks it before the body is read (and
makes a client that keeps guessing wait); :func:`control` declares the header in the API's schema and
checks it again, for an app mounted without the gate.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

from fastapi import Depends, Header, HTTPException
from starlette.requests import HTTPConnection

from bimnav.app.server.guard import token_matches
from bimnav.app.server.models import Problem
from bimnav.app.server.session import OperatorSession

if TYPE_CHECKING:
    from bimnav.app.server.fleet import Fleet


def session_of(connection: HTTPConnection) -> OperatorSession:
    return connection.app.state.session


Session = Annotated[OperatorSession, Depends(session_of)]


def fleet_of(connection: HTTPConnection) -> Fleet:
    return connection.app.state.fleet


def robot_of(robot_id: str, connection: HTTPConnection) -> OperatorSession:
    """The session of the robot the address names (an unknown one: 404, naming the fleet's robots)."""
    return fleet_of(connection).robot(robot_id)


FleetOf = Annotated["Fleet", Depends(fleet_of)]
RobotSession = Annotated[OperatorSession, Depends(robot_of)]


def control(connection: HTTPConnection, x_bimnav_token: str | None = Header(None)) -> None:
    if not x_bimnav_token:
        raise HTTPException(401, "this request changes the robot or the site: give the session token")
    if not token_matches(x_bimnav_token, connection.app.state.token):
        raise HTTPException(403, "wrong session token")


PROBLEMS = {
    400: "refused: the session cannot do it now (the message says why)",
    401: "no session token",
    403: "a wrong session token, or a request from another site's page",
    413: "a request body larger than the server takes",
    404: "no such room, door, storey or robot",
    409: "no route reaches the goal, or the robot is busy (a mission or a survey is under way)",
    422: "a malformed request, or a weight it cannot take",
    429: "too many wrong session tokens from this address: wait as Retry-After says",
}


def problems(*codes: int) -> dict[int | str, dict[str, Any]]:
    """The error responses of an operation, for OpenAPI: each a :class:`Problem`."""
    return {code: {"model": Problem, "description": PROBLEMS[code]} for code in codes}


def controlled(*codes: int) -> dict[str, Any]:
    """The options of a control operation: the token check, and its error responses (the token's,
    a malformed request's and ``codes``)."""
    return {"dependencies": [Depends(control)], "responses": problems(401, 403, 413, 422, 429, *sorted(codes))}
