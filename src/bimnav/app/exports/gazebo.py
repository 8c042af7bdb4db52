"""``bimnav export-gazebo``: the building as a Gazebo world (SDFormat 1.9, Gazebo Harmonic and later).

A construction site has its structure, not yet the design model's contents. The world holds one static
model, ``building``: the structure (:data:`bimnav.ifc.bodies.STRUCTURE`: walls, slabs, columns, beams,
curtain walls, windows, stairs, railings, ...), whose one link has a visual and a collision per storey and
kind (the structure, the glass), each a Wavefront OBJ mesh in the map frame of ``bimnav map`` (metres, z up,
as Gazebo's world frame is); the doors are left out and the walls' openings cut, so every door stands open.
The contents (furniture, the services' terminals, proxies: :data:`bimnav.ifc.bodies.CONTENTS_CLASSES`) are a
model of their own, ``contents/model.sdf``, which the world includes only when asked (``contents=True``).
Glass is drawn transparent (``<transparency>``) and carries a ``<laser_retro>`` of its own, which Gazebo's
``gpu_lidar`` returns as the intensity of a beam it hits. A ground plane lies under the lowest body, and a
frame ``robot_spawn`` holds the pose the digital twin puts the robot at.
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
CONTENTS_DIR = "contents"  # the contents' model folder (model.sdf, model.config, meshes/) in the world's


@dataclass(frozen=True)
class Spawn:
    """Where the robot is put: a pose on a storey's floor, and the room or storey it is in."""

    pose: Pose2D
    z_m: float
    place: str


@dataclass(frozen=True)
class GazeboWorld:
    """What was written: the world file, its meshes and README, and the parts counted; the contents'
    model (None when the model has no contents), its meshes and elements, and whether the world includes it."""

    world: Path
    meshes: tuple[Path, ...]
    readme: Path
    bodies: int
    doors_left_out: int
    contents: Path | None = None
    contents_meshes: tuple[Path, ...] = ()
    contents_bodies: int = 0
    contents_included: bool = False


def write_gazebo(bodies: Bodies, spawn: Spawn, out_dir: Path, *, contents: bool = False) -> GazeboWorld:
    """Write ``world.sdf``, ``meshes/*.obj``, ``README.md`` and the contents' model ``contents/`` into
    ``out_dir``; with ``contents`` the world includes the contents."""
    standing = [b for b in bodies.bodies if not b.is_door]
    structure = [b for b in standing if not b.is_contents]
    furnishing = [b for b in standing if b.is_contents]
    if not structure:
        from bimnav.errors import BimnavError

        what = "doors and contents (furniture, services, proxies)" if furnishing else "doors"
        raise BimnavError(f"{bodies.name}: no element but {what} has a body: no structure to build a world of")
    names = {s.id: s.name for s in bodies.storeys}
    storeys = {key: f"{index:02d}_{_slug(names.get(key or '', 'no storey'))}"
               for index, key in enumerate(dict.fromkeys(b.storey for b in standing), start=1)}
    parts, meshes = _meshes(structure, storeys, out_dir, "structure")
    model: Path | None = None
    contents_meshes: tuple[Path, ...] = ()
    if furnishing:
        model = out_dir / CONTENTS_DIR / "model.sdf"
        contents_parts, contents_meshes = _meshes(furnishing, storeys, model.parent, "contents")
        model.write_text(_contents_sdf(bodies.name, contents_parts), encoding="utf-8")
        (model.parent / "model.config").write_text(_model_config(bodies.name), encoding="utf-8")
    included = contents and model is not None
    low = min(float(b.verts[:, 2].min()) for b in structure)
    world = out_dir / "world.sdf"
    world.write_text(_world_sdf(bodies.name, parts, _ground(structure, low), spawn, included), encoding="utf-8")
    readme = out_dir / "README.md"
    readme.write_text(_readme(bodies.name, spawn, len(structure), len(furnishing), included), encoding="utf-8")
    return GazeboWorld(world, meshes, readme, len(structure), len(bodies.bodies) - len(standing), model,
                       contents_meshes, len(furnishing), included)


def _meshes(group: list[Body], storeys: dict[str | None, str], folder: Path,
            label: str) -> tuple[list[str], tuple[Path, ...]]:
    """The bodies of ``group`` as ``folder/meshes/NN_STOREY_LABEL.obj`` and, for their glass,
    ``NN_STOREY_glass.obj`` (``NN_STOREY_LABEL_glass.obj`` but for the structure), and the visuals and
    collisions that draw them (their URIs relative to ``folder``)."""
    (folder / "meshes").mkdir(parents=True, exist_ok=True)
    parts, meshes = [], []
    for key, stem in storeys.items():
        for kind, rgba, transparency, retro in _KINDS:
            chosen = [b for b in group if b.storey == key and b.is_glass == (kind == "glass")]
            if not chosen:
                continue
            if kind != "glass":
                name = f"{stem}_{label}"
            else:
                name = f"{stem}_glass" if label == "structure" else f"{stem}_{label}_glass"
            path = folder / "meshes" / f"{name}.obj"
            _write_obj(path, chosen)
            meshes.append(path)
            parts.append(_visual_and_collision(name, f"meshes/{path.name}", rgba, transparency, retro))
    return parts, tuple(meshes)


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


def _contents_sdf(name: str, parts: list[str]) -> str:
    return (f'<?xml version="1.0" ?>\n<!-- {escape(name).replace("--", "- -")}: the contents, written by bimnav '
            f'export-gazebo -->\n<sdf version="{SDF_VERSION}">\n  <model name="contents">\n'
            f'    <static>true</static>\n    <link name="contents">\n{"".join(parts)}    </link>\n  </model>\n</sdf>\n')


def _model_config(name: str) -> str:
    return ('<?xml version="1.0" ?>\n<model>\n  <name>contents</name>\n  <version>1.0</version>\n'
            f'  <sdf version="{SDF_VERSION}">model.sdf</sdf>\n'
            f"  <description>{escape(name)}: the design model's contents (furniture, services, proxies), written "
            "by bimnav export-gazebo</description>\n</model>\n")


def _world_sdf(name: str, parts: list[str], ground: str, spawn: Spawn, contents: bool) -> str:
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
            + (f"    <include>\n      <uri>model://{CONTENTS_DIR}</uri>\n      <name>contents</name>\n    </include>\n"
               if contents else "") +
            f'    <frame name="robot_spawn">\n'
            f"      <pose>{pose.x_m:.4f} {pose.y_m:.4f} {spawn.z_m:.4f} 0 0 {pose.yaw_rad:.6f}</pose>\n    </frame>\n"
            "  </world>\n</sdf>\n")


def _readme(name: str, spawn: Spawn, count: int, contents: int, included: bool) -> str:
    pose = spawn.pose
    at = f"{pose.x_m:.3f} {pose.y_m:.3f} {spawn.z_m:.3f}"
    position = f"x: {pose.x_m:.3f}, y: {pose.y_m:.3f}, z: {spawn.z_m + 0.05:.3f}"
    turn = f"z: {np.sin(pose.yaw_rad / 2):.6f}, w: {np.cos(pose.yaw_rad / 2):.6f}"
    return f"""# {name} in Gazebo

Written by `bimnav export-gazebo`: `world.sdf` (SDFormat {SDF_VERSION}, for Gazebo Harmonic and later) and its
meshes in `meshes/` ({count} elements of the model, in the map frame of `bimnav map`: metres, z up).
{_contents_note(contents, included)}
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


def _contents_note(contents: int, included: bool) -> str:
    """What the README says of the contents' model."""
    if not contents:
        return "The world is the building's structure; the model has no contents (furniture, services, proxies).\n"
    where = (f"`world.sdf` includes it (`<include>` of `model://{CONTENTS_DIR}`, found on `GZ_SIM_RESOURCE_PATH`; "
             "written with `--contents`)" if included else
             f"`world.sdf` does not include it: a construction site has its structure, not yet the design model's "
             f"contents. `bimnav export-gazebo --contents` writes a world that includes it; or add it to a running "
             f"world:\n\n```bash\ngz service -s /world/{WORLD}/create --reqtype gz.msgs.EntityFactory "
             f"--reptype gz.msgs.Boolean --timeout 5000 \\\n  --req 'sdf_filename: \"{CONTENTS_DIR}/model.sdf\", "
             f"name: \"contents\"'\n```")
    return (f"The world is the building's structure (walls, slabs, columns, beams, curtain walls, windows, stairs, "
            f"railings). The design model's contents, {contents} elements (furniture, the services' terminals "
            f"and devices, proxies), are the static model `{CONTENTS_DIR}/model.sdf` (its meshes in "
            f"`{CONTENTS_DIR}/meshes/`); {where}.\n")
