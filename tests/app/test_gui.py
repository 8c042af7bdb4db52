"""The operator GUI in Debian's Chromium (driven by Playwright) against a real server on 127.0.0.1."""

from __future__ import annotations

import contextlib
import functools
import math
from pathlib import Path

import httpx
import pytest

from conftest import ROOT, bimnav_cli, record_pallets_before_d04, running_server, until

pytestmark = pytest.mark.slow  # a real Chromium against a real server

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]
ARTIFACTS = ROOT / "test-artifacts"


@contextlib.contextmanager
def opened(server, *, dialogs=None, bypass_csp=True):
    """The operator page of ``server`` in Chromium, loaded and live.

    The page must neither fail in its scripts nor open a dialog (``alert``…); the dialogs it
    opens are dismissed and listed in ``dialogs``, when given. Playwright's ``wait_for_function``
    evaluates its text in the page, which the page's content security policy forbids: the tests that
    use it open the page past the policy (``bypass_csp``), and
    :func:`test_the_page_works_under_its_own_content_security_policy` opens it under it.
    """
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: install Debian's chromium (scripts/setup.sh does, as root)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        tab = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=bypass_csp)
        errors = []
        dialogs = [] if dialogs is None else dialogs
        tab.on("pageerror", lambda error: errors.append(str(error)))
        tab.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
        base, token, _ = server
        tab.goto(f"{base}/?token={token}")
        tab.wait_for_selector("body[data-mission-state]", state="attached", timeout=15000)  # live
        yield tab
        browser.close()
        assert not errors, f"the page's scripts failed: {errors}"
        assert not dialogs, f"the page opened dialogs: {dialogs}"


def drawn_texts(page) -> list[str]:
    """Every text the map's canvas draws when it redraws (``fillText``'s arguments)."""
    return page.evaluate("""() => {
        const texts = [], fillText = CanvasRenderingContext2D.prototype.fillText;
        CanvasRenderingContext2D.prototype.fillText = function (text, ...rest) {
            texts.push(text); return fillText.call(this, text, ...rest); };
        window.dispatchEvent(new Event("resize"));  // redraws
        CanvasRenderingContext2D.prototype.fillText = fillText;
        return texts; }""")


@pytest.fixture
def page(server):
    with opened(server) as tab:
        yield tab


def _state(server):
    return httpx.get(f"{server[0]}/api/state").json()


def test_the_page_works_under_its_own_content_security_policy(server):
    """No eval here (the policy forbids it): what the page shows is read from the DOM, what the robot
    does from the API."""
    base, _, _ = server
    with opened(server, bypass_csp=False) as tab:
        violations = []
        tab.on("console", lambda m: violations.append(m.text) if "Content Security Policy" in m.text else None)
        assert "token=" not in tab.url  # taken out of the address bar (and the history) at once
        tab.get_by_label("Destination").fill("CORRIDOR EST")
        tab.get_by_role("button", name="Generate path").click()  # a control request: the token in its header
        tab.locator("#route-rooms li").nth(1).wait_for()
        assert tab.locator("#route-rooms li").last.inner_text() == "CORRIDOR EST"
        assert len(httpx.get(f"{base}/api/path").json()["points"]) > 10
        tab.reload()  # the tab keeps its token, though the address no longer holds it
        tab.wait_for_selector("body[data-mission-state]", state="attached")
        tab.get_by_role("button", name="Move Robot").click()
        assert until(lambda: _state(server)["robot"]["speed"] > 0.3)
        tab.get_by_role("button", name="Stop").click()
        tab.wait_for_selector("body[data-mission-state=CANCELED]", state="attached")
    assert violations == []


def test_semantic_mode_generate_move_stop(server, page):
    page.get_by_label("Destination").fill("CORRIDOR EST")
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function("document.querySelectorAll('#route-rooms li').length >= 2")
    assert page.locator("#route-rooms li").last.inner_text() == "CORRIDOR EST"
    assert page.evaluate("bimnav.view.path.length") > 10  # the path is drawn
    before = _state(server)["robot"]
    page.get_by_role("button", name="Move Robot").click()
    assert until(lambda: _state(server)["robot"]["speed"] > 0.3)
    away = f"Math.hypot(bimnav.view.state.robot.x - {before['x']}, bimnav.view.state.robot.y - {before['y']}) > 0.5"
    page.wait_for_function(away)  # the page's arrow follows the live pose
    assert page.locator("#localization").inner_text().startswith("bridge · lidar ·")  # what it steers on
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "gui-semantic.png"))
    print(f"screenshot: {ARTIFACTS / 'gui-semantic.png'}")
    page.get_by_role("button", name="Stop").click()  # the API halts the robot before it answers (test_stress)
    assert until(lambda: _state(server)["robot"]["speed"] == 0.0)
    stopped = _state(server)["robot"]
    assert math.hypot(stopped["x"] - before["x"], stopped["y"] - before["y"]) > 0.5
    # and comes to rest where the robot stopped (its estimate may still settle by a few centimetres)
    page.wait_for_function(f"Math.hypot(bimnav.view.state.robot.x - {stopped['x']}, "
                           f"bimnav.view.state.robot.y - {stopped['y']}) < 0.2")
    assert until(lambda: page.evaluate("document.body.dataset.missionState") == "CANCELED")


def test_a_slider_replans_around_a_hazard(server, page):
    base, token, _ = server
    httpx.post(f"{base}/api/hazards", json={"room": "CORRIDOR NORD"}, headers={"X-Bimnav-Token": token})
    page.get_by_label("Destination").fill("CORRIDOR EST")
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'HALL CENTRAL')")
    slider = page.locator("#w-area")
    slider.fill("10")
    slider.dispatch_event("change")
    page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'CORRIDOR SUD')")
    rooms = page.locator("#route-rooms li").all_inner_texts()
    assert "CORRIDOR NORD" not in rooms and "HALL CENTRAL" not in rooms


def test_basic_mode_click_plan_move(server, page):
    page.get_by_role("tab", name="Basic").click()
    box = page.locator("#map").bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.8, box["y"] + box["height"] * 0.5)  # in CORRIDOR EST
    page.get_by_role("button", name="Plan", exact=True).click()
    assert until(lambda: len(httpx.get(f"{server[0]}/api/path").json()["points"]) > 10)
    page.get_by_role("button", name="Move", exact=True).click()
    assert until(lambda: _state(server)["mission"]["state"] == "MOVING")
    assert _state(server)["mission"]["mode"] == "basic"
    assert _state(server)["route"] is None  # basic mode: A* only, no rooms
    page.get_by_role("button", name="Stop", exact=True).click()
    assert until(lambda: _state(server)["robot"]["speed"] == 0.0)


def test_hybrid_mode_routes_through_an_added_room(server, page):
    page.get_by_label("Destination").fill("CORRIDOR EST")
    page.get_by_label("Destination").dispatch_event("change")
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'HALL CENTRAL')")
    page.evaluate("bimnav.showRoom(bimnav.view.rooms.find(r => r.label === 'BUREAU 201').id)")  # as a click on the room does
    page.get_by_role("button", name="Go via this room").click()
    page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'BUREAU 201')")
    rooms = page.locator("#route-rooms li").all_inner_texts()
    assert rooms[0] == "CORRIDOR OUEST" and rooms[-1] == "CORRIDOR EST" and "BUREAU 201" in rooms


def test_a_scripted_study_in_both_modes_gives_both_tables(server, page, tmp_path):
    """Two scripted participants (Playwright clicking, not people) do the task in both modes, each
    stopping the robot once it has gone its own distance (P02 farther: their times differ)."""
    base = server[0]

    def path() -> list:
        return httpx.get(f"{base}/api/path").json()["points"]

    def replanned(before: list) -> bool:
        return path() not in ([], before)

    def gone(start: dict, metres: float) -> bool:
        robot = _state(server)["robot"]
        return math.hypot(robot["x"] - start["x"], robot["y"] - start["y"]) > metres
    assert "Visit BUREAU 201" in page.locator("#study-task").inner_text()
    for participant in ("P01", "P02"):
        for mode in ("semantic", "basic"):
            page.get_by_role("tab", name=mode.capitalize()).click()
            page.locator("#participant").fill(participant)
            page.get_by_role("button", name="Start task").click()
            page.wait_for_function("bimnav.view.study !== null")
            if mode == "semantic":
                page.get_by_label("Destination").fill("BUREAU 201")
                page.get_by_role("button", name="Generate path").click()
                page.wait_for_function("document.querySelectorAll('#route-rooms li').length >= 2")
                page.get_by_role("button", name="Move Robot").click()
            else:
                box = page.locator("#map").bounding_box()
                page.mouse.click(box["x"] + box["width"] * (0.25 if participant == "P01" else 0.3),
                                 box["y"] + box["height"] * 0.35)
                planned = path()
                page.get_by_role("button", name="Plan", exact=True).click()
                assert until(functools.partial(replanned, planned), 60)  # the basic path, planned
                page.get_by_role("button", name="Move", exact=True).click()
            distance_m = 0.5 if participant == "P01" else 1.0
            assert until(functools.partial(gone, _state(server)["robot"], distance_m), 120)
            page.get_by_role("button", name="Stop", exact=True if mode == "basic" else False).first.click()
            page.get_by_role("button", name="Finish task").click()
            page.wait_for_function("bimnav.view.study === null")
    log = tmp_path / "study.csv"
    log.write_text(httpx.get(f"{base}/api/study/log.csv").text)
    rows = log.read_text().splitlines()
    assert rows[0] == "participant,mode,t_s,kind,name,value"
    assert any(",click,generate," in r for r in rows) and any(",click,map," in r for r in rows)
    out = bimnav_cli("study", "analyze", log)
    assert out.returncode == 0, out.stderr
    assert "Table 2: clicks per minute" in out.stdout and "Table 3: semantic − basic" in out.stdout
    assert "Wilcoxon p =" in out.stdout and "2 participants" in out.stdout


def test_closing_a_door_from_the_room_panel_reroutes(server, page):
    page.get_by_label("Destination").fill("CORRIDOR EST")
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'HALL CENTRAL')")
    page.evaluate("bimnav.showRoom(bimnav.view.rooms.find(r => r.label === 'HALL CENTRAL').id)")
    page.locator(".door-toggle[data-closed='false']").first.click()  # close the hall's first door
    page.wait_for_function("bimnav.view.map.doors.some(d => d.closed)")
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function("![...document.querySelectorAll('#route-rooms li')].some(li => li.innerText === 'HALL CENTRAL')")
    closed = [d for d in httpx.get(f"{server[0]}/api/map").json()["doors"] if d["closed"]]
    assert len(closed) == 1


def test_the_page_is_usable_on_a_1024_by_768_tablet(server, page):
    page.set_viewport_size({"width": 1024, "height": 768})
    page.wait_for_function("window.innerWidth === 1024 && window.innerHeight === 768")
    for name in ("Generate path", "Move Robot", "Stop"):
        box = page.get_by_role("button", name=name, exact=True).bounding_box()
        assert box and box["x"] + box["width"] <= 1024 and box["y"] + box["height"] <= 768
    canvas = page.locator("#map").bounding_box()
    assert canvas["width"] > 400 and canvas["height"] > 400
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "gui-tablet.png"))


def test_set_robot_pose_by_pressing_and_dragging_on_the_map(server, page):
    """Nav2's "2D Pose Estimate": press where the robot is, drag the way it faces."""
    import math

    target = (3.0, 16.0)  # in CORRIDOR OUEST, 4 m north of the robot
    page.get_by_role("button", name="Set robot pose").click()
    box = page.locator("#map").bounding_box()
    px, py = page.evaluate(f"bimnav.transform().to({target[0]}, {target[1]})")
    qx, qy = page.evaluate(f"bimnav.transform().to({target[0]}, {target[1] + 1.0})")  # facing north
    page.mouse.move(box["x"] + px, box["y"] + py)
    page.mouse.down()
    page.mouse.move(box["x"] + qx, box["y"] + qy, steps=5)
    page.mouse.up()
    assert until(lambda: math.dist((_state(server)["robot"]["x"], _state(server)["robot"]["y"]), target) < 0.15)
    robot = _state(server)["robot"]
    assert abs(math.remainder(robot["yaw"] - math.pi / 2, 2 * math.pi)) < 0.1
    assert _state(server)["localization"]["error_m"] > 3.5  # the robot believes the operator, who was wrong


def test_a_beacon_is_located_from_its_row_and_drawn_on_the_map(demo_building):
    with running_server(demo_building, speedup=16.0) as server, opened(server) as page:
        page.wait_for_selector("#locate-A4", timeout=10000)  # the robot hears the test room's beacons
        assert page.locator("#beacons li").count() == 4
        page.get_by_label("Destination").fill("SALLE D'ESSAI")  # the room it stands in, selected
        page.get_by_label("Destination").dispatch_event("change")
        assert page.evaluate("bimnav.view.selected") == demo_building.space("SALLE D'ESSAI").id
        page.locator("#locate-A4").click()
        assert until(lambda: "listening" in page.locator("#survey-status").inner_text()
                      or "surveying" in page.locator("#survey-status").inner_text(), 30)
        page.wait_for_function("document.querySelector('#survey-status').textContent.includes('located')",
                               timeout=90000)
        page.wait_for_function("bimnav.view.beacons.assets.length > 0", timeout=5000)
        asset = page.evaluate("bimnav.view.beacons.assets[0]")
        assert asset["id"] == "A4" and abs(asset["x"] - 6.0) < 0.3 and abs(asset["y"] - 7.3) < 0.3
        assert "◆" in page.locator("#beacons li[data-beacon='A4']").inner_text()
        page.screenshot(path=str(ARTIFACTS / "gui-beacon.png"))


def test_newly_seen_elements_and_deviations_are_drawn_on_the_map(demo_building):
    """What the site state holds (as the finders record it) reaches the map: the element's outline,
    and the deviation's mark with its title."""
    from bimnav.navigation import Site

    site = Site(demo_building)
    record_pallets_before_d04(site, demo_building)
    with running_server(demo_building, site=site) as server, opened(server) as page:
        (element,) = httpx.get(f"{server[0]}/api/elements").json()["elements"]
        xs, ys = zip(*element["outline"][0])
        assert (min(xs), min(ys), max(xs), max(ys)) == pytest.approx((30.4, 21.9, 31.6, 23.1))
        page.wait_for_function("bimnav.view.elements.length === 1 && bimnav.view.deviations.length === 1")
        drawn = drawn_texts(page)
        assert "Door found blocked" in drawn
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "gui-findings.png"))
