"""``export-gazebo``'s world: checked by the real SDFormat parser (Debian's libsdformat, a checker compiled
here), its doorways open and its glass as Gazebo reads it, its spawn where the digital twin starts."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Point

from bimnav.app.exports.gazebo import GLASS_RETRO, GLASS_TRANSPARENCY
from bimnav.ifc.bodies import read_bodies
from conftest import ROOT, bimnav_cli, shared_ifc

CHECKER = ROOT / "tests" / "app" / "exports" / "sdf_check.cc"


@pytest.fixture(scope="module")
def sdf_check(tmp_path_factory) -> Path:
    """The checker, compiled against Debian's libsdformat12 (``bash scripts/setup.sh test`` installs it)."""
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "sdformat12"], capture_output=True, text=True)
    assert flags.returncode == 0 and shutil.which("g++"), "run bash scripts/setup.sh test (libsdformat-dev, g++)"
    binary = tmp_path_factory.mktemp("sdf") / "sdf_check"
    subprocess.run(["g++", "-std=c++17", "-O1", "-o", str(binary), str(CHECKER), *flags.stdout.split()], check=True)
    return binary


def check(sdf_check: Path, world: Path) -> tuple[int, list[str], str]:
    done = subprocess.run([str(sdf_check), str(world)], capture_output=True, text=True, timeout=300)
    return done.returncode, done.stdout.splitlines(), done.stderr


@pytest.fixture(scope="module")
def demo_world(demo_ifc, tmp_path_factory):
    out = tmp_path_factory.mktemp("gazebo") / "world"
    done = bimnav_cli("export-gazebo", demo_ifc, "-o", out, "--json")
    assert done.returncode == 0, done.stderr
    return out, json.loads(done.stdout)


def test_parser_finds_no_error(sdf_check, demo_world):
    out, written = demo_world
    status, lines, errors = check(sdf_check, out / "world.sdf")
    assert (status, errors) == (0, "")
    assert lines[0] == "world bimnav_building"
    assert "model building static=1 links=1" in lines and "model ground_plane static=1 links=1" in lines
    visuals = [line.split() for line in lines if line.startswith("visual building")]
    collisions = [line.split() for line in lines if line.startswith("collision building")]
    assert [v[4] for v in visuals] == [c[4] for c in collisions] == [f"uri=meshes/{Path(m).name}" for m in written["meshes"]]
    for visual in visuals:
        glass = visual[3].endswith("_glass_visual")
        assert visual[5:] == ([f"transparency={GLASS_TRANSPARENCY:g}", f"laser_retro={GLASS_RETRO:g}"] if glass
                              else ["transparency=0", "laser_retro=1000"])
        assert (out / visual[4].removeprefix("uri=")).is_file()
    assert (out / "README.md").read_text().count("gz sim world.sdf") == 1


def test_parser_is_awake(sdf_check, demo_world, tmp_path):
    """A world with an element SDFormat lacks is an error for the checker."""
    out, _ = demo_world
    broken = tmp_path / "world.sdf"
    broken.write_text((out / "world.sdf").read_text().replace("<gravity>", "<gravitas>1</gravitas><gravity>"))
    status, _, errors = check(sdf_check, broken)
    assert status == 1 and "gravitas" in errors


def test_spawn_is_the_twins_start(sdf_check, demo_world, demo_building):
    """The frame robot_spawn stands in the start room, on its floor, with the robot clear of every wall."""
    from bimnav.app.services.twin import start_place

    out, written = demo_world
    _, lines, _ = check(sdf_check, out / "world.sdf")
    frame = next(line.split() for line in lines if line.startswith("frame robot_spawn"))
    x, y, z, _, _, yaw = map(float, frame[2:])
    spawn = written["spawn"]
    assert (x, y, z, yaw) == pytest.approx((spawn["x_m"], spawn["y_m"], spawn["z_m"], spawn["yaw_rad"]), abs=1e-3)
    room = start_place(demo_building, None)
    assert spawn["in"] == room.label and room.footprint.contains(Point(x, y))
    assert z == pytest.approx(demo_building.storey(room.storey).elevation_m)
    from bimnav.building.robot_spec import JACKAL

    body = Point(x, y).buffer(JACKAL.inscribed_radius_m)
    assert not [w.id for w in demo_building.walls if w.storey == room.storey and w.footprint.intersects(body)]


def _obj(path: Path) -> tuple[np.ndarray, np.ndarray, list[str]]:
    verts, faces, names = [], [], []
    for line in path.read_text().splitlines():
        kind, *rest = line.split()
        if kind == "v":
            verts.append([float(v) for v in rest])
        elif kind == "f":
            faces.append([int(i) - 1 for i in rest])
        elif kind == "o":
            names.append(rest[0])
    return np.array(verts), np.array(faces), names


def _hits(verts: np.ndarray, faces: np.ndarray, start: np.ndarray, end: np.ndarray) -> bool:
    """Whether the segment start-end crosses a triangle (Möller-Trumbore)."""
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    d = end - start
    e1, e2 = b - a, c - a
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = start - a
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ d) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    return bool(np.any(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)))


def test_every_doorway_is_open(demo_world, demo_ifc, demo_building):
    """A segment through each door at half its height crosses no triangle of the world; through the
    import's closed walls it would (the check can fail)."""
    out, _ = demo_world
    verts, faces, names = _obj(next((out / "meshes").glob("*_structure.obj")))
    closed = {b.id: b for b in read_bodies(demo_ifc).bodies}
    doors = [d for d in demo_building.doors if d.host_wall and d.wall_thickness_m]
    assert len(doors) >= 10
    for door in doors:
        assert door.id not in names
        normal = np.array([*door.normal, 0.0])
        centre = np.array([*door.centre, demo_building.storey(door.storey).elevation_m + door.height_m / 2])
        reach = normal * (door.wall_thickness_m / 2 + 0.2)
        assert not _hits(verts, faces, centre - reach, centre + reach), door.label
        wall = closed[door.host_wall]
        assert _hits(wall.verts, wall.faces, centre - reach, centre + reach), door.label


def test_glass_mesh_holds_the_glass(demo_world, demo_building):
    out, _ = demo_world
    _, _, glass = _obj(next((out / "meshes").glob("*_glass.obj")))
    _, _, structure = _obj(next((out / "meshes").glob("*_structure.obj")))
    glass_walls = {w.id for w in demo_building.walls if w.is_glass}
    assert glass_walls <= set(glass) and not glass_walls & set(structure)


@pytest.mark.slow
def test_a_real_model_on_two_storeys(sdf_check, tmp_path):
    out = tmp_path / "fzk"
    done = bimnav_cli("export-gazebo", shared_ifc("AC20-FZK-Haus.ifc"), "-o", out, "--json")
    assert done.returncode == 0, done.stderr
    status, lines, errors = check(sdf_check, out / "world.sdf")
    assert (status, errors) == (0, "")
    meshes = [Path(m).name for m in json.loads(done.stdout)["meshes"]]
    assert {m.split("_")[1] for m in meshes} == {"Erdgeschoss", "Dachgeschoss"}


@pytest.mark.slow  # a real model with contents, read with its openings cut: some 4 s
def test_the_contents_are_a_model_the_world_includes_when_asked(sdf_check, tmp_path):
    """The furniture, air terminals, heaters and the proxy of the three-room model (by IFC class, as
    IfcOpenShell lists them) are the model contents/model.sdf and in no mesh of the world; ``--contents``
    includes it, and the parser finds it (on SDF_PATH, as Gazebo on GZ_SIM_RESOURCE_PATH)."""
    import os

    import ifcopenshell

    from bimnav.app.exports.gazebo import Spawn, write_gazebo
    from bimnav.geometry import Pose2D

    path = shared_ifc("3rooms_Heater_AirTerminal_Table_with_SB.ifc")
    model = ifcopenshell.open(str(path))
    contents = {e.GlobalId for kind in ("IfcFurniture", "IfcAirTerminal", "IfcSpaceHeater", "IfcBuildingElementProxy")
                for e in model.by_type(kind)}
    bodies = read_bodies(path, openings=True)
    plain = write_gazebo(bodies, Spawn(Pose2D(0.0, 0.0, 0.0), 0.0, "-"), tmp_path / "plain")
    assert plain.contents_bodies == len(contents) == 8 and not plain.contents_included
    world_names = {n for mesh in plain.meshes for n in _obj(mesh)[2]}
    assert world_names and not world_names & contents
    assert {n for mesh in plain.contents_meshes for n in _obj(mesh)[2]} == contents
    status, lines, errors = check(sdf_check, plain.world)
    assert (status, errors) == (0, "") and not [line for line in lines if line.startswith("model contents")]
    assert "--contents" in plain.readme.read_text()
    out = tmp_path / "with"
    done = bimnav_cli("export-gazebo", path, "-o", out, "--contents", "--json")
    assert done.returncode == 0, done.stderr
    written = json.loads(done.stdout)["contents"]
    assert written["included"] and written["elements"] == 8
    env = {**os.environ, "SDF_PATH": str(out)}
    done = subprocess.run([str(sdf_check), str(out / "world.sdf")], capture_output=True, text=True, timeout=300, env=env)
    assert (done.returncode, done.stderr) == (0, "")
    assert "model contents static=1 links=1" in done.stdout.splitlines()
    uris = [line.split()[4].removeprefix("uri=") for line in done.stdout.splitlines() if line.startswith("visual contents")]
    assert uris and all((out / "contents" / uri).is_file() for uri in uris)
