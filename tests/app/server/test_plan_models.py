"""The survey plans' bodies: what a save takes (a share in (0, 1], hours above zero, a name) and refuses
before the site state is touched, and what a plan's view may say of its state."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from bimnav.app.server.plan_models import SurveyPlanRequest, SurveyPlanView


def test_a_save_takes_the_survey_s_selection_with_its_defaults():
    request = SurveyPlanRequest(name="evening")
    assert (request.rooms, request.coverage, request.schedule, request.timezone, request.replace) == (
        [], 0.9, None, None, False)


@pytest.mark.parametrize("bad", [{"name": ""}, {"name": "x" * 101}, {"coverage": 0}, {"coverage": 1.5},
                                 {"coverage": float("nan")}, {"stale_hours": 0}, {"stale_hours": float("inf")}])
def test_a_save_refuses_what_no_survey_takes(bad):
    with pytest.raises(ValidationError):
        SurveyPlanRequest.model_validate({"name": "evening"} | bad)


def test_a_plan_is_idle_waiting_or_running_only():
    view = {"name": "p", "rooms": [], "storey": None, "stale_hours": None, "coverage": 0.9, "dock": None,
            "hazards": [], "closed_doors": [], "schedule": None, "timezone": "UTC", "next_run": None, "due": False,
            "last_started": None, "runs": [], "last_run": None}
    assert SurveyPlanView.model_validate(view | {"state": "waiting"}).state == "waiting"
    with pytest.raises(ValidationError):
        SurveyPlanView.model_validate(view | {"state": "sleeping"})
