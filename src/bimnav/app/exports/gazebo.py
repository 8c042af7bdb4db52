"""``bimnav export-gazebo``: the building as a Gazebo world (SDFormat 1.9, Gazebo Harmonic and later).

The world holds one static model, ``building``, whose one link has a visual and a collision per storey
and kind (the structure, the glass), each a Wavefront OBJ mesh in the map frame of ``bimnav map``
(metres, z up, as Gazebo's world frame is); the doors are left out and the walls' openings cut, so every
door stands open. Glass is drawn transparent (``<transparency>``) and carries a ``<laser_retro>`` of its
own, which Gazebo's ``gpu_lidar`` returns as the intensity of a beam it hits. A ground plane lies under
the lowest body, and a frame ``robot_spawn`` holds the pose the digital twin puts the robot at.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.geometry import Pose2D
from bimnav.ifc.bodies import Bodies, Body

SDF_VERSION = "1.9"
WORLD = "bimnav_building"
GLASS_TRANSPARENCY = 0.7
GLASS_RETRO = 100.0  # gpu_lidar's intensity of a beam on glass (Gazebo clips laser_retro at 2000)
STRUCTURE_RETRO = 1000.0
_KINDS = (("structure", (0.82, 0.81, 0.78, 1.0), 0.0, STRUCTURE_RETRO),
          ("glass", (0.55, 0.75, 0.85, 1.0 - GLASS_TRANSPARENCY), GLASS_TRANSPARENCY, GLASS_RETRO))


@dataclass(frozen=True)
class Spawn:
    """Where the robot is put: a pose on a storey's floor, and the room or storey it is in."""

    pose: Pose2D
    z_m: float
    place: str


@dataclass(frozen=True)
class GazeboWorld:
    """What was written: the world file, its meshes and README, and the parts counted."""

    world: Path
    meshes: tuple[Path, ...]
    readme: Path
    bodies: int
    doors_left_out: int


def write_gazebo(bodies: Bodies, spawn: Spawn, out_dir: Path) -> GazeboWorld:
    """Write ``world.sdf``, ``meshes/*.obj`` and ``README.md`` into ``out_dir``."""
    standing = [b for b in bodies.bodies if not b.is_door]
    if not standing:
        from bimnav.errors import BimnavError

        raise BimnavError(f"{bodies.name}: no element but doors has a body: nothing to build a world of")
    (out_dir / "meshes").mkdir(parents=True, exist_ok=True)
    parts, meshes = [], []
    storey_names = {s.id: s.name for s in bodies.storeys}
    keys = list(dict.fromkeys(b.storey for b in standing))
    for index, key in enumerate(keys, start=1):
        slug = _slug(storey_names.get(key or "", "no storey"))
        for kind, rgba, transparency, retro in _KINDS:
            group = [b for b in standing if b.storey == key and b.is_glass == (kind == "glass")]
            if not group:
                continue
            name = f"{index:02d}_{slug}_{kind}"
            path = out_dir / "meshes" / f"{name}.obj"
            _write_obj(path, group)
            meshes.append(path)
            parts.append(_visual_and_collision(name, f"meshes/{path.name}", rgba, transparency, retro))
    low = min(float(b.verts[:, 2].min()) for b in standing)
    world = out_dir / "world.sdf"
    world.write_text(_world_sdf(bodies.name, parts, _ground(standing, low), spawn), encoding="utf-8")
    readme = out_dir / "README.md"
    readme.write_text(_readme(bodies.name, spawn, len(standing)), encoding="utf-8")
    return GazeboWorld(world, tuple(meshes), readme, len(standing), len(bodies.bodies) - len(standing))


def twin_spawn(building: Building, start_room: str | None = None, robot: RobotSpec = JACKAL) -> Spawn:
    """Where bimnav's digital twin puts ``robot``: ``start_room`` (else the scenario's, else the first room
    of the lowest storey), on its storey's floor."""
    from bimnav.app.services.twin import start_name, start_place, start_pose, storey_of
    from bimnav.navigation import Site

    site = Site(building, robot=robot)
    try:
        start = start_place(building, start_room)
        storey = storey_of(start)
        pose = start_pose(site, site.grid(storey), start)
        return Spawn(pose, building.storey(storey).elevation_m, start_name(start))
    finally:
        site.close()


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "storey"


def _write_obj(path: Path, group: list[Body]) -> None:
    """The bodies as one Wavefront OBJ, an object (``o``) per element named by its GlobalId."""
    out = io.StringIO()
    out.write("# bimnav: the building's elements, map frame (metres, z up)\n")
    base = 1
    for body in group:
        out.write(f"o {body.id}\n")
        np.savetxt(out, body.verts, fmt="v %.5f %.5f %.5f")
        np.savetxt(out, body.faces + base, fmt="f %d %d %d")
        base += len(body.verts)
    path.write_text(out.getvalue(), encoding="ascii")


def _visual_and_collision(name: str, uri: str, rgba: tuple[float, ...], transparency: float, retro: float) -> str:
    color = " ".join(f"{c:g}" for c in rgba)
    geometry = f"<geometry><mesh><uri>{escape(uri)}</uri></mesh></geometry>"
    return (f'      <collision name="{name}_collision">\n        {geometry}\n'
            f"        <laser_retro>{retro:g}</laser_retro>\n      </collision>\n"
            f'      <visual name="{name}_visual">\n        {geometry}\n'
            f"        <material><ambient>{color}</ambient><diffuse>{color}</diffuse></material>\n"
            f"        <transparency>{transparency:g}</transparency>\n"
            f"        <laser_retro>{retro:g}</laser_retro>\n      </visual>\n")


def _ground(bodies: list[Body], z_m: float) -> str:
    low = np.min([b.verts.min(axis=0) for b in bodies], axis=0)
    high = np.max([b.verts.max(axis=0) for b in bodies], axis=0)
    centre, size = (low + high) / 2, (high - low)[:2] + 20.0  # 10 m round the building
    plane = f"<plane><normal>0 0 1</normal><size>{size[0]:.3f} {size[1]:.3f}</size></plane>"
    return (f'    <model name="ground_plane">\n      <static>true</static>\n'
            f"      <pose>{centre[0]:.4f} {centre[1]:.4f} {z_m - 0.001:.4f} 0 0 0</pose>\n"
            f'      <link name="link">\n'
            f'        <collision name="collision"><geometry>{plane}</geometry></collision>\n'
            f'        <visual name="visual"><geometry>{plane}</geometry>\n'
            f"          <material><ambient>0.5 0.5 0.45 1</ambient><diffuse>0.5 0.5 0.45 1</diffuse></material>\n"
            f"        </visual>\n      </link>\n    </model>\n")


def _world_sdf(name: str, parts: list[str], ground: str, spawn: Spawn) -> str:
    pose = spawn.pose
    return (f'<?xml version="1.0" ?>\n<!-- {escape(name).replace("--", "- -")}: written by bimnav export-gazebo -->\n'
            f'<sdf version="{SDF_VERSION}">\n  <world name="{WORLD}">\n'
            '    <physics name="1ms" type="ignored">\n      <max_step_size>0.001</max_step_size>\n'
            "      <real_time_factor>1.0</real_time_factor>\n    </physics>\n"
            '    <plugin filename="gz-sim-physics-system" name="gz::sim::systems::Physics"/>\n'
            '    <plugin filename="gz-sim-user-commands-system" name="gz::sim::systems::UserCommands"/>\n'
            '    <plugin filename="gz-sim-scene-broadcaster-system" name="gz::sim::systems::SceneBroadcaster"/>\n'
            '    <plugin filename="gz-sim-sensors-system" name="gz::sim::systems::Sensors">\n'
            "      <render_engine>ogre2</render_engine>\n    </plugin>\n"
            "    <gravity>0 0 -9.8</gravity>\n"
            "    <scene>\n      <ambient>0.6 0.6 0.6 1</ambient>\n      <background>0.8 0.85 0.9 1</background>\n"
            "    </scene>\n"
            '    <light type="directional" name="sun">\n      <cast_shadows>true</cast_shadows>\n'
            "      <pose>0 0 50 0 0 0</pose>\n      <diffuse>0.8 0.8 0.8 1</diffuse>\n"
            "      <specular>0.2 0.2 0.2 1</specular>\n      <direction>-0.5 0.1 -0.9</direction>\n    </light>\n"
            f"{ground}"
            '    <model name="building">\n      <static>true</static>\n      <link name="structure">\n'
            f"{''.join(parts)}      </link>\n    </model>\n"
            f'    <frame name="robot_spawn">\n'
            f"      <pose>{pose.x_m:.4f} {pose.y_m:.4f} {spawn.z_m:.4f} 0 0 {pose.yaw_rad:.6f}</pose>\n    </frame>\n"
            "  </world>\n</sdf>\n")


def _readme(name: str, spawn: Spawn, count: int) -> str:
    pose = spawn.pose
    at = f"{pose.x_m:.3f} {pose.y_m:.3f} {spawn.z_m:.3f}"
    position = f"x: {pose.x_m:.3f}, y: {pose.y_m:.3f}, z: {spawn.z_m + 0.05:.3f}"
    turn = f"z: {np.sin(pose.yaw_rad / 2):.6f}, w: {np.cos(pose.yaw_rad / 2):.6f}"
    return f"""# {name} in Gazebo

Written by `bimnav export-gazebo`: `world.sdf` (SDFormat {SDF_VERSION}, for Gazebo Harmonic and later) and its
meshes in `meshes/` ({count} elements of the model, in the map frame of `bimnav map`: metres, z up).
Every door is open (the doors are left out, the walls' openings cut); glass is transparent and has its own
`laser_retro` ({GLASS_RETRO:g}; the rest {STRUCTURE_RETRO:g}), which `gpu_lidar` gives as a beam's intensity.

Run it in this folder, so that the meshes' paths resolve:

```bash
GZ_SIM_RESOURCE_PATH="$PWD" gz sim world.sdf
```

The robot's start, as bimnav's digital twin puts it ({escape(spawn.place)}): the frame `robot_spawn` of the world,
x y z = {at}, yaw = {pose.yaw_rad:.4f} rad. Spawn your robot there, for example:

```bash
gz service -s /world/{WORLD}/create --reqtype gz.msgs.EntityFactory --reptype gz.msgs.Boolean --timeout 5000 \\
  --req 'sdf_filename: "model.sdf", name: "robot", pose: {{position: {{{position}}}, orientation: {{{turn}}}}}'
```

(5 cm above the floor, so that the robot's wheels do not start inside it.)
"""
