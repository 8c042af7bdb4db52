"""Every robot backend the CLI offers is one the API's state can name (a nav2 session's /api/state was a
500: its link kind was not in the schema)."""

from __future__ import annotations

import typing

from bimnav.app.server.models import RobotLinkState
from bimnav.app.services.robot_backends import BACKENDS
from bimnav.cli._options import ROBOTS


def test_the_state_names_every_backend():
    kinds = set(typing.get_args(RobotLinkState.model_fields["kind"].annotation))
    assert set(BACKENDS) == set(ROBOTS) == kinds
