"""The whole-floor survey in the operator server, on 127.0.0.1: started over the API, followed, stopped,
refused while under way, and resumed after the server's process is gone (``serve --state``)."""

from __future__ import annotations

import time

import httpx
import pytest

from bimnav.navigation import Site, SiteStore
from conftest import running_server

CONTROL = {"X-Bimnav-Token": "test-token"}
ROOMS = ["BUREAU 201", "BUREAU 202"]


def _survey(base: str) -> dict:
    return httpx.get(f"{base}/api/survey", timeout=30).json()


def _until(base: str, predicate, timeout_s: float = 240.0) -> dict:
    """The survey's view once ``predicate`` holds of it (the robot's clock runs as fast as the loop can)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        view = _survey(base)
        if predicate(view):
            return view
        time.sleep(0.1)
    raise AssertionError(f"the survey never got there: {view}")


def _site(building, path) -> Site:
    return Site(building, store=SiteStore(path))


def test_a_survey_started_over_the_api_is_stopped_and_resumed_after_a_restart(demo_building, tmp_path):
    state = tmp_path / "site.db"
    with running_server(demo_building, site=_site(demo_building, state), speedup=100.0) as (base, _, session):
        started = httpx.post(f"{base}/api/survey", json={"rooms": ROOMS}, headers=CONTROL, timeout=60)
        assert started.status_code == 200, started.text
        view = started.json()["survey"]
        assert view["state"] == "RUNNING" and [r["label"] for r in view["rooms"]] == ROOMS
        assert view["dock"] == "CORRIDOR OUEST" and view["stops"] >= 3  # a viewpoint per room at least, the dock
        # never two at once: another survey, or a mission, waits for this one
        again = httpx.post(f"{base}/api/survey", json={}, headers=CONTROL, timeout=30)
        move = httpx.post(f"{base}/api/mission/move", json={"goal": "BUREAU 203"}, headers=CONTROL, timeout=30)
        assert (again.status_code, move.status_code) == (409, 409) and "busy" in again.json()["detail"]
        assert view["time_left_s"] is None  # no estimate before a stop is passed
        first = _until(base, lambda v: v["survey"]["rooms_done"] >= 1 and v["survey"]["stop"] >= 2)["survey"]
        assert first["time_left_s"] > 0 and first["elapsed_s"] > 0
        stopped = httpx.post(f"{base}/api/survey/stop", headers=CONTROL, timeout=30).json()
        assert stopped["survey"]["state"] == "STOPPED"
        seen = [r["label"] for r in stopped["survey"]["rooms"] if r["done"]]
        assert stopped["cut_short"]["done"] == len(seen) and stopped["cut_short"]["rooms"] == 2
        assert session.runtime.state.value == "CANCELED"
    assert seen and len(seen) < 2, "stopped with a room left"
    # a new server on the same site state: the survey cut short is there, and Resume drives the rest only
    with running_server(demo_building, site=_site(demo_building, state), speedup=100.0) as (base, _, session):
        held = _survey(base)
        assert held["survey"] is None and held["cut_short"]["done"] == len(seen)
        resumed = httpx.post(f"{base}/api/survey/resume", headers=CONTROL, timeout=60)
        assert resumed.status_code == 200, resumed.text
        end = _until(base, lambda v: v["survey"]["state"] == "ENDED")["survey"]
        result = end["result"]
        assert result["outcome"] == "SUCCEEDED", result["reason"]
        assert result["resumed"] == [r["id"] for r in end["rooms"] if r["label"] in seen]
        assert all(r["reached"] and r["coverage"] >= 0.9 for r in result["rooms"]) and result["collisions"] == 0
        assert _survey(base)["cut_short"] is None
    store = SiteStore(state)
    try:
        (run,) = store.survey_runs()
    finally:
        store.close()
    assert run["run"] == result["run"] == 1 and run["record"]["resumed"] == result["resumed"]
    log = state.parent / "site-surveys" / run["record"]["log"]
    assert log.is_file() and log.stat().st_size > 0


@pytest.mark.parametrize(("body", "status", "words"), [
    ({"rooms": ["NO SUCH ROOM"]}, 404, "NO SUCH ROOM"),
    ({"coverage": 1.5}, 422, "coverage"),
    ({"coverage": "NaN"}, 422, "coverage"),
    ({"storey": "NO SUCH STOREY"}, 404, "NO SUCH STOREY"),
])
def test_a_survey_it_cannot_make_is_refused_with_one_line(server, body, status, words):
    base, _, _ = server
    reply = httpx.post(f"{base}/api/survey", json=body, headers=CONTROL, timeout=30)
    assert reply.status_code == status and words in reply.json()["detail"]
    assert _survey(base)["survey"] is None


def test_resume_with_nothing_cut_short_and_start_without_the_token_are_refused(server):
    base, _, _ = server
    assert httpx.post(f"{base}/api/survey/resume", headers=CONTROL, timeout=30).status_code == 400
    assert httpx.post(f"{base}/api/survey", json={}, timeout=30).status_code == 401
