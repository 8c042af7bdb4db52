"""``bimnav twin``: the building it is given, one way or the other (running over DDS:
tests/ros2/test_twin_over_dds.py)."""

from __future__ import annotations

from conftest import bimnav_cli as bimnav


def test_twin_needs_exactly_one_building(demo_ifc):
    for args in ([], [demo_ifc, "--demo"]):
        out = bimnav("twin", *args, "--ros2")
        assert out.returncode == 2, args
        assert out.stderr == "bimnav: error: give the building: FILE.ifc, or --demo for the built-in demo building\n"


def test_twin_says_it_speaks_ros_2_and_refuses_an_unknown_distribution():
    quiet = bimnav("twin", "--demo")
    assert quiet.returncode == 2 and "the following arguments are required: --ros2" in quiet.stderr
    iron = bimnav("twin", "--demo", "--ros2", "--distro", "iron")
    assert iron.returncode == 2 and "invalid choice: 'iron'" in iron.stderr
