"""The HTTP API against a real server on 127.0.0.1."""

from __future__ import annotations

import math
import time

import httpx
import pytest


def _wait(base, predicate, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = httpx.get(f"{base}/api/state").json()
        if predicate(state):
            return state
        time.sleep(0.1)
    raise AssertionError(f"not reached in {timeout} s; last state {state}")


def test_viewing_is_open_and_control_needs_the_token(server):
    base, _, _ = server
    state = httpx.get(f"{base}/api/state").json()
    assert {"x", "y", "yaw"} <= set(state["robot"]) and state["mission"]["state"] == "IDLE"
    rooms = httpx.get(f"{base}/api/rooms").json()["rooms"]
    assert "CORRIDOR EST" in {r["label"] for r in rooms}
    assert httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}).status_code == 401
    assert httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"},
                      headers={"X-Bimnav-Token": "nope"}).status_code == 403
    assert httpx.post(f"{base}/api/mission/stop").status_code == 401
    assert httpx.get(f"{base}/openapi.json").json()["info"]["title"] == "bimnav operator API"


def test_bad_requests_get_4xx_with_a_message(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    unknown = httpx.post(f"{base}/api/mission/plan", json={"goal": "Nowhere"}, headers=headers)
    assert unknown.status_code == 404 and "no room called 'Nowhere'" in unknown.json()["detail"]
    assert httpx.post(f"{base}/api/mission/plan", json={"mode": "fly"}, headers=headers).status_code == 422
    assert httpx.post(f"{base}/api/mission/plan", content=b"{not json", headers=headers | {
        "Content-Type": "application/json"}).status_code == 422
    assert httpx.post(f"{base}/api/weights", json={"weights": {"speed": 1}}, headers=headers).status_code == 422
    assert httpx.post(f"{base}/api/hazards", json={"room": "Attic"}, headers=headers).status_code == 404
    nothing = httpx.post(f"{base}/api/mission/move", json={}, headers=headers)
    assert nothing.status_code == 400 and "plan a route first" in nothing.json()["detail"]
    # numbers that are not numbers (Python's JSON reads NaN and Infinity), or far off the map
    as_json = headers | {"Content-Type": "application/json"}
    for path, body in (("/api/localization", b'{"x": NaN, "y": 1.0}'),
                       ("/api/localization", b'{"x": 3.0, "y": 16.0, "yaw": Infinity}'),
                       ("/api/mission/plan", b'{"mode": "basic", "goal_xy": [NaN, 2.0]}')):
        refused = httpx.post(f"{base}{path}", content=body, headers=as_json)
        assert refused.status_code == 422 and "finite number" in refused.json()["detail"], refused.text
    far = httpx.post(f"{base}/api/mission/plan", json={"mode": "basic", "goal_xy": [1e308, 2.0]}, headers=headers)
    assert far.status_code == 409 and "x=1e+308 m, y=2 m is outside the storey's map" in far.json()["detail"]
    assert math.isfinite(httpx.get(f"{base}/api/state").json()["robot"]["yaw"])  # nothing of it got in


def test_plan_move_retarget_and_stop(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    planned = httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, headers=headers).json()
    assert planned["mission"]["state"] == "IDLE" and planned["route"]["rooms"][-1]["label"] == "CORRIDOR EST"
    assert len(httpx.get(f"{base}/api/path").json()["points"]) > 10
    httpx.post(f"{base}/api/mission/move", json={}, headers=headers).raise_for_status()
    start = _wait(base, lambda s: s["robot"]["speed"] > 0.2)
    # Move while moving: the robot turns to the new goal at once, without stopping first
    retarget = httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR NORD"}, headers=headers).json()
    assert retarget["mission"]["state"] == "MOVING" and retarget["route"]["rooms"][-1]["label"] == "CORRIDOR NORD"
    httpx.post(f"{base}/api/mission/stop", headers=headers).raise_for_status()
    stopped = _wait(base, lambda s: s["mission"]["state"] == "CANCELED" and s["robot"]["speed"] == 0.0, 5)
    assert stopped["robot"]["x"] != start["robot"]["x"] or stopped["robot"]["y"] != start["robot"]["y"]


def test_the_robot_steers_on_its_own_estimate_and_the_truth_is_shown_beside_it(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR NORD"}, headers=headers).raise_for_status()
    state = _wait(base, lambda s: s["robot"]["speed"] > 0.3)
    moving = _wait(base, lambda s: math.dist((s["robot"]["x"], s["robot"]["y"]),
                                             (state["robot"]["x"], state["robot"]["y"])) > 2.0)
    httpx.post(f"{base}/api/mission/stop", headers=headers).raise_for_status()
    loc, robot = moving["localization"], moving["robot"]
    assert loc["source"] == "bridge" and not loc["lost"] and loc["kidnaps"] == 0
    truth = loc["truth"]
    error = math.dist((robot["x"], robot["y"]), (truth["x"], truth["y"]))
    assert loc["error_m"] == pytest.approx(error, abs=0.002)
    assert 0.0 < error < 0.5  # an estimate, not the truth under another name, and a good one


def test_the_operator_tells_a_lost_robot_where_it_is(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    truth = httpx.get(f"{base}/api/state").json()["localization"]["truth"]
    # a wrong pose estimate (2 m off, in the same corridor): the robot believes it
    wrong = httpx.post(f"{base}/api/localization", json={"x": truth["x"], "y": truth["y"] + 2.0, "yaw": 0.0},
                       headers=headers)
    assert wrong.status_code == 200, wrong.text
    assert math.dist((wrong.json()["robot"]["x"], wrong.json()["robot"]["y"]), (truth["x"], truth["y"] + 2.0)) < 0.01
    assert wrong.json()["localization"]["error_m"] > 1.9
    right = httpx.post(f"{base}/api/localization", json={"x": truth["x"], "y": truth["y"]}, headers=headers).json()
    assert right["localization"]["error_m"] < 0.05 and not right["localization"]["lost"]
    # a point in a wall or off the map is refused, and changes nothing
    for x, y in ((0.0, 0.0), (500.0, 500.0)):
        refused = httpx.post(f"{base}/api/localization", json={"x": x, "y": y}, headers=headers)
        assert refused.status_code == 400 and "free floor" in refused.json()["detail"]
    assert httpx.get(f"{base}/api/state").json()["localization"]["error_m"] < 0.05
    assert httpx.post(f"{base}/api/localization", json={}, headers=headers).status_code == 400
    assert httpx.post(f"{base}/api/localization", json={"x": 3.0, "y": 12.0}).status_code == 401
    lost = httpx.post(f"{base}/api/localization", json={"relocalize": True}, headers=headers).json()
    assert lost["localization"]["lost"]


def test_site_changes_reach_the_route(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    first = httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, headers=headers).json()["route"]
    middle = first["rooms"][1]["label"]
    httpx.post(f"{base}/api/hazards", json={"room": middle, "flagged": True}, headers=headers).raise_for_status()
    rooms = {r["label"]: r for r in httpx.get(f"{base}/api/rooms").json()["rooms"]}
    assert rooms[middle]["hazard"]
    detour = httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, headers=headers).json()["route"]
    assert middle not in [r["label"] for r in detour["rooms"]]
    door = detour["doors"][0]["id"]
    httpx.post(f"{base}/api/doors", json={"door": door, "closed": True}, headers=headers).raise_for_status()
    again = httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, headers=headers).json()["route"]
    assert door not in [d["id"] for d in again["doors"]]
    weights = httpx.post(f"{base}/api/weights", json={"weights": {"door": 2.5}}, headers=headers).json()
    assert weights["weights"]["door"] == 2.5


def test_live_state_arrives_over_the_websocket_each_frame_newer_than_the_last(server):
    """The frames follow the robot's clock (their rate is measured in benchmarks/bench_gui.py)."""
    import json

    from websockets.sync.client import connect

    base, _, _ = server
    with connect(base.replace("http", "ws") + "/ws") as socket:
        clocks = [json.loads(socket.recv(timeout=10))["time_s"] for _ in range(20)]
    assert all(later > earlier for earlier, later in zip(clocks, clocks[1:]))


def test_the_storey_selector_moves_the_operator_to_another_storey(load_real):
    from conftest import running_server

    building = load_real("Office_A_20110811.ifc")
    with running_server(building) as (base, token, session):
        headers = {"X-Bimnav-Token": token}
        storeys = httpx.get(f"{base}/api/map").json()["storeys"]
        assert len(storeys) >= 2
        # the operator starts on the ground floor (the tutorial's Level 1), not in the file's first room
        assert building.storey(session.storey).name == "Level 1"
        other = next(s for s in storeys if s["id"] != session.storey)
        switched = httpx.post(f"{base}/api/storey", json={"storey": other["name"]}, headers=headers)
        assert switched.status_code == 200 and switched.json()["storey"] == other["id"]
        assert httpx.get(f"{base}/api/map").json()["storey"] == other["id"]
        room = httpx.get(f"{base}/api/state").json()["mission"]["room"]
        assert room in {s.label for s in building.spaces_on(other["id"])}
        assert httpx.post(f"{base}/api/storey", json={"storey": "Attic"}, headers=headers).status_code == 404


def test_a_robot_steered_on_the_truth_has_no_estimate_to_set(demo_building):
    from bimnav.app.server import views
    from bimnav.app.server.session import OperatorSession
    from bimnav.errors import BimnavError
    from bimnav.navigation import Site

    session = OperatorSession(Site(demo_building), localization="truth")
    with pytest.raises(BimnavError, match="--localization truth"):
        session.set_pose(3.0, 16.0, 0.0)
    localization = views.state(session).model_dump(mode="json")["localization"]
    assert localization["source"] == "truth" and localization["error_m"] == 0.0 and "lost" not in localization


@pytest.mark.slow
def test_a_heard_beacon_is_located_from_the_gui_and_becomes_an_asset_in_its_room(demo_building):
    from conftest import running_server

    with running_server(demo_building, speedup=16.0) as (base, token, session):
        headers = {"X-Bimnav-Token": token}
        deadline = time.monotonic() + 10
        while len(httpx.get(f"{base}/api/beacons").json()["beacons"]) < 4 and time.monotonic() < deadline:
            time.sleep(0.2)
        heard = {b["id"]: b for b in httpx.get(f"{base}/api/beacons").json()["beacons"]}
        assert set(heard) == {"A1", "A2", "A3", "A4"}  # the test room's beacons, through the walls
        assert all(b["ranges"] > 0 and b["last_range_m"] > 0 and b["asset"] is None for b in heard.values())
        assert heard["A4"]["height_m"] == 0.5  # the demo's equipment register
        # bad requests change nothing
        assert httpx.post(f"{base}/api/beacons/locate", json={"id": "A4"}).status_code == 401
        unknown = httpx.post(f"{base}/api/beacons/locate", json={"id": "Z9"}, headers=headers)
        assert unknown.status_code == 400 and "has not been heard" in unknown.json()["detail"]
        nowhere = httpx.post(f"{base}/api/beacons/locate", json={"id": "A4", "room": "ATTIC"}, headers=headers)
        assert nowhere.status_code == 404
        assert httpx.post(f"{base}/api/beacons/locate", json={"id": "A4", "height_m": -1},
                          headers=headers).status_code == 422
        assert httpx.get(f"{base}/api/state").json()["survey"] is None
        # standing still, the robot hears an arc: the survey says so instead of guessing
        assert httpx.post(f"{base}/api/beacons/locate", json={"id": "A2"}, headers=headers).status_code == 200
        failed = _wait(base, lambda s: s["survey"]["phase"] != "listening", timeout=20)
        assert failed["survey"]["phase"] == "failed" and "from where it stands" in failed["survey"]["reason"]
        # named with its room, the robot drives there, surveys it and records it
        started = httpx.post(f"{base}/api/beacons/locate", json={"id": "A4", "room": "SALLE D'ESSAI"}, headers=headers)
        assert started.status_code == 200 and started.json()["survey"]["phase"] == "listening"
        assert started.json()["mission"]["state"] == "MOVING"
        done = _wait(base, lambda s: s["survey"]["phase"] in ("done", "failed"), timeout=90)
        assert done["survey"]["phase"] == "done", done["survey"]["reason"]
        truth = next(b.position_m for b in session.simulator.world.beacons if b.id == "A4")
        assert math.dist((done["survey"]["x"], done["survey"]["y"]), truth[:2]) < 0.3
        beacons = httpx.get(f"{base}/api/beacons").json()
        (asset,) = beacons["assets"]
        assert asset["id"] == "A4" and asset["room"] == "SALLE D'ESSAI" and asset["detections"] >= 1
        assert (asset["x"], asset["y"]) == pytest.approx((done["survey"]["x"], done["survey"]["y"]), abs=1e-3)
        rooms = {r["label"]: r for r in httpx.get(f"{base}/api/rooms").json()["rooms"]}
        assert rooms["SALLE D'ESSAI"]["assets"] == ["A4"]
