"""Robot profiles: the Jackal by default, the user's TOML file, and every dimension read from one place."""

from __future__ import annotations

import pytest

from bimnav.building.robot_spec import JACKAL, RobotSpec, load_robot_profile
from bimnav.errors import BimnavError
from bimnav.navigation import Site
from small_buildings import two_rooms


def test_the_jackal_is_the_paper_s_robot():
    assert load_robot_profile("jackal") is JACKAL == RobotSpec()
    assert (JACKAL.length_m, JACKAL.width_m, JACKAL.uwb_tag_height_m) == (0.51, 0.43, 0.78)
    assert JACKAL.min_door_width_m == pytest.approx(0.63)


def test_a_toml_profile_keeps_the_jackal_s_values_for_what_it_leaves_out(tmp_path):
    path = tmp_path / "husky.toml"
    path.write_text('length_m = 0.99\nwidth_m = 0.67\nclimbs = ["ramp"]\nlidar_range_m = [0.2, 40]\n')
    husky = load_robot_profile(path)
    assert husky.name == "husky" and husky.width_m == 0.67 and husky.climbs == ("ramp",)
    assert husky.lidar_range_m == (0.2, 40.0) and husky.uwb_tag_height_m == JACKAL.uwb_tag_height_m


@pytest.mark.parametrize("text, problem", [
    ("width_m = -1", "width_m must be non-negative"),
    ("width_m = 'wide'", "width_m must be a number"),
    ("wheels = 4", "unknown robot profile field"),
    ("climbs = ['ladder']", "climbs"),
    ("lidar_range_m = 3", "lidar_range_m must be a list"),
    ("lidar_range_m = ['a', 'b']", "lidar_range_m must be a list of numbers"),
    ("width_m = ", "not a TOML robot profile"),
    ("width_m = nan", "width_m must be non-negative"),
])
def test_a_bad_profile_is_refused_naming_the_field(tmp_path, text, problem):
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(BimnavError, match=problem):
        load_robot_profile(path)


def test_an_unknown_profile_name_says_what_there_is():
    with pytest.raises(BimnavError, match="neither a built-in profile \\(jackal, wheeled, legged\\) nor a file"):
        load_robot_profile("spot")


def test_a_wider_robot_does_not_fit_the_door_and_sees_less_free_floor():
    narrow, wide = Site(two_rooms()), Site(two_rooms(), robot=RobotSpec(name="wide", width_m=0.8))
    assert narrow.planner.route("West", "East").doors == ("D1",)
    assert "D1" in wide.planner.map.impassable and "0.80 m" in wide.planner.map.impassable["D1"]
    from bimnav.navigation.cascade import PlanningGrid

    free = [int((~PlanningGrid.from_grid(s.grid(), radius_m=s.robot.inscribed_radius_m).blocked).sum())
            for s in (narrow, wide)]
    assert free[1] < free[0]
