"""The beacon panel over the narrow host it reads (no operator session): who was heard and how often,
a survey only of a beacon heard and of known height, watching the drive until the panel is reset."""

from __future__ import annotations

import threading

import pytest

from bimnav.app.server.beacons import BeaconPanel
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import UwbRange
from bimnav.navigation import GroundTruthPose, MissionRuntime, Site
from bimnav.sim import Simulator, build_world
from small_buildings import two_rooms


class Host:
    def __init__(self):
        self.lock = threading.RLock()
        site = Site(two_rooms())
        self.building = site.building
        grid = site.grid("L0")
        self.sim = Simulator(build_world(site.building, grid), Pose2D(1.0, 2.0, 0.0), robot=site.robot)
        self.runtime = MissionRuntime(site, grid, self.sim, GroundTruthPose(self.sim))
        self.bumps = 0

    def bump(self):
        self.bumps += 1


def ranges(beacon: str, *distances: float) -> list[UwbRange]:
    return [UwbRange(0.1 * i, beacon, d, 1.0, 2.0, 0.78) for i, d in enumerate(distances)]


@pytest.mark.parametrize("heard", [1, 4])
def test_the_panel_counts_who_was_heard_and_surveys_only_a_heard_beacon_of_known_height(heard):
    host = Host()
    panel = BeaconPanel(host, heights_m={"B1": 1.2}, bias_m=0.1)
    panel.listen(ranges("B1", *[3.0 + 0.5 * i for i in range(heard)]) + ranges("B2", 5.0))
    assert (panel.heard["B1"].ranges, panel.heard["B1"].last_range_m, panel.heard["B2"].ranges) == (
        heard, 3.0 + 0.5 * (heard - 1), 1)
    with pytest.raises(BimnavError, match="'B9' has not been heard"):
        panel.locate("B9")
    with pytest.raises(BimnavError, match="mounting height of beacon 'B2' is not known"):
        panel.locate("B2")
    panel.locate("B1", room="East")
    survey = panel.survey
    assert survey is not None and (survey.anchor_z, survey.bias_m, survey.room.id) == (1.2, 0.1, "E")
    assert host.runtime.state.value == "MOVING" and host.bumps == 1  # driven to the room named
    host.runtime.tick()
    panel.listen(ranges("B1", 4.0))
    assert survey.samples[-1] == (1.0, 2.0, host.runtime.site.robot.uwb_tag_height_m, 4.0)  # heard where it stood
    panel.reset()
    assert panel.heard == {} and panel.survey is None
    host.sim.advance(1.0)
    host.runtime.tick()  # the survey given up watches the drive no more
    assert survey._pose == Pose2D(1.0, 2.0, 0.0)
