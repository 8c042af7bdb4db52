"""The mission's state machine: the states a mission goes through and the transitions between them.

A mission goes ``IDLE → PLANNING → MOVING → SUCCEEDED``, or ends ``FAILED`` (with a reason) or
``CANCELED``; ``PAUSED`` holds the robot until it resumes; ``CHANGING_STOREY`` stands at a stair, ramp
or lift (or waits to be carried) between two legs of a route across storeys. The state changes only by
the transitions below; one asked for in a state it does not leave raises :class:`TransitionError`::

    transition      from                                        to
    plan            every state but CHANGING_STOREY             PLANNING
    planned         PLANNING                                    IDLE       (the plan waits for a move)
    start           every state but MOVING                      MOVING
    pause           MOVING                                      PAUSED
    resume          PAUSED                                      MOVING
    change_storey   MOVING                                      CHANGING_STOREY
    succeed         MOVING                                      SUCCEEDED
    cancel          every state but the ends                    CANCELED
    fail            every state but the ends                    FAILED

The reason (what the operator reads beside the state) is set by ``plan``, ``planned``, ``change_storey``,
``cancel`` and ``fail``, kept by the others unless they are given one, and set by
:meth:`MissionStateMachine.explain` while the mission has not ended.
"""

from __future__ import annotations

import enum

from bimnav.errors import BimnavError


class MissionState(enum.StrEnum):
    IDLE = "IDLE"
    PLANNING = "PLANNING"
    MOVING = "MOVING"
    CHANGING_STOREY = "CHANGING_STOREY"  # at a stair, ramp or lift, or waiting to be carried
    PAUSED = "PAUSED"
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"
    CANCELED = "CANCELED"


TERMINAL = frozenset({MissionState.SUCCEEDED, MissionState.FAILED, MissionState.CANCELED})
_ALL = frozenset(MissionState)
_S = MissionState

# transition name → (the states it leaves, the state it enters)
TRANSITIONS: dict[str, tuple[frozenset[MissionState], MissionState]] = {
    "plan": (_ALL - {_S.CHANGING_STOREY}, _S.PLANNING),
    "planned": (frozenset({_S.PLANNING}), _S.IDLE),
    "start": (_ALL - {_S.MOVING}, _S.MOVING),
    "pause": (frozenset({_S.MOVING}), _S.PAUSED),
    "resume": (frozenset({_S.PAUSED}), _S.MOVING),
    "change_storey": (frozenset({_S.MOVING}), _S.CHANGING_STOREY),
    "succeed": (frozenset({_S.MOVING}), _S.SUCCEEDED),
    "cancel": (_ALL - TERMINAL, _S.CANCELED),
    "fail": (_ALL - TERMINAL, _S.FAILED),
}


class TransitionError(BimnavError):
    """A transition asked for in a state it does not leave."""


class MissionStateMachine:
    """The state of one runtime's missions and why it is so; starts ``IDLE``.

    >>> m = MissionStateMachine()
    >>> m.plan(); m.planned(); m.start(); m.fail("blocked"); (m.state.value, m.reason)
    ('FAILED', 'blocked')
    """

    def __init__(self) -> None:
        self._state = MissionState.IDLE
        self._reason = ""

    @property
    def state(self) -> MissionState:
        return self._state

    @property
    def reason(self) -> str:
        return self._reason

    @property
    def ended(self) -> bool:
        return self._state in TERMINAL

    def can(self, transition: str) -> bool:
        """Whether ``transition`` leaves the state the mission is in."""
        return self._state in TRANSITIONS[transition][0]

    def plan(self) -> None:
        self._go("plan", "")

    def planned(self) -> None:
        self._go("planned", "")

    def start(self, reason: str | None = None) -> None:
        self._go("start", self._reason if reason is None else reason)

    def pause(self, reason: str | None = None) -> None:
        self._go("pause", self._reason if reason is None else reason)

    def resume(self, reason: str | None = None) -> None:
        self._go("resume", self._reason if reason is None else reason)

    def change_storey(self, what: str) -> None:
        self._go("change_storey", what)

    def succeed(self) -> None:
        self._go("succeed", self._reason)

    def cancel(self, reason: str) -> None:
        self._go("cancel", reason)

    def fail(self, reason: str) -> None:
        self._go("fail", reason)

    def explain(self, reason: str) -> None:
        """Say why the mission is as it is (the phase of a change of storeys, a recovery going on)."""
        if self.ended:
            raise TransitionError(f"the mission has ended {self._state.value}: its reason stays {self._reason!r}")
        self._reason = reason

    def _go(self, transition: str, reason: str) -> None:
        leaves, enters = TRANSITIONS[transition]
        if self._state not in leaves:
            raise TransitionError(f"a mission {self._state.value} cannot {transition.replace('_', ' ')}")
        self._state, self._reason = enters, reason
