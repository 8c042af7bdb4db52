"""The 3-D world agrees with the 2-D twin: the meshes of ``export-gazebo`` (what a Gazebo user gets) loaded
into PyBullet, the lidar's 360 beams cast on them at the lidar's height (a millimetre above it) from 200
random free poses, against the beams of bimnav's own simulated lidar (glass as a wall, no noise) from the
same poses, on the same plane.

A beam agrees when both return within 2 cm of each other, or neither returns (both beyond the lidar's
range or out of the building); one that returns in one world only disagrees. PyBullet's ray test on the
triangles is the oracle: an implementation of its own, on the 3-D bodies, not on the twin's outlines.

``python tests/app/exports/test_gazebo_beams.py [FILE.ifc STOREY ...]`` prints the measurement for the docs
(default: the demo building, Office_A's Level 1 and 04.ifc's F2), with the beams that disagree by the IFC
class of what PyBullet met.
"""

from __future__ import annotations

import math
import sys
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from bimnav.app.exports.gazebo import Spawn, write_gazebo
from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.ifc.bodies import read_bodies
from bimnav.sim import SensorSpec, Simulator, SimWorld, build_world

TOLERANCE_M = 0.02
POSES = 200
# both worlds' beams a millimetre above the lidar's height: a face on the plane itself (04.ifc's transoms'
# undersides lie at 0.35 m above F2) is a ray along a face, a tie PyBullet breaks either way mesh by mesh
PLANE_M = JACKAL.lidar_height_m + 0.001
# the twin's lidar with nothing but the geometry: on the walls' faces, no noise, glass a wall
EXACT = SensorSpec(lidar_faces=True, lidar_noise_m=0.0, glass_normal_return_p=1.0, glass_oblique_pass_p=0.0,
                   glass_mirror_p=0.0, glass_spurious_spread=0.0)


@dataclass(frozen=True)
class Beams:
    """The beams of both worlds from the same poses (``inf``: no return), and where PyBullet's met what."""

    twin: np.ndarray
    bullet: np.ndarray
    meshes: list[Path]
    met_mesh: np.ndarray  # the index in ``meshes`` of what each of PyBullet's beams met (-1 none)
    met_at: np.ndarray  # where, N×3

    @property
    def agree(self) -> np.ndarray:
        both_none = np.isinf(self.twin) & np.isinf(self.bullet)
        with np.errstate(invalid="ignore"):
            return both_none | (np.abs(self.twin - self.bullet) <= TOLERANCE_M)

    @property
    def share(self) -> float:
        return float(self.agree.mean())


def free_poses(world: SimWorld, count: int, seed: int) -> list[Pose2D]:
    """``count`` poses where the robot stands clear of everything (the simulator accepts it), headings at random."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~world.grid.blocked)
    poses: list[Pose2D] = []
    while len(poses) < count:
        x, y = world.grid.frame.to_world([tuple(free[rng.integers(len(free))])])[0] + rng.uniform(-0.025, 0.025, 2)
        pose = Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        try:
            Simulator(world, pose, sensors=EXACT)
        except ValueError:
            continue
        poses.append(pose)
    return poses


def bullet_world(meshes: list[Path]) -> int:
    """A PyBullet world of the OBJ meshes (static concave triangle meshes, as Gazebo's collisions are)."""
    import pybullet

    client = pybullet.connect(pybullet.DIRECT)
    for mesh in meshes:
        shape = pybullet.createCollisionShape(pybullet.GEOM_MESH, fileName=str(mesh),
                                              flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
        pybullet.createMultiBody(0, shape, physicsClientId=client)
    return client


@dataclass(frozen=True)
class Scene:
    """A storey of a model in both worlds: the twin's, and its Gazebo meshes in a PyBullet client."""

    world: SimWorld
    elevation_m: float
    meshes: list[Path]
    client: int


def scene(building: Building, storey: str | None, ifc: Path, out: Path, *, whole: bool = False) -> Scene:
    """Export ``storey`` of ``ifc`` (the whole model, with ``whole``: what stands through it from the storeys
    below too) as a Gazebo world into ``out`` and load its meshes into PyBullet; the twin's world beside it."""
    grid = build_occupancy_grid(building, storey)
    elevation = building.storey(grid.storey).elevation_m if grid.storey else 0.0
    bodies = read_bodies(ifc, storey=None if whole else grid.storey, openings=True)  # as export-gazebo reads them
    written = write_gazebo(bodies, Spawn(Pose2D(0.0, 0.0, 0.0), elevation, "-"), out)
    return Scene(build_world(building, grid, lidar_height_m=PLANE_M), elevation, list(written.meshes),
                 bullet_world(list(written.meshes)))


def cast_both(scene: Scene, *, seed: int = 0, sensors: SensorSpec = EXACT) -> Beams:
    """Both lidars' beams from :data:`POSES` free poses of ``scene`` (the twin's with ``sensors``)."""
    import pybullet

    world = scene.world
    low, high = JACKAL.lidar_range_m
    twin, bullet, met_mesh, met_at = [], [], [], []
    for pose in free_poses(scene.world, POSES, seed):
        scan = Simulator(world, pose, sensors=sensors).scan()
        angles = pose.yaw_rad + scan.angles_rad
        start = np.tile([pose.x_m, pose.y_m, scene.elevation_m + PLANE_M], (len(angles), 1))
        end = start + high * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(len(angles))])
        hits = pybullet.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=scene.client)
        ranges = np.array([h[2] * high if h[0] >= 0 else np.inf for h in hits])
        ranges[(ranges < low) | (ranges > high)] = np.inf
        twin.append(scan.ranges_m)
        bullet.append(ranges)
        met_mesh.append([h[0] for h in hits])
        met_at.append([h[3] for h in hits])
    return Beams(np.concatenate(twin), np.concatenate(bullet), scene.meshes, np.concatenate(met_mesh),
                 np.concatenate(met_at))


def _owners(meshes: list[Path]) -> list[tuple[np.ndarray, list[str], np.ndarray]]:
    """Per OBJ mesh: its vertices, and the GlobalId (``o`` line) of each vertex range."""
    out = []
    for mesh in meshes:
        names, starts, verts = [], [], []
        for line in mesh.read_text(encoding="ascii").splitlines():
            if line.startswith("o "):
                names.append(line[2:])
                starts.append(len(verts))
            elif line.startswith("v "):
                verts.append([float(v) for v in line.split()[1:]])
        out.append((np.array(verts), names, np.array(starts)))
    return out


def _owner(owners, mesh: int, point: np.ndarray) -> str:
    """The GlobalId of the element with the vertex nearest the point a beam met on ``mesh`` ('' none)."""
    if mesh < 0:
        return ""
    verts, names, starts = owners[mesh]
    nearest = int(np.argmin(np.linalg.norm(verts - point, axis=1)))
    return names[int(np.searchsorted(starts, nearest, side="right")) - 1]


@pytest.fixture(scope="module")
def demo_scene(demo_building, demo_ifc, tmp_path_factory):
    made = scene(demo_building, None, demo_ifc, tmp_path_factory.mktemp("beams") / "demo")
    yield made
    _disconnect(made)


def _disconnect(made: Scene) -> None:
    import pybullet

    pybullet.disconnect(made.client)


def test_the_demo_buildings_beams_agree_with_the_twins(demo_scene):
    beams = cast_both(demo_scene)
    assert len(beams.twin) == POSES * JACKAL.lidar_beams
    assert beams.share >= 0.99
    assert np.isfinite(beams.twin).mean() > 0.9  # most beams meet a wall: the check is not of empty air


def test_the_twins_lidar_on_its_grid_cells_would_not_agree(demo_scene):
    """The oracle can disagree: the lidar stopped where it enters a wall's first grid cell (the twin's
    default, as the localizer's map has the walls) is centimetres short of the 3-D faces on most beams."""
    beams = cast_both(demo_scene, sensors=replace(EXACT, lidar_faces=False))
    assert beams.share < 0.5


@pytest.mark.slow  # Office_A's bodies with their openings cut: some 15 s
def test_office_a_level_1s_beams_agree_with_the_twins(load_real, tmp_path):
    from conftest import shared_ifc

    made = scene(load_real("Office_A_20110811.ifc"), "Level 1", shared_ifc("Office_A_20110811.ifc"), tmp_path)
    try:
        assert cast_both(made).share >= 0.99
    finally:
        _disconnect(made)


@pytest.mark.slow  # 04.ifc's bodies of every storey with their openings cut, and its building: some 30 s
def test_04s_f2_beams_agree_with_the_twins(load_real, tmp_path):
    """KIT-style curtain walls and Villa Savoye's ramp: walls clipped by the ramp's slope, the openings
    it passes through, a curtain wall in its wall's opening, transoms whose undersides lie on the lidar's
    plane, railings. The whole model is exported: its columns and double-height walls stand through F2
    from the storeys below."""
    from conftest import shared_ifc

    made = scene(load_real("04.ifc"), "F2", shared_ifc("04.ifc"), tmp_path, whole=True)
    try:
        assert cast_both(made).share >= 0.99
    finally:
        _disconnect(made)


def _report(building: Building, storey: str | None, ifc: Path, out: Path) -> None:
    made = scene(building, storey, ifc, out, whole=True)
    beams = cast_both(made)
    _disconnect(made)
    bodies = {b.id: b for b in read_bodies(ifc, openings=True).bodies}
    off = ~beams.agree
    owners = _owners(beams.meshes)
    kinds: Counter[str] = Counter()
    for i in np.flatnonzero(off):
        body = bodies.get(_owner(owners, int(beams.met_mesh[i]), beams.met_at[i]))
        what = f"{body.ifc_class} ({body.material_class})" if body else "nothing"
        side = "nearer in 3-D" if beams.bullet[i] < beams.twin[i] else "nearer in the twin"
        kinds[f"{what}, {side}"] += 1
    both = np.isfinite(beams.twin) & np.isfinite(beams.bullet)
    print(f"{ifc.name} {storey or ''}: {beams.share:.2%} of {len(off)} beams agree; both returned "
          f"{both.mean():.1%}, one only {(np.isfinite(beams.twin) != np.isfinite(beams.bullet)).mean():.2%}")
    for what, count in kinds.most_common(12):
        print(f"  {count / len(off):6.2%}  {what}")


if __name__ == "__main__":
    import tempfile

    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    here = Path(tempfile.mkdtemp())
    shared = Path(__file__).resolve().parents[3].parent / "shared" / "ifc"
    args = sys.argv[1:] or ["demo", "-", str(shared / "Office_A_20110811.ifc"), "Level 1", str(shared / "04.ifc"), "F2"]
    for name, level in zip(args[::2], args[1::2]):
        path = write_demo_building(here / "demo.ifc") if name == "demo" else Path(name)
        _report(load_building(path), None if level == "-" else level, path, here / path.stem)
