"""The operator page shows what a model calls its rooms as text, and tells apart rooms a model names alike.

Both run the page in Debian's Chromium against a real server on a copy of the demo building whose
names were edited with ifcopenshell.
"""

from __future__ import annotations

import httpx
import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.util.element
import pytest
from test_gui import opened

from conftest import running_server

pytestmark = pytest.mark.slow  # a real Chromium against a real server

IMG = "<img src=x onerror=alert(1)>"  # CORRIDOR EST, Name and LongName
BOLD = "<b>bold</b>"  # CORRIDOR NORD
DOOR = "<i>D05</i>"  # D05: HALL CENTRAL ↔ CORRIDOR EST
MATERIAL = "<u>Concrete</u>"
PARTICIPANT = "<em>P01</em>"
NOWHERE = "<s>nowhere</s>"
MARKUP = "img, b, i, u, s, em"  # the page itself has none of these elements
ARTEFACT = "oldSpaceGuids_"


def _edited_copy(demo_ifc, path, edit):
    """The demo building, read back from a copy of its IFC that ``edit(model)`` changed."""
    from bimnav.ifc import load_building

    model = ifcopenshell.open(str(demo_ifc))
    edit(model)
    model.write(str(path))
    return load_building(path)


@pytest.fixture(scope="module")
def hostile_building(demo_ifc, tmp_path_factory):
    def edit(model):
        for space in model.by_type("IfcSpace"):
            new = {"CORRIDOR EST": IMG, "CORRIDOR NORD": BOLD}.get(space.LongName)
            if new:
                space.Name = space.LongName = new
        next(d for d in model.by_type("IfcDoor") if d.Name == "D05").Name = DOOR
        next(m for m in model.by_type("IfcMaterial") if m.Name == "Concrete").Name = MATERIAL

    return _edited_copy(demo_ifc, tmp_path_factory.mktemp("hostile") / "hostile.ifc", edit)


@pytest.fixture(scope="module")
def artefact_building(demo_ifc, tmp_path_factory):
    def edit(model):
        for space in model.by_type("IfcSpace"):
            space.LongName = ARTEFACT  # Names (B-100 …) kept
        building = model.by_type("IfcBuilding")[0]
        building.Name = "Pavillon B, exported by another tool"
        for name, pset in ifcopenshell.util.element.get_psets(building).items():
            if name.startswith("BIMNAV_"):  # bimnav's own notes on the demo (its scenario) name rooms by LongName
                ifcopenshell.api.pset.remove_pset(model, product=building, pset=model.by_id(pset["id"]))

    return _edited_copy(demo_ifc, tmp_path_factory.mktemp("artefact") / "artefact.ifc", edit)


def _texts(page, selector):
    return page.locator(selector).all_inner_texts()


def _options(page):
    return page.evaluate("[...document.querySelectorAll('#room-list option')].map(o => o.value)")


def _status_once_it_says(page, words):
    # a refusal stays on the status line for the operator to read (the live state takes it back after)
    return page.wait_for_function("(words) => { const text = document.querySelector('#status').textContent; "
                                  "return text.includes(words) ? text : null; }", arg=words).json_value()


def _route_ends_at(page, label):
    page.wait_for_function("(label) => [...document.querySelectorAll('#route-rooms li')].at(-1)?.textContent === label",
                           arg=label)


def test_names_from_the_model_and_the_user_are_shown_as_text_never_as_markup(hostile_building):
    dialogs = []
    with running_server(hostile_building) as server, opened(server, dialogs=dialogs) as page:
        assert {IMG, BOLD} <= set(_options(page))
        destination = page.get_by_label("Destination")

        destination.fill(BOLD)
        destination.dispatch_event("change")
        assert _texts(page, "#room-details dd")[:2] == [BOLD, BOLD]  # its label and its number

        destination.fill(IMG)
        destination.dispatch_event("change")
        page.get_by_role("button", name="Generate path").click()
        _route_ends_at(page, IMG)
        details = _texts(page, "#room-details dd")
        assert details[:2] == [IMG, IMG] and MATERIAL in details[4]
        assert any(door.startswith(f"{DOOR} → HALL CENTRAL") for door in _texts(page, "#room-details .doors li"))

        page.evaluate(f"bimnav.showRoom({hostile_building.space(BOLD).id!r})")  # as a click on the room does
        page.get_by_role("button", name="Go via this room").click()
        page.wait_for_function(
            "(bold) => [...document.querySelectorAll('#route-rooms li')].some(li => li.textContent === bold)", arg=BOLD)
        assert _texts(page, "#route-rooms li") == ["CORRIDOR OUEST", BOLD, IMG]

        destination.fill(NOWHERE)  # the server's refusal quotes what was typed
        page.get_by_role("button", name="Generate path").click()
        assert f"no room called '{NOWHERE}'" in _status_once_it_says(page, NOWHERE)

        page.locator("#participant").fill(PARTICIPANT)
        page.get_by_role("button", name="Start task").click()
        page.wait_for_function("bimnav.view.study !== null")
        page.get_by_role("button", name="Finish task").click()
        page.wait_for_function("bimnav.view.study === null")
        assert page.locator("#study-result").inner_text().startswith(f"{PARTICIPANT} (semantic):")

        assert page.evaluate(f"document.querySelectorAll({MARKUP!r}).length") == 0
        assert page.evaluate("document.querySelectorAll('img[src=x]').length") == 0
        assert dialogs == []


def test_rooms_whose_long_names_are_a_tools_artefact_are_listed_and_routed_by_their_names(artefact_building):
    names = sorted(s.name for s in artefact_building.spaces)  # B-100 … B-204, all different
    with running_server(artefact_building) as server, opened(server) as page:
        assert sorted(_options(page)) == names

        page.get_by_label("Destination").fill("B-101")
        page.get_by_role("button", name="Generate path").click()
        _route_ends_at(page, "B-101")
        route = _texts(page, "#route-rooms li")
        assert route[0] == "B-100" and len(set(route)) == len(route) >= 3 and ARTEFACT not in route
        assert _texts(page, "#room-details dd")[0] == "B-101"

        page.get_by_label("Destination").fill("B-1O1")  # a letter O for the zero
        page.get_by_role("button", name="Generate path").click()
        status = _status_once_it_says(page, "no room called")
        assert "did you mean 'B-101'" in status and ARTEFACT not in status

        base, token, _ = server
        for door in artefact_building.doors:  # shut CORRIDOR EST off: the refusal names both ends
            if artefact_building.space("B-101").id in door.spaces:
                httpx.post(f"{base}/api/doors", json={"door": door.id}, headers={"X-Bimnav-Token": token})
        page.get_by_label("Destination").fill("B-101")
        page.get_by_role("button", name="Generate path").click()
        status = _status_once_it_says(page, "no route")
        assert "no route from B-100 to B-101" in status and ARTEFACT not in status
