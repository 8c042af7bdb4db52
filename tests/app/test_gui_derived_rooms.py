"""Models without IfcSpace in the operator GUI (Debian's Chromium against a real server): the rooms
bimnav derived from the walls and doors are listed and marked as derived, an operator picks one and the
twin drives there, and a room no door or opening joins is refused with the reason."""

from __future__ import annotations

import math

import pytest
from shapely import Point
from test_gui import _state, opened

from conftest import running_server, until

pytestmark = pytest.mark.slow  # a real Chromium against a real server

# the model, its start room, and a room of the same storey that nothing joins to it (None: it has one room)
MODELS = {"02.ifc": ("R-01", "R-02"), "tested_sample_project.ifc": ("R-01", None)}


def _truth(server) -> tuple[float, float]:
    truth = _state(server)["localization"]["truth"]
    return truth["x"], truth["y"]


def _mission_done(server) -> bool:
    return _state(server)["mission"]["state"] == "SUCCEEDED"


@pytest.mark.parametrize("name", MODELS)
def test_an_operator_picks_a_derived_room_and_the_twin_drives_there(name, load_real):
    building = load_real(name)
    start_label, unreachable = MODELS[name]
    room = next(s for s in building.spaces if s.label == start_label)
    assert room.derived and not any(not s.derived for s in building.spaces)  # the model has no IfcSpace
    with running_server(building, speedup=8.0) as server, opened(server) as page:
        assert "rooms derived from walls and doors" in page.locator("#building").inner_text()
        options = page.evaluate("[...document.querySelectorAll('#room-list option')].map(o => [o.value, o.label])")
        assert start_label in [value for value, _ in options]
        # (a room of another storey is listed after, with its storey's name)
        assert all(label.startswith(f"{value} (derived from walls)") for value, label in options)

        # first away from the room's centre, in basic mode (a click on the map, A*)
        robot = _state(server)["robot"]
        target = (robot["x"] + 1.5, robot["y"] + 1.5)
        assert room.footprint.contains(Point(target))
        page.get_by_role("tab", name="Basic").click()
        box = page.locator("#map").bounding_box()
        px, py = page.evaluate(f"bimnav.transform().to({target[0]}, {target[1]})")
        page.mouse.click(box["x"] + px, box["y"] + py)
        page.get_by_role("button", name="Plan", exact=True).click()
        page.get_by_role("button", name="Move", exact=True).click()
        assert until(lambda: _state(server)["mission"]["mode"] == "basic" and _mission_done(server), 60)
        assert math.dist(_truth(server), target) < 0.5

        # then the derived room, by its name, in semantic mode: back to its centre
        page.get_by_role("tab", name="Semantic").click()
        destination = page.get_by_label("Destination")
        destination.fill(start_label)
        destination.dispatch_event("change")
        page.wait_for_function("[...document.querySelectorAll('#room-details dd')].some(d => "
                               "d.textContent.startsWith('derived from walls and doors'))")
        page.get_by_role("button", name="Generate path").click()
        page.wait_for_function("(label) => [...document.querySelectorAll('#route-rooms li')].at(-1)?.textContent"
                               " === label", arg=start_label)
        page.get_by_role("button", name="Move Robot").click()
        assert until(lambda: _state(server)["mission"]["mode"] == "semantic" and _mission_done(server), 60)
        assert math.dist(_truth(server), room.interior_point) < 0.5

        if unreachable is not None:  # glass partitions and no door between the rooms
            destination.fill(unreachable)
            destination.dispatch_event("change")
            page.get_by_role("button", name="Generate path").click()
            page.wait_for_function("document.querySelector('#status').textContent.includes('no passable doors')")
            mission = _state(server)["mission"]
            assert mission["state"] == "FAILED" and "no passable doors join them" in mission["reason"]
            assert math.dist(_truth(server), room.interior_point) < 0.5  # the robot stays


@pytest.fixture(scope="module")
def roomless(tmp_path_factory):
    """tested_sample_project.ifc with two of its three walls taken out: no IfcSpace, and no closed
    region left to derive a room from."""
    import ifcopenshell
    import ifcopenshell.api

    from bimnav.ifc import load_building
    from conftest import shared_ifc

    model = ifcopenshell.open(str(shared_ifc("tested_sample_project.ifc")))
    for wall in model.by_type("IfcWall")[:2]:
        ifcopenshell.api.run("root.remove_product", model, product=wall)
    path = tmp_path_factory.mktemp("roomless") / "roomless.ifc"
    model.write(str(path))
    building = load_building(path)
    assert not building.spaces and building.walls
    return building


def test_a_model_with_no_rooms_at_all_opens_in_basic_mode_and_says_why_not_semantic(roomless):
    import httpx

    with running_server(roomless, speedup=8.0) as server, opened(server) as page:
        page.wait_for_function("document.querySelector('#status').textContent.includes('no rooms on this storey')")
        assert page.locator("#basic-controls").is_visible() and page.locator("#destination").is_disabled()
        base, token, _ = server
        refused = httpx.post(f"{base}/api/mission/plan", json={"goal": "R-01"}, headers={"X-Bimnav-Token": token})
        assert refused.status_code == 409 and "basic mode" in refused.json()["detail"]
        robot = _state(server)["robot"]
        target = (robot["x"] + 1.0, robot["y"] + 1.0)
        box = page.locator("#map").bounding_box()
        px, py = page.evaluate(f"bimnav.transform().to({target[0]}, {target[1]})")
        page.mouse.click(box["x"] + px, box["y"] + py)
        page.get_by_role("button", name="Plan", exact=True).click()
        page.get_by_role("button", name="Move", exact=True).click()
        assert until(lambda: _mission_done(server), 60)
        assert math.dist(_truth(server), target) < 0.5
