"""A hand-over in the operator GUI (Debian's Chromium against a real server): the operator sends the robot
to a room upstairs that only an operator's carrying reaches, the page asks to carry it and shows
Continue, and once pressed the robot drives on and the page follows it to the upper storey."""

from __future__ import annotations

import pytest
from test_gui import ARTIFACTS, _state, opened

from conftest import running_server, until
from small_buildings import two_floors

pytestmark = pytest.mark.slow  # a real Chromium against a real server


def test_the_operator_carries_the_robot_upstairs_presses_continue_and_the_page_follows_it():
    with running_server(two_floors(), speedup=8.0) as server, opened(server) as page:
        _, _, session = server
        with session.lock:  # the lift is out of service, and the operator has allowed hand-overs
            session.site.set_out_of_service("LF")
            session.site.set_handover_allowed(True)
        assert page.evaluate("bimnav.view.map.storey") == "L0"
        continue_button = page.get_by_role("button", name="Continue")
        assert continue_button.is_hidden()
        options = page.evaluate("[...document.querySelectorAll('#room-list option')].map(o => [o.value, o.label])")
        assert options == [["Hall", "Hall"], ["Stair 0", "Stair 0"], ["Office", "Office (Upper)"],
                           ["Stair 1", "Stair 1 (Upper)"]]  # this storey's rooms first, then the other's
        destination = page.get_by_label("Destination")
        destination.fill("Office")
        destination.dispatch_event("change")
        page.get_by_role("button", name="Generate path").click()
        page.wait_for_function("[...document.querySelectorAll('#route-rooms li')].at(-1)?.textContent === 'Office'")
        page.get_by_role("button", name="Move Robot").click()
        continue_button.wait_for(state="visible", timeout=60000)
        mission = _state(server)["mission"]
        assert (mission["state"], mission["awaiting_operator"], mission["storey"]) == ("CHANGING_STOREY", True, "L0")
        page.wait_for_function("document.querySelector('#status').textContent"
                               ".includes('waiting for the operator: carry the robot by Stair A')")
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "gui-handover.png"))
        print(f"screenshot: {ARTIFACTS / 'gui-handover.png'}")
        continue_button.click()
        assert until(lambda: _state(server)["mission"]["state"] == "SUCCEEDED", 60)
        page.wait_for_function("bimnav.view.map.storey === 'L1'")
        assert page.locator("#storey").input_value() == "L1"
        assert continue_button.is_hidden()
        assert _state(server)["mission"]["storey"] == "L1"
