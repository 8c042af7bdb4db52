"""visualization_msgs: what RViz draws (``Marker``, ``MarkerArray``; field order of the ``.msg`` files)."""

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from cyclonedds.idl import IdlStruct, types

from bimnav.ros2.msgs._idl import Uint8Sequence
from bimnav.ros2.msgs.builtin_interfaces import Duration
from bimnav.ros2.msgs.geometry_msgs import Point, Pose, Vector3
from bimnav.ros2.msgs.sensor_msgs import CompressedImage
from bimnav.ros2.msgs.std_msgs import ColorRGBA, Header


@dataclass
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    """Where a marker's vertex lies in its texture, each in [0, 1]."""

    u: types.float32 = 0.0
    v: types.float32 = 0.0


@dataclass
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    """A mesh file sent in the message (``filename`` and its bytes), for ``embedded://`` mesh markers."""

    filename: str = ""
    data: Uint8Sequence = field(default_factory=list)


if TYPE_CHECKING:
    PointSequence = Sequence[Point]
    ColorSequence = Sequence[ColorRGBA]
    UVSequence = Sequence[UVCoordinate]
else:
    PointSequence = types.sequence[Point]
    ColorSequence = types.sequence[ColorRGBA]
    UVSequence = types.sequence[UVCoordinate]


@dataclass
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    """One thing for RViz to draw in ``header.frame_id``: a shape of ``type`` (:data:`TRIANGLE_LIST`: every
    three ``points`` a triangle, in ``color``) at ``pose``, named by ``ns`` and ``id``."""

    header: Header = field(default_factory=Header)
    ns: str = ""
    id: types.int32 = 0
    type: types.int32 = 0
    action: types.int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Duration = field(default_factory=Duration)
    frame_locked: bool = False
    points: PointSequence = field(default_factory=list)
    colors: ColorSequence = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: UVSequence = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


TRIANGLE_LIST = 11  # Marker.type
ADD, DELETEALL = 0, 3  # Marker.action

if TYPE_CHECKING:
    MarkerSequence = Sequence[Marker]
else:
    MarkerSequence = types.sequence[Marker]


@dataclass
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    """Markers sent together (RViz's *MarkerArray* display)."""

    markers: MarkerSequence = field(default_factory=list)
