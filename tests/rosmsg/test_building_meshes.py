"""The building's triangles for RViz and Foxglove: every triangle of ``export-3d``'s bodies once, grouped by
storey and IFC class; the MarkerArray of them gives rosbags' bytes (an independent CDR serializer)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from bimnav.ifc.bodies import read_bodies
from bimnav.ros2 import convert
from bimnav.rosmsg.building_meshes import GLASS_ALPHA, triangle_groups


@pytest.fixture(scope="module")
def bodies(demo_ifc):
    return read_bodies(demo_ifc)


def test_every_triangle_of_every_body_is_in_its_storey_and_class_group_once(bodies):
    groups = triangle_groups(bodies)
    assert sum(len(g.points) for g in groups) == 3 * sum(len(b.faces) for b in bodies.bodies)
    names = {s.id: s.name for s in bodies.storeys}
    for group in groups:
        members = [b for b in bodies.bodies if names.get(b.storey or "", "(no storey)") == group.namespace
                   and b.ifc_class.removesuffix("StandardCase") == group.ifc_class and b.is_glass == group.glass]
        assert members, group.key
        # the triangles of its bodies, in the file's order: corner by corner
        assert np.array_equal(group.points, np.concatenate([b.verts[b.faces].reshape(-1, 3) for b in members]))
        assert group.rgba[3] == (GLASS_ALPHA if group.glass else 1.0)
    assert len({g.key for g in groups}) == len(groups)
    assert Counter(g.glass for g in groups)[True] >= 1  # the demo has glass: its own see-through groups


def test_the_marker_array_gives_rosbags_bytes_and_reads_back(bodies):
    groups = triangle_groups(bodies)[:3]
    msg = convert.building_markers_msg(groups, time_s=12.5)
    assert [m.action for m in msg.markers] == [3, 0, 0, 0]  # DELETEALL, then ADD each group
    assert {m.type for m in msg.markers[1:]} == {11}  # TRIANGLE_LIST
    assert [m.ns for m in msg.markers[1:]] == [g.key for g in groups]
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    stamp = types["builtin_interfaces/msg/Time"](sec=12, nanosec=500_000_000)
    header = types["std_msgs/msg/Header"](stamp=stamp, frame_id="map")
    ours = []
    for marker in msg.markers:
        c = marker.color
        ours.append(store.types["visualization_msgs/msg/Marker"](
            header=header, ns=marker.ns, id=marker.id, type=marker.type, action=marker.action,
            pose=types["geometry_msgs/msg/Pose"](position=types["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
                                                  orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0,
                                                                                                    w=1.0)),
            scale=types["geometry_msgs/msg/Vector3"](x=marker.scale.x, y=marker.scale.y, z=marker.scale.z),
            color=types["std_msgs/msg/ColorRGBA"](r=c.r, g=c.g, b=c.b, a=c.a),
            lifetime=types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
            points=[types["geometry_msgs/msg/Point"](x=p.x, y=p.y, z=p.z) for p in marker.points], colors=[],
            texture_resource="", texture=types["sensor_msgs/msg/CompressedImage"](
                header=types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                                                    frame_id=""), format="", data=np.zeros(0, np.uint8)),
            uv_coordinates=[], text="", mesh_resource="",
            mesh_file=types["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
            mesh_use_embedded_materials=False))
    theirs = store.serialize_cdr(types["visualization_msgs/msg/MarkerArray"](markers=ours),
                                 "visualization_msgs/msg/MarkerArray")
    assert bytes(msg.serialize()) == bytes(theirs)
    back = store.deserialize_cdr(bytes(msg.serialize()), "visualization_msgs/msg/MarkerArray")
    assert np.array_equal(np.array([[p.x, p.y, p.z] for p in back.markers[1].points]), groups[0].points)
