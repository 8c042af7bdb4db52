"""Hostile names in a model (markup, script, ANSI escapes, control and right-to-left characters, a 10 kB
name) reach the operator as text: in the page (Debian's Chromium against a real server), and in the
CLI's reports (``bimnav inspect``, ``bimnav plan``), where no escape or control character reaches the
terminal raw."""

from __future__ import annotations

import subprocess
import unicodedata
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.util.element
import pytest
from test_gui import drawn_texts, opened

from bimnav.app.exports.route_report import route_text
from bimnav.app.sanitize import shown
from conftest import ROOT, bimnav_process, running_server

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
    return bimnav_process(*args, encoding="utf-8", cwd=ROOT)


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


# Markdown's own syntax in a name: a table's pipe, a code span, a javascript: link, emphasis, a tag, a
# line break and a heading after it, a list item
MARKUP = "| `rm -rf` [x](javascript:alert(1)) *bold* _it_ <b>B</b> &amp;\n# HEADING\n- ITEM |"


@pytest.fixture(scope="module")
def markup_building(hostile_ifc, tmp_path_factory):
    """The hostile model with Markdown in the start room's name (CORRIDOR OUEST) and the building's."""
    from bimnav.ifc import load_building

    model = ifcopenshell.open(str(hostile_ifc))
    next(s for s in model.by_type("IfcSpace") if s.Name == "B-100").LongName = MARKUP
    model.by_type("IfcBuilding")[0].Name = "<h1>Pavillon</h1> | B \x1b[31m"
    path = tmp_path_factory.mktemp("markup") / "markup.ifc"
    model.write(str(path))
    building = load_building(path)
    assert building.space("B-100").long_name == MARKUP and "<h1>" in building.name
    return building


def _markdown_shown_as_text(text: str) -> str:
    """``text`` parsed as the report's reader parses it (CommonMark with GitHub's tables, raw HTML
    allowed, as GitHub's renderer allows it): no character a terminal would act on, no raw HTML, no link,
    no heading or list made by a name, every table row as many cells as its header (counted in the
    source, where a parser would drop a row's extra cells); the page it renders to."""
    import re

    from markdown_it import MarkdownIt

    assert _raw_on_a_terminal(text) == []
    parser = MarkdownIt("commonmark", {"html": True}).enable(["table", "strikethrough"])
    tokens = parser.parse(text)
    flat = [t for token in tokens for t in [token, *(token.children or [])]]
    assert not [t.content for t in flat if t.type in ("html_block", "html_inline")]
    assert not [t for t in flat if t.type == "link_open"]
    assert all(t.attrs["src"].endswith(".png") for t in flat if t.type == "image")
    headings = [tokens[i + 1].content for i, t in enumerate(tokens) if t.type == "heading_open"]
    assert not [h for h in headings if h.startswith("HEADING")]  # a heading of its own, made by a name
    assert not [t for t in flat if t.type == "text" and t.content.strip() in ("ITEM", "ITEM |")]
    block: list[int] = []
    for line in text.splitlines() + [""]:  # each table's rows, by their unescaped pipes
        if line.startswith("|"):
            block.append(len(re.findall(r"(?<!\\)\|", line)))
        elif block:
            assert len(set(block)) == 1, block
            block = []
    rows = [t for t in tokens if t.type == "tr_open"]
    assert rows  # the check above saw tables
    html = parser.render(text)
    assert "<script" not in html and "<img src=x" not in html and "<h1>Pavillon" not in html and "<b>B" not in html
    return html


@pytest.mark.slow  # Fig. 11's four missions and one random mission, on the hostile model
def test_the_markdown_reports_show_hostile_names_as_text_in_the_same_table_shape(markup_building, tmp_path):
    from bimnav.app.sanitize import markdown_text
    from bimnav.experiments.hazard import run_hazard_experiment
    from bimnav.experiments.missions import run_missions_experiment
    from bimnav.experiments.runner import assemble
    from bimnav.experiments.uwb_survey import real_logs_section as _real_logs_section
    from bimnav.experiments.uwb_survey import survey_row as _survey_row

    building = markup_building
    # the demo's Fig. 11 scenario with the names changed: B-100 → B-101 (SCRIPT), round HALL CENTRAL (ANSI)
    hazard = run_hazard_experiment(tmp_path / "hazard", cases=[("hostile", building, "B-100", "B-101")], seeds=1)
    assert hazard["buildings"]["hostile"]["hazard"] == ANSI  # the summary keeps the model's text as it is
    run_missions_experiment(tmp_path / "missions", pairs=1, seeds=(0,),
                            cases=[("hostile", building.name, building)])
    text = assemble(tmp_path) and (tmp_path / "README.md").read_text()
    assert text.index("| figure |") < text.index("## A* and the semantic planner")  # the agreement table too
    html = _markdown_shown_as_text(text)
    # each name's characters, as the report's reader sees them: the markup as text
    assert "&lt;script&gt;window.pwned = 1&lt;/script&gt;" in html and "&lt;h1&gt;Pavillon&lt;/h1&gt; | B" in html
    assert "`rm -rf` [x](javascript:alert(1)) *bold* _it_ &lt;b&gt;B&lt;/b&gt; &amp;amp;\\n# HEADING" in html
    assert shown(ANSI) in html and markdown_text(ANSI) in text  # escapes written out, not sent
    # the UWB section's rows, with anchors and reasons from a user's log
    rows = _real_logs_section({"<i>log</i>": [{"anchor": MARKUP, "error_m": None, "plain_error_m": 0.3,
                                                "quality": "poor", "windows": 0, "ranges_gated": 2}]})
    rows += ("\n| beacon | result | error (m) | windows | robot time (s) | collisions |\n|---|---|---|---|---|---|\n"
             + _survey_row({"id": SCRIPT, "phase": "failed", "reason": f"lost {MARKUP} {HUGE}", "sim_time_s": 1.0,
                            "collisions": 0}) + "\n")
    _markdown_shown_as_text(rows)
    assert HUGE not in rows and len(markdown_text(HUGE)) < 200


def test_the_map_preview_draws_hostile_names_as_text(hostile_ifc, tmp_path):
    """preview.png labels rooms by their names: a name with ``$`` would be a matplotlib formula (and an
    unmatched one would stop the picture), control characters would be missing glyphs."""
    model = ifcopenshell.open(str(hostile_ifc))
    next(s for s in model.by_type("IfcSpace") if s.Name == "B-105").LongName = r"COST $\frac{ PLAN $"
    model.write(str(tmp_path / "tex.ifc"))
    out = _bimnav("map", tmp_path / "tex.ifc", "-o", tmp_path / "map")
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "map" / "preview.png").read_bytes()[:4] == b"\x89PNG"


MEGA = "\x07\x1b[31mATELIER " + "X" * 10_000_000  # 10 MB, a bell and an escape in it


@pytest.mark.slow  # two commands on a 10 MB name
def test_a_ten_megabyte_name_with_control_characters_makes_a_bounded_report_and_a_bcf_that_is_xml(demo_ifc, tmp_path):
    import xml.etree.ElementTree as ET
    import zipfile

    from bimnav.navigation import SiteStore

    model = ifcopenshell.open(str(demo_ifc))
    space = next(s for s in model.by_type("IfcSpace") if s.Name == "B-103")
    space.LongName = MEGA
    model.write(str(tmp_path / "mega.ifc"))
    store = SiteStore(tmp_path / "site.db")
    store.set_hazard(space.GlobalId)  # a finding that names the room: in the BCF and in the report
    store.close()
    report = _bimnav("report", tmp_path / "mega.ifc", "--state", tmp_path / "site.db", "-o", tmp_path / "report")
    assert report.returncode == 0, report.stderr[-2000:]
    page = (tmp_path / "report" / "index.html").read_text(encoding="utf-8")
    assert len(page) < 1_000_000 and "\x07" not in page and "\x1b" not in page
    assert "\\x07\\x1b[31mATELIER XXX" in page  # what the name says, visibly, and cut
    bcf = _bimnav("bcf", tmp_path / "mega.ifc", "--state", tmp_path / "site.db", "-o", tmp_path / "findings.bcf")
    assert bcf.returncode == 0, bcf.stderr[-2000:]
    with zipfile.ZipFile(tmp_path / "findings.bcf") as archive:
        documents = {n: archive.read(n) for n in archive.namelist() if n.endswith((".bcf", ".bcfv", ".version",
                                                                                    ".xml", "markup.bcf"))}
    assert any(name.endswith("markup.bcf") for name in documents)
    for name, data in documents.items():
        ET.fromstring(data)  # every document is XML a BIM tool can read
        assert len(data) < 100_000, name
    markups = b"".join(data for name, data in documents.items() if name.endswith("markup.bcf")).decode()
    assert "Construction zone: " in markups and "\\x07\\x1b[31mATELIER XXX" in markups
