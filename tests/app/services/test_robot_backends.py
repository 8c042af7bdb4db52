"""The robot backends: the registry the CLI's --robot names, and the twin in process driven through the
same interface as a robot on the network."""

from __future__ import annotations

import pytest

from bimnav.app.services.robot_backends import BACKENDS, Drive, Ros2Options, TwinBackend, robot_backend
from bimnav.app.services.twin import start_pose
from bimnav.errors import BimnavError
from bimnav.navigation import Localization, Site
from small_buildings import two_rooms


def test_the_registry_names_the_three_backends_and_refuses_others():
    assert list(BACKENDS) == ["twin", "ros2", "nav2"]
    twin = robot_backend()
    assert isinstance(twin, TwinBackend) and twin.kind == "twin" and not twin.realtime
    with pytest.raises(BimnavError, match="--robot must be one of twin, ros2, nav2, got 'ros1'"):
        robot_backend("ros1")


def test_ros2_options_default_to_no_namespace_jazzy_and_no_wait():
    options = Ros2Options()
    assert (options.namespace, options.domain_id, options.distro, options.remaps) == ("", None, "jazzy", ())
    assert not options.cmd_vel_stamped and options.wait_s == 0.0


@pytest.mark.parametrize("seed", [0, 3])
def test_the_twin_backend_stands_the_robot_at_the_start_and_its_clock_runs_as_it_advances(seed):
    building = two_rooms()
    site = Site(building)
    drive = TwinBackend().drive(site, building.space("W"), seed=seed, localization=Localization.TRUTH)
    try:
        assert isinstance(drive, Drive) and drive.link is None and drive.simulator is not None
        expected = start_pose(site, drive.runtime.grid, building.space("W"))
        assert drive.true_pose().xy == pytest.approx(expected.xy, abs=1e-9)
        assert drive.speed_mps() == 0.0
        before = drive.simulator.time_s
        for _ in range(10):
            drive.advance(0.05)
        assert drive.simulator.time_s == pytest.approx(before + 0.5)
        drive.observe(drive.true_pose())  # the truth scores a simulated robot: nothing to observe
    finally:
        drive.close()
