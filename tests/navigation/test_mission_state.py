"""The mission's state machine: every transition from every state, legal ones entering the state the
table says and illegal ones raising with nothing changed; the reasons they set and keep."""

from __future__ import annotations

import itertools

import pytest

from bimnav.navigation.mission_state import MissionState, MissionStateMachine, TransitionError

S = MissionState
# how to reach each state from IDLE
ROUTES = {
    S.IDLE: (),
    S.PLANNING: (("plan",),),
    S.MOVING: (("plan",), ("planned",), ("start",)),
    S.PAUSED: (("start",), ("pause", "held")),
    S.CHANGING_STOREY: (("start",), ("change_storey", "riding lift 1")),
    S.SUCCEEDED: (("start",), ("succeed",)),
    S.FAILED: (("fail", "no way"),),
    S.CANCELED: (("start",), ("cancel", "stopped")),
}
GOING_ON = {S.IDLE, S.PLANNING, S.MOVING, S.PAUSED, S.CHANGING_STOREY}
# written out by hand, transition → (the states it may leave, the state it enters)
LEGAL = {
    "plan": ({S.IDLE, S.PLANNING, S.MOVING, S.PAUSED, S.SUCCEEDED, S.FAILED, S.CANCELED}, S.PLANNING),
    "planned": ({S.PLANNING}, S.IDLE),
    "start": ({S.IDLE, S.PLANNING, S.PAUSED, S.CHANGING_STOREY, S.SUCCEEDED, S.FAILED, S.CANCELED}, S.MOVING),
    "pause": ({S.MOVING}, S.PAUSED),
    "resume": ({S.PAUSED}, S.MOVING),
    "change_storey": ({S.MOVING}, S.CHANGING_STOREY),
    "succeed": ({S.MOVING}, S.SUCCEEDED),
    "cancel": (GOING_ON, S.CANCELED),
    "fail": (GOING_ON, S.FAILED),
}
NEEDS_REASON = {"change_storey", "cancel", "fail"}


def machine_in(state: MissionState) -> MissionStateMachine:
    machine = MissionStateMachine()
    for step in ROUTES[state]:
        getattr(machine, step[0])(*step[1:])
    assert machine.state == state
    return machine


def call(machine: MissionStateMachine, transition: str) -> None:
    getattr(machine, transition)(*(("why",) if transition in NEEDS_REASON else ()))


@pytest.mark.parametrize(("state", "transition"), list(itertools.product(MissionState, LEGAL)))
def test_each_transition_from_each_state_enters_its_state_or_raises_leaving_all_as_it_was(state, transition):
    machine = machine_in(state)
    before = (machine.state, machine.reason)
    leaves, enters = LEGAL[transition]
    assert machine.can(transition) == (state in leaves)
    if state in leaves:
        call(machine, transition)
        assert machine.state == enters
    else:
        with pytest.raises(TransitionError, match=f"a mission {state.value} cannot"):
            call(machine, transition)
        assert (machine.state, machine.reason) == before


def test_a_new_machine_is_idle_with_no_reason_and_the_ends_are_the_three_outcomes():
    machine = MissionStateMachine()
    assert (machine.state, machine.reason, machine.ended) == (S.IDLE, "", False)
    assert {s for s in MissionState if machine_in(s).ended} == {S.SUCCEEDED, S.FAILED, S.CANCELED}


def test_planning_clears_the_reason_failing_and_canceling_set_it_the_others_keep_it_unless_given_one():
    machine = machine_in(S.FAILED)
    assert machine.reason == "no way"
    machine.start()  # a mission started again on the old path keeps saying why the last one ended
    assert machine.reason == "no way"
    machine.pause("paused: the robot is silent")
    assert (machine.state, machine.reason) == (S.PAUSED, "paused: the robot is silent")
    machine.resume()
    assert (machine.state, machine.reason) == (S.MOVING, "paused: the robot is silent")
    machine.plan()
    assert (machine.state, machine.reason) == (S.PLANNING, "")
    machine.start()
    machine.change_storey("calling lift 1")
    machine.explain("waiting for lift 1")
    assert (machine.state, machine.reason) == (S.CHANGING_STOREY, "waiting for lift 1")
    machine.cancel("stopped by the operator")
    assert (machine.state, machine.reason) == (S.CANCELED, "stopped by the operator")


def test_the_reason_of_an_ended_mission_cannot_be_changed_and_the_state_cannot_be_assigned():
    machine = machine_in(S.SUCCEEDED)
    with pytest.raises(TransitionError, match="has ended SUCCEEDED"):
        machine.explain("moving again")
    assert machine.reason == ""
    with pytest.raises(AttributeError):
        machine.state = S.MOVING  # type: ignore[misc]
