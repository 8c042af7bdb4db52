"""The operator page lists the survey plans (name, next run, last run with its outcome), under its own
content security policy, in Debian's Chromium against a real server on 127.0.0.1."""

from __future__ import annotations

import pytest
from test_gui import ARTIFACTS, opened

from conftest import running_server

pytestmark = pytest.mark.slow  # a real Chromium against a real server


def test_the_plans_list_shows_each_plan_s_next_and_last_run(demo_building, tmp_path):
    from bimnav.app.services.survey_plans import SurveyPlan, save_plan
    from bimnav.navigation import Site, SiteStore

    store = SiteStore(tmp_path / "site.db")
    save_plan(store, SurveyPlan("<b>nightly<b>", rooms=("BUREAU 201",), schedule="0 18 * * *",
                                timezone="Europe/Paris", created_s=1.7e9))
    save_plan(store, SurveyPlan("by hand", timezone="UTC", created_s=1.7e9))
    run = store.record_survey_run(1.7e9 + 60, 1.7e9 + 660, {"outcome": "INCOMPLETE"})
    store.add_survey_plan_run("by hand", run)
    with running_server(demo_building, site=Site(demo_building, store=store)) as server, \
            opened(server, bypass_csp=False) as page:
        page.locator("#survey-plans li[data-plan]").nth(1).wait_for(timeout=15000)
        items = page.locator("#survey-plans li[data-plan]")
        assert [items.nth(i).get_attribute("data-plan") for i in range(2)] == ["<b>nightly<b>", "by hand"]
        nightly, by_hand = items.nth(0), items.nth(1)
        assert nightly.locator(".plan-name").inner_text() == "<b>nightly<b>"  # text, never markup
        assert page.locator("#survey-plans b").count() == 0
        assert nightly.locator(".plan-next").inner_text() == "next 2023-11-15 18:00 (UTC+01:00)"  # Paris, winter
        assert nightly.locator(".plan-last").inner_text() == "never run"
        assert by_hand.locator(".plan-next").inner_text() == "by hand only"
        assert by_hand.locator(".plan-last").inner_text() == f"last run {run}: INCOMPLETE, 2023-11-14 22:14 (UTC+00:00)"
        ARTIFACTS.mkdir(exist_ok=True)
        shot = ARTIFACTS / "gui-survey-plans.png"
        page.locator("#plans-panel").screenshot(path=str(shot))
        print(f"screenshot: {shot}")
