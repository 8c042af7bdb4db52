"""``bimnav export-gazebo``: its options and refusals (the world it writes: tests/app/exports/test_gazebo.py)."""

from __future__ import annotations

from conftest import bimnav_cli


def test_start_room_moves_the_spawn(demo_ifc, demo_building, tmp_path):
    room = demo_building.spaces[-1]
    out = bimnav_cli("export-gazebo", demo_ifc, "-o", tmp_path / "w", "--start", room.name)
    assert out.returncode == 0, out.stderr
    assert f"the robot starts in {room.label}" in out.stdout
    assert (tmp_path / "w" / "world.sdf").is_file() and (tmp_path / "w" / "README.md").is_file()


def test_refusals_in_one_line(demo_ifc, tmp_path):
    (tmp_path / "file").write_text("")
    for args, message in (([tmp_path / "file"], "not a folder"),
                          ([tmp_path / "w", "--start", "Nowhere"], "no room called")):
        out = bimnav_cli("export-gazebo", demo_ifc, "-o", *args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "w").exists()
