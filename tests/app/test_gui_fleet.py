"""The operator page with a fleet, in Debian's Chromium against a real server of two simulated robots:
each robot drawn in its own colour, the robot picker commands one, the fleet panel shows both."""

from __future__ import annotations

import math

import httpx
import pytest
from test_gui import ARTIFACTS, opened

pytestmark = pytest.mark.slow  # a real Chromium against a real server

GOALS = ("HALL CENTRAL", "CORRIDOR NORD", "CORRIDOR OUEST", "BUREAU 201")


def _robots(base: str) -> dict[str, dict]:
    return {r["id"]: r for r in httpx.get(f"{base}/api/robots").json()["robots"]}


def _command(page, robot: str, goal: str) -> None:
    """Pick ``robot`` in the picker, plan to ``goal`` and move, as an operator does."""
    page.get_by_label("Robot").select_option(robot)
    page.wait_for_function(f"bimnav.view.state && document.querySelector('#fleet li.picked').dataset.robot === '{robot}'")
    page.get_by_label("Destination").fill(goal)
    page.get_by_role("button", name="Generate path").click()
    page.wait_for_function(f"[...document.querySelectorAll('#route-rooms li')].at(-1)?.innerText === {goal!r}")
    page.get_by_role("button", name="Move Robot").click()


def test_two_robots_commanded_from_the_page_both_move_each_drawn_in_its_colour(fleet_server):
    base, token, _ = fleet_server
    headers = {"X-Bimnav-Token": token}
    start = _robots(base)
    rooms = {robot["room"] for robot in start.values()}
    goals = dict(zip(start, [g for g in GOALS if g not in rooms]))
    with opened(fleet_server) as page:
        page.wait_for_selector("#fleet li[data-robot=r2]")
        assert page.get_by_label("Robot").is_visible()
        assert page.locator("#fleet li").all_inner_texts()[0].startswith("r1")
        for robot, goal in goals.items():
            _command(page, robot, goal)
        # both move in the page's own view of the fleet (its panel, and the poses it draws)
        page.wait_for_function("""(start) => bimnav.view.fleet.length === 2 && bimnav.view.fleet.every((r) =>
            Math.hypot(r.pose.x - start[r.id][0], r.pose.y - start[r.id][1]) > 1.0 && r.path.length > 1)""",
                               arg={name: [r["pose"]["x"], r["pose"]["y"]] for name, r in start.items()}, timeout=60000)
        assert set(page.locator("#fleet li").evaluate_all("rows => rows.map((r) => r.dataset.status)")) <= {
            "MOVING", "PAUSED", "SUCCEEDED"}
        colours = page.evaluate("bimnav.view.fleet.map((r) => bimnav.colour(r.id))")
        assert len(set(colours)) == 2
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "gui-fleet.png"))
        page.get_by_role("button", name="Stop").click()  # the robot picked last: r2
        page.wait_for_selector("body[data-mission-state=CANCELED], body[data-mission-state=SUCCEEDED]",
                               state="attached")
    moved = _robots(base)
    for robot in start:
        assert math.dist((start[robot]["pose"]["x"], start[robot]["pose"]["y"]),
                         (moved[robot]["pose"]["x"], moved[robot]["pose"]["y"])) > 1.0
    assert moved["r2"]["status"] in ("CANCELED", "SUCCEEDED")
    httpx.post(f"{base}/api/robots/r1/mission/stop", headers=headers).raise_for_status()


def _moved(page, robot: str, start: dict, metres: float) -> None:
    """Wait until the page's view of the fleet has ``robot`` ``metres`` or more from where it stood."""
    page.wait_for_function("([id, x, y, m]) => { const r = bimnav.view.fleet.find((r) => r.id === id);"
                           " return r && Math.hypot(r.pose.x - x, r.pose.y - y) >= m; }",
                           arg=[robot, start[robot]["pose"]["x"], start[robot]["pose"]["y"], metres], timeout=60000)


def test_a_survey_goes_to_the_robot_chosen_in_the_panel_and_only_it_drives_and_a_split_ones_parts_are_shown(
        fleet_server):
    base, token, _ = fleet_server
    with opened(fleet_server) as page:
        page.wait_for_selector("#floor-survey-who:not([hidden])")
        choice = page.get_by_label("Surveyed by")
        assert page.locator("#floor-survey-robot option").evaluate_all("os => os.map((o) => o.value)") == [
            "r1", "r2", "any", "all"]
        assert choice.input_value() == "r1"  # the robot picked on the page
        start = _robots(base)
        choice.select_option("r2")
        page.locator("#floor-survey-start").click()
        # the page follows the robot that took it: its survey, its progress
        page.wait_for_selector("#floor-survey[data-robot=r2][data-state=RUNNING]", timeout=30000)
        assert page.get_by_label("Robot").input_value() == "r2"
        assert page.locator("#floor-survey-progress").inner_text().startswith("r2: RUNNING · stop ")
        _moved(page, "r2", start, 1.0)
        now = _robots(base)
        assert now["r2"]["status"] == "MOVING" and now["r1"]["status"] != "MOVING"
        assert math.dist((start["r1"]["pose"]["x"], start["r1"]["pose"]["y"]),
                         (now["r1"]["pose"]["x"], now["r1"]["pose"]["y"])) < 0.3
        r1 = httpx.get(f"{base}/api/robots/r1/survey").json()["survey"]
        assert r1 is None or r1["state"] != "RUNNING"
        assert page.locator("#floor-survey-parts li").count() == 0  # not split
        page.locator("#floor-survey-stop").click()
        page.wait_for_selector("#floor-survey-start:not([hidden])", timeout=15000)
        assert httpx.get(f"{base}/api/robots/r2/survey").json()["survey"]["state"] != "RUNNING"
        # a survey split across both (two offices, to plan it quickly): a line for each robot's part
        page.wait_for_function("bimnav.view.fleet.every((r) => r.status !== 'MOVING')")
        given = httpx.post(f"{base}/api/survey", json={"robot": "all", "rooms": ["BUREAU 201", "BUREAU 202"]},
                           headers={"X-Bimnav-Token": token}, timeout=60)
        assert given.status_code == 200, given.text
        page.wait_for_selector("#floor-survey-parts li[data-robot=r2]", state="attached", timeout=15000)
        rows = page.locator("#floor-survey-parts li")
        assert rows.evaluate_all("rows => rows.map((r) => r.dataset.robot)") == ["r1", "r2"]
        # a part given no office ends at once; one given some drives: its line says its stop
        page.wait_for_selector("#floor-survey-parts li[data-state=RUNNING]", timeout=15000)
        assert "stop " in page.locator("#floor-survey-parts li[data-state=RUNNING]").first.inner_text()
        page.locator("#floor-survey-stop").click()  # every part
        page.wait_for_selector("#floor-survey-start:not([hidden])", timeout=15000)
    split = httpx.get(f"{base}/api/survey").json()["fleet"]
    assert split["robots"] == ["r1", "r2"] and split["state"] == "ENDED"
    assert all(r["status"] != "MOVING" for r in _robots(base).values())
