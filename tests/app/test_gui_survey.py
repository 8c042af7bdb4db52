"""The floor survey in the operator GUI (Debian's Chromium, driven by Playwright) against a real server on
127.0.0.1: started from its panel, followed, stopped, and the change view of the runs the site state keeps."""

from __future__ import annotations

import pytest
from test_gui import ARTIFACTS, opened

from bimnav.navigation import Site, SiteStore
from bimnav.navigation.deviation_record import DOOR_BLOCKED, EXTRA_PARTITION, WALL_NOT_BUILT
from conftest import DEMO_SURVEYS, running_server

pytestmark = [pytest.mark.slow, DEMO_SURVEYS]  # a real Chromium against a real server, after two surveys


def test_a_survey_is_started_followed_stopped_and_its_changes_viewed_from_the_page(
        demo_building, demo_survey_runs, tmp_path):
    state, _ = demo_survey_runs(tmp_path)  # run 1 in the design, run 2 in the floor as built
    site = Site(demo_building, store=SiteStore(state))
    with running_server(demo_building, site=site, speedup=50.0) as server, opened(server) as page:
        page.wait_for_selector("#floor-survey-runs li[data-run='2']", timeout=10000)
        page.get_by_label("Coverage per room (%)").fill("85")
        page.locator("#floor-survey-start").click()
        page.wait_for_selector("#floor-survey[data-state='RUNNING']", timeout=15000)
        rooms = {s.id for s in demo_building.spaces if s.storey == server[2].grid.storey}
        listed = page.locator("#floor-survey-rooms li")
        assert {listed.nth(i).get_attribute("data-room") for i in range(listed.count())} == rooms
        assert server[2].surveys.run.request.coverage == pytest.approx(0.85)
        page.wait_for_selector("#floor-survey-rooms li[data-done='true']", timeout=120000)  # a room seen to 85 %
        assert "rooms done" in page.locator("#floor-survey-progress").inner_text()
        page.locator("#floor-survey-stop").click()
        page.wait_for_selector("#floor-survey-resume:not([hidden])", timeout=15000)
        assert "cut short" in page.locator("#floor-survey-progress").inner_text()
        assert server[2].runtime.state.value == "CANCELED"
        page.locator("#changes-open").click()
        page.wait_for_selector("#changes-panel:not([hidden])", timeout=15000)
        assert "run 1 → run 2" in page.locator("#changes-runs").inner_text()
        items = page.locator("#changes-list li")
        new = {items.nth(i).get_attribute("data-kind") for i in range(items.count())
               if items.nth(i).get_attribute("data-status") == "new"}
        assert {WALL_NOT_BUILT, EXTRA_PARTITION, DOOR_BLOCKED} <= new
        assert page.evaluate("bimnav.view.changes.length") == items.count()
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "gui-survey-changes.png"))
