"""The operator side and the twin in two processes over real DDS: ``bimnav twin --ros2`` and ``bimnav
serve --robot ros2``, driven through the HTTP API, watched from a third node in this process.

Each test has a domain of its own (ros2_domains) and waits for states under deadlines.
"""

from __future__ import annotations

import math
import os
import time
from contextlib import contextmanager

import httpx
import pytest
from ros2_domains import fresh_domain
from ros2_processes import (
    HEADERS,
    START_DEADLINE_S,
    TOKEN,
    Process,
    dds_env,
    free_port,
    state,
    twin_and_operator,
    until,
)

from bimnav.app.services.robot_backends import SILENCE_S
from bimnav.navigation.config import MissionConfig
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.node import Node

pytestmark = [pytest.mark.slow, pytest.mark.serial]  # real time over DDS
CONTROL_PERIOD_S = 1.0 / MissionConfig().control_rate_hz


class Watcher:
    """A third node: what goes on the twin's cmd_vel and odom, with the time each arrived here."""

    def __init__(self, domain: int) -> None:
        self.node = Node("watcher", domain_id=domain, discovery_info=False)
        self.commands: list[tuple[float, float, float]] = []  # (monotonic s, v, w)
        self.speeds: list[tuple[float, float]] = []  # (monotonic s, odometry's forward speed)
        self.node.subscription("cmd_vel", msgs.Twist, qos.DEFAULT,
                               callback=lambda m: self.commands.append((time.monotonic(), *convert.velocity(m))))
        self.node.subscription("odom", msgs.Odometry, qos.SENSOR_DATA,
                               callback=lambda m: self.speeds.append((time.monotonic(), m.twist.twist.linear.x)))

    def speed(self) -> float:
        return self.speeds[-1][1] if self.speeds else 0.0


def test_the_demo_mission_over_dds_succeeds_without_collision_in_at_most_1_5x_the_in_process_time(
        demo_building, demo_ifc):
    from bimnav.app.services.simulate import SimulationRequest, simulate

    in_process, _ = simulate(demo_building, SimulationRequest(start="CORRIDOR OUEST", goal="CORRIDOR EST"))
    assert in_process.outcome == "SUCCEEDED"
    with twin_and_operator(demo_ifc, fresh_domain()) as (twin, base):
        assert state(base)["mission"]["room"] == "CORRIDOR OUEST"  # the operator side assumes the scenario's start
        moving = httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR EST"}, headers=HEADERS, timeout=10)
        started_s = moving.raise_for_status().json()["time_s"]
        done = until(lambda: (s := state(base))["mission"]["state"] in ("SUCCEEDED", "FAILED", "CANCELED") and s,
                     "end of the mission", 1.5 * in_process.sim_time_s + 10, every_s=0.1)
        assert done["mission"]["state"] == "SUCCEEDED", done["mission"]
        assert "truth" not in done["localization"] and done["link"] == {"kind": "ros2", "silent": False}
        twin.end()
        summary = twin.json_line("summary", 10)
    elapsed_s = done["time_s"] - started_s  # the robot's clock: the stamps of the twin's odometry
    assert summary["collisions"] == 0
    assert elapsed_s <= 1.5 * in_process.sim_time_s, (elapsed_s, in_process.sim_time_s)
    assert math.dist((done["robot"]["x"], done["robot"]["y"]),
                     (summary["true_pose"]["x"], summary["true_pose"]["y"])) < 0.5  # it is where it believes


CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]  # ../shared/TESTING.md


@contextmanager
def operator_page(base: str):
    """The operator page in Debian's Chromium, live on the ROS 2 robot; its scripts must not fail."""
    from playwright.sync_api import sync_playwright

    if not os.path.exists(CHROMIUM):
        pytest.fail(f"{CHROMIUM} is missing: install Debian's chromium (scripts/setup.sh does, as root)")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)  # wait_for_function evaluates
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(f"{base}/?token={TOKEN}")
        page.wait_for_function("window.bimnav && bimnav.view.state && bimnav.view.state.link.kind === 'ros2'",
                               timeout=15000)
        yield page
        browser.close()
    assert not errors, f"the page's scripts failed: {errors}"


def test_stop_halts_the_twin_and_a_killed_twin_pauses_the_mission_with_no_command_after_and_the_page_says_so(
        demo_ifc):
    from conftest import ROOT

    domain = fresh_domain()
    watcher = Watcher(domain)
    try:
        with twin_and_operator(demo_ifc, domain) as (twin, base), operator_page(base) as page:
            assert "truth" not in page.locator("#localization").inner_text()  # a robot on the wire has none
            assert page.locator("#link-warning").is_hidden()
            httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR EST"}, headers=HEADERS,
                       timeout=10).raise_for_status()
            until(lambda: watcher.speed() > 0.3, "the twin moving", 20)
            asked_at = time.monotonic()
            stop = httpx.post(f"{base}/api/mission/stop", headers=HEADERS, timeout=5).raise_for_status()
            stopped_at, speed_at_stop = time.monotonic(), watcher.speed()
            assert stop.json()["mission"]["state"] in ("MOVING", "CANCELED")
            # the zero command reaches the twin within two control periods of the API's answer; the twin
            # then brakes at its limit
            zero = until(lambda: next((t for t, v, w in watcher.commands if t >= asked_at and v == w == 0.0), None),
                         "a zero command", 5, every_s=0.005)
            assert zero - stopped_at <= 2 * CONTROL_PERIOD_S
            braking_s = speed_at_stop / 1.0  # the Jackal's 1 m/s² (RobotSpec.max_accel_mps2)
            until(lambda: watcher.speed() == 0.0, "the twin standing still", 2 * CONTROL_PERIOD_S + braking_s + 0.3,
                  every_s=0.01)
            assert state(base)["mission"]["state"] == "CANCELED"

            httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR EST"}, headers=HEADERS,
                       timeout=10).raise_for_status()
            until(lambda: watcher.speed() > 0.3, "the twin moving again", 20)
            twin.popen.kill()  # a killed process: no goodbye on the wire
            killed_at = time.monotonic()
            paused = until(lambda: (s := state(base))["link"]["silent"] and s, "the silence reported", 5, every_s=0.02)
            reported_at = time.monotonic()
            assert paused["mission"]["state"] == "PAUSED" and "silent" in paused["mission"]["reason"]
            assert reported_at - killed_at <= SILENCE_S + 1.0
            page.wait_for_function("document.body.dataset.missionState === 'PAUSED'", timeout=5000)
            banner = page.locator("#link-warning")
            assert banner.is_visible() and "silent" in banner.inner_text() and "Move" in banner.inner_text()
            artifacts = ROOT / "test-artifacts"
            artifacts.mkdir(exist_ok=True)
            page.screenshot(path=str(artifacts / "gui-ros2-silent.png"))
            print(f"screenshot: {artifacts / 'gui-ros2-silent.png'}")
            time.sleep(max(0.0, reported_at + 1.0 - time.monotonic()))  # listen a while: nothing but zeros may come
            after = [(v, w) for t, v, w in watcher.commands if t > reported_at]
            assert all(v == w == 0.0 for v, w in after), after
            refused = httpx.post(f"{base}/api/mission/move", json={}, headers=HEADERS, timeout=5)
            assert refused.status_code == 400 and "silent" in refused.json()["detail"]
    finally:
        watcher.node.close()


def test_the_twin_shows_itself_and_its_building_in_foxglove(demo_ifc):
    """``twin --ros2 --foxglove PORT``: besides the wire, a Foxglove client sees the twin's pose and map
    advertised and gets the building's triangles on ``/building`` once they are read."""
    from foxglove_client import first_message

    live = free_port()
    twin = Process(["twin", str(demo_ifc), "--ros2", "--foxglove", str(live)], dds_env(fresh_domain()))
    try:
        assert twin.json_line("foxglove", START_DEADLINE_S).endswith(f":{live}")
        topics, building = first_message(live, "/building", wait_for={"/robot/pose", "/map"})
        assert {"/scan", "/robot/pose", "/map"} <= topics
        assert len(building) > 100_000  # the demo's walls, doors and glass as triangles
        twin.json_line("ready", START_DEADLINE_S)
    finally:
        twin.end()
