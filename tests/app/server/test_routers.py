"""The routers' happy paths not covered by tests/app/test_api.py, against a real server."""

from __future__ import annotations

import httpx

from bimnav.semantic.weights import TERMS


def test_the_map_names_each_door_by_its_building_wide_label(server):
    base, _, session = server
    doors = httpx.get(f"{base}/api/map").json()["doors"]
    on_storey = {d.id: d.label for d in session.building.doors if d.storey == session.storey}
    assert {d["id"]: d["label"] for d in doors} == on_storey and len(doors) > 5
    assert all({"id", "name", "label", "centre", "width_m", "spaces", "closed"} == set(d) for d in doors)


def test_the_trail_and_the_weights_are_open_to_viewers(server):
    base, _, _ = server
    trail = httpx.get(f"{base}/api/trail").json()["points"]
    assert trail and all(len(point) == 2 for point in trail)
    weights = httpx.get(f"{base}/api/weights").json()
    assert set(weights["weights"]) == set(TERMS) and weights["profile"]


def test_a_study_run_is_started_clicked_finished_and_logged(server):
    base, token, _ = server
    headers = {"X-Bimnav-Token": token}
    idle = httpx.get(f"{base}/api/study").json()
    assert idle["task"].startswith("Visit ") and not idle["running"]
    assert httpx.post(f"{base}/api/study/start", json={"participant": "P1", "mode": "basic"}).status_code == 401
    started = httpx.post(f"{base}/api/study/start", json={"participant": "P1", "mode": "basic"}, headers=headers)
    assert started.status_code == 200 and started.json() == {"task": idle["task"], "participant": "P1", "mode": "basic"}
    assert httpx.get(f"{base}/api/study").json() | {"task": None} == {
        "task": None, "running": True, "participant": "P1", "mode": "basic"}
    clicked = httpx.post(f"{base}/api/study/click", json={"name": "move"}, headers=headers).json()
    assert clicked == {"logged": True}
    results = httpx.post(f"{base}/api/study/finish", headers=headers).json()
    assert set(results) == {"completion_time_s", "explored_area_m2", "hazard_crossings", "rooms_visited",
                            "participant", "mode"} and results["mode"] == "basic"
    assert httpx.post(f"{base}/api/study/click", json={"name": "move"}, headers=headers).json() == {"logged": False}
    assert httpx.post(f"{base}/api/study/finish", headers=headers).status_code == 400
    log = httpx.get(f"{base}/api/study/log.csv")
    assert log.headers["content-type"].startswith("text/csv")
    rows = log.text.splitlines()
    assert rows[0] == "participant,mode,t_s,kind,name,value" and rows[1].startswith("P1,basic,")
    assert sum(",result," in row for row in rows) == 4


def test_a_plan_without_a_goal_is_refused_in_one_line(server):
    base, token, _ = server
    refused = httpx.post(f"{base}/api/mission/plan", json={"mode": "semantic"}, headers={"X-Bimnav-Token": token})
    assert refused.status_code == 422
    assert refused.json() == {"detail": "malformed request: body: give a goal: a room (goal) or a point (goal_xy)"}


def test_continue_with_no_hand_over_waiting_is_refused_in_one_line(server):
    base, token, _ = server
    refused = httpx.post(f"{base}/api/mission/continue", headers={"X-Bimnav-Token": token})
    assert refused.status_code == 400
    assert refused.json() == {"detail": "no hand-over is waiting for the operator: nothing to continue"}
    assert httpx.get(f"{base}/api/state").json()["mission"]["awaiting_operator"] is False


def test_the_rooms_of_one_storey_and_every_room_without_outlines(server):
    base, _, session = server
    building, storey = session.building, session.storey
    every = httpx.get(f"{base}/api/rooms").json()["rooms"]
    assert [r["id"] for r in every] == [s.id for s in sorted(building.spaces, key=lambda s: s.label)]
    shown = httpx.get(f"{base}/api/rooms", params={"storey": storey}).json()["rooms"]
    assert shown == [r for r in every if r["storey"] == storey] and shown
    by_name = httpx.get(f"{base}/api/rooms", params={"storey": building.storey(storey).name}).json()["rooms"]
    assert by_name == shown
    bare = httpx.get(f"{base}/api/rooms", params={"outlines": "false"}).json()["rooms"]
    assert [r | {"outline": []} for r in every] == [r for r in bare if r["outline"] == []] == bare
    refused = httpx.get(f"{base}/api/rooms", params={"storey": "Level 99"})
    assert refused.status_code == 404 and "Level 99" in refused.json()["detail"]
    with_rooms = {s.storey for s in building.spaces}
    assert [s["id"] for s in httpx.get(f"{base}/api/map").json()["storeys"]] == [
        s.id for s in building.storeys if s.id in with_rooms]
