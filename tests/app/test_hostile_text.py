"""Hostile names in a model (markup, script, ANSI escapes, control and right-to-left characters, a 10 kB
name) reach the operator as text: in the page (Debian's Chromium against a real server), and in the
CLI's reports (``bimnav inspect``, ``bimnav plan``), where no escape or control character reaches the
terminal raw."""

from __future__ import annotations

import subprocess
import sys
import unicodedata
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.util.element
import pytest
from test_gui import drawn_texts, opened

from bimnav.app.route_report import route_text
from bimnav.app.text import shown
from conftest import ROOT, running_server

SCRIPT = '<script>window.pwned = 1</script><img src=x onerror="window.pwned = 2">'  # B-101, was CORRIDOR EST
ANSI = "\x1b[2J\x1b[31mHALL\x1b]0;owned\x07\r\x08 CENTRAL\x1b[0m"  # B-104: clears, recolours, retitles, rewinds
RTL = "\u202eDRON RODIRROC\u2066 \u200f\u2069"  # B-102: an override, an isolate, a mark
HUGE = "SUD " * 2499 + "SUD!"  # B-103: 10 kB (the reader strips an end space)
DOOR = "\x1b[5mD05\x1b[0m"  # HALL CENTRAL <-> CORRIDOR EST
NAMES = {"B-101": SCRIPT, "B-104": ANSI, "B-102": RTL, "B-103": HUGE}
ARTEFACTS = ROOT / "test-artifacts"


@pytest.fixture(scope="module")
def hostile_ifc(demo_ifc, tmp_path_factory) -> Path:
    model = ifcopenshell.open(str(demo_ifc))
    for space in model.by_type("IfcSpace"):
        space.LongName = NAMES.get(space.Name, space.LongName)
    next(d for d in model.by_type("IfcDoor") if d.Name == "D05").Name = DOOR
    building = model.by_type("IfcBuilding")[0]
    for name, pset in ifcopenshell.util.element.get_psets(building).items():
        if name.startswith("BIMNAV_"):  # the demo's scenario names rooms by the LongNames changed here
            ifcopenshell.api.pset.remove_pset(model, product=building, pset=model.by_id(pset["id"]))
    path = tmp_path_factory.mktemp("hostile_text") / "hostile.ifc"
    model.write(str(path))
    return path


@pytest.fixture(scope="module")
def hostile_building(hostile_ifc):
    from bimnav.ifc import load_building

    building = load_building(hostile_ifc)
    # the model kept every character: what follows tests the showing, not the reading
    assert {building.space(number).long_name for number in NAMES} == set(NAMES.values())
    assert DOOR in {d.name for d in building.doors}
    return building


def _raw_on_a_terminal(text: str) -> list[str]:
    """The characters of ``text`` that a terminal would act on or hide rather than show (a newline apart)."""
    return sorted({repr(c) for c in text if c != "\n" and unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp")})


def _bimnav(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bimnav", *map(str, args)], capture_output=True, text=True,
                          encoding="utf-8", timeout=300, cwd=ROOT)


def test_the_escaping_helper_shows_every_control_format_and_separator_character_and_cuts_long_names():
    assert shown(ANSI) == "\\x1b[2J\\x1b[31mHALL\\x1b]0;owned\\x07\\r\\x08 CENTRAL\\x1b[0m"
    assert shown(RTL) == "\\u202eDRON RODIRROC\\u2066 \\u200f\\u2069"
    assert shown(SCRIPT) == SCRIPT  # markup is harmless on a terminal: printed as it is
    assert shown("Salle d'essai · 2ᵉ étage — 北") == "Salle d'essai · 2ᵉ étage — 北"  # letters are left alone
    assert shown(HUGE) == HUGE[:120] + "… (10000 characters)"
    assert shown("\u2028\U000e0041") == "\\u2028\\U000e0041"  # a line separator, a tag character


def test_inspect_and_plan_print_hostile_names_escaped_and_cut(hostile_ifc, hostile_building):
    inspected = _bimnav("inspect", hostile_ifc)
    assert inspected.returncode == 0, inspected.stderr
    planned = _bimnav("plan", hostile_ifc, "--from", "B-102", "--to", "B-101", "--via", "B-104")
    assert planned.returncode == 0, planned.stderr
    for out in (inspected.stdout, planned.stdout):
        assert _raw_on_a_terminal(out) == []
        assert max(map(len, out.splitlines())) < 1000
    assert shown(ANSI)[:26] in inspected.stdout and shown(RTL)[:26] in inspected.stdout  # its columns cut names
    assert "\\x1b[5mD05\\x1b[0m" in inspected.stdout
    route = planned.stdout.splitlines()[0]
    assert route.startswith(shown(RTL) + " -> ") and shown(ANSI) in route and route.endswith(SCRIPT)


def test_a_route_report_through_the_hostile_rooms_names_each_one_escaped(hostile_building):
    from bimnav.navigation import Site

    building = hostile_building
    route = Site(building).planner.route(building.space("B-103").id, building.space("B-101").id,
                                         via=(building.space("B-104").id,))
    text = route_text(route)
    assert _raw_on_a_terminal(text) == [] and shown(HUGE) in text and HUGE not in text


@pytest.mark.slow  # a real Chromium against a real server
def test_the_page_shows_hostile_names_as_the_text_they_are_and_runs_none_of_them(hostile_building):
    ARTEFACTS.mkdir(exist_ok=True)
    dialogs: list[str] = []
    with running_server(hostile_building) as server, opened(server, dialogs=dialogs) as page:
        scripts = page.evaluate("document.scripts.length")
        options = page.evaluate("[...document.querySelectorAll('#room-list option')].map(o => o.value)")
        assert set(NAMES.values()) <= set(options)  # every character as the model has it
        for number, name in NAMES.items():  # as a click on the room in the map does
            page.evaluate(f"bimnav.showRoom({hostile_building.space(number).id!r})")
            page.wait_for_function("(name) => document.querySelector('#room-details dd')?.textContent === name",
                                   arg=name)
        destination = page.get_by_label("Destination")
        destination.fill(SCRIPT)  # typed (an input takes no line breaks: the ANSI name is picked, not typed)
        destination.dispatch_event("change")
        page.get_by_role("button", name="Generate path").click()
        page.wait_for_function("(name) => [...document.querySelectorAll('#route-rooms li')].at(-1)?.textContent"
                               " === name", arg=SCRIPT)
        page.evaluate(f"bimnav.showRoom({hostile_building.space('B-103').id!r})")
        page.wait_for_function("(name) => document.querySelector('#room-details dd')?.textContent === name", arg=HUGE)
        # the 10 kB name stays in its panel: it wraps and is clipped, and the page does not widen
        assert page.evaluate("document.documentElement.scrollWidth <= window.innerWidth")
        assert page.evaluate("document.querySelector('#room-details dd').getBoundingClientRect().height") < 200
        # the map's labels, drawn where no bidi isolation holds: escaped as the CLI escapes them, and cut
        drawn = drawn_texts(page)
        for name in NAMES.values():
            expected = shown(name, max_chars=40).split("… (")[0] + ("…" if len(name) > 40 else "")
            assert expected in drawn
        assert not any(_raw_on_a_terminal(text) for text in drawn)
        page.screenshot(path=str(ARTEFACTS / "hostile-names.png"))
        print(f"\nscreenshot: {ARTEFACTS / 'hostile-names.png'}")
        assert page.evaluate("window.pwned") is None
        assert page.evaluate("document.scripts.length") == scripts
        assert page.evaluate("document.querySelectorAll('img[src=x]').length") == 0
    assert dialogs == []
