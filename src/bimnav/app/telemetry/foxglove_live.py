"""Foxglove live, without ROS: the map, scan, pose, path and beacons served over the Foxglove WebSocket
protocol (``foxglove-sdk``, the optional extra ``bimnav[foxglove]``).

Open Foxglove, *Open connection* → *Foxglove WebSocket* → ``ws://HOST:PORT``. The channels, each with
Foxglove's own schema (protobuf encoded), in the REP 105 frames ``map`` and ``base_link``:

- ``/map`` (``foxglove.Grid``): the occupancy grid, one ``int8`` field ``occupancy`` per cell (0 free,
  100 occupied, -1 unknown: nav_msgs/OccupancyGrid's values), row-major from cell (0, 0), rows growing
  with y, the grid's corner at its origin;
- ``/scan`` (``foxglove.LaserScan``, frame ``base_link``): each new sweep, ``inf`` where nothing returned;
- ``/robot/pose`` (``foxglove.PoseInFrame``, frame ``map``) and ``/tf`` (``foxglove.FrameTransform``
  ``map`` → ``base_link``), so that the 3D panel places the scan on the map;
- ``/plan`` (``foxglove.PosesInFrame``): the metric path being followed;
- ``/beacons`` (``foxglove.SceneUpdate``): a sphere and a label per located beacon (UWB asset);
- ``/building`` (``foxglove.SceneUpdate``): the building in 3-D, ``export-3d``'s triangles, a scene entity
  ``building/STOREY/CLASS`` per storey and IFC class (one ``TriangleListPrimitive``, glass see-through), as
  RViz's markers on ``NS/bimnav/building``.

The WebSocket protocol has no latching: the last map, plan, beacons and building are sent again to a client
when it subscribes to them, so a viewer that connects late still sees them. Foxglove-sdk 0.30 speaks
the subprotocol ``foxglove.sdk.v1`` (it refuses the older ``foxglove.websocket.v1``).

The CLI's ``--foxglove PORT`` (``demo``, ``serve``, ``twin``) is::

    live = FoxgloveLive(port)                      # serve on 127.0.0.1:PORT (0: any free port)
    runtime.run(on_tick=mission_hook(live))        # a MissionRuntime; or, with a loop of one's own:
    feed = LiveFeed(live); feed.update(time_s, pose, scan=..., path=..., grid=..., beacons=...)
    live.close()

:func:`mission_hook` returns an ``on_tick`` callback for :meth:`bimnav.navigation.MissionRuntime.run`
(like :meth:`bimnav.app.telemetry.mcap_log.MissionLog.recorder`); a loop without a runtime (the ROS 2 twin's)
calls :meth:`LiveFeed.update` itself. Both send at most ``rate_hz`` updates a second of wall time.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from bimnav.errors import BimnavError, MissingExtraError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
from bimnav.rosmsg import topics, values
from bimnav.rosmsg.building_meshes import TriangleGroup
from bimnav.rosmsg.frames import BASE_LINK_FRAME, MAP_FRAME

if TYPE_CHECKING:
    from bimnav.building import Building
    from bimnav.navigation import MissionRuntime

# the mission log's names (and its /tf), and the beacons that only Foxglove shows
TOPICS = {"map": topics.MAP.name, "scan": topics.SCAN.name, "pose": topics.ROBOT_POSE.name,
          "tf": topics.TF_TOPIC.name, "plan": topics.PLAN.name, "beacons": "/beacons", "building": "/building"}
SUBPROTOCOL = "foxglove.sdk.v1"
BEACON_DIAMETER_M = 0.3


@dataclass(frozen=True)
class Beacon:
    """A located beacon (an asset) to show: its id and position in the map frame."""

    id: str
    x_m: float
    y_m: float
    z_m: float = 0.0


def foxglove_sdk() -> Any:
    """The foxglove-sdk module, imported when first needed: bimnav works without it."""
    try:
        import foxglove
        import foxglove.channels
        import foxglove.messages
    except ImportError as missing:
        raise MissingExtraError("Foxglove live", "foxglove-sdk", "foxglove") from missing
    return foxglove


def _timestamp(fm: Any, time_s: float) -> Any:
    stamp = values.stamp(time_s)
    return fm.Timestamp(stamp.sec, stamp.nanosec)


def _pose(fm: Any, pose: values.Pose) -> Any:
    p = pose.position
    return fm.Pose(position=fm.Vector3(x=p.x, y=p.y, z=p.z), orientation=_quaternion(fm, pose.orientation))


def _planar_pose(fm: Any, x: float, y: float, yaw: float, z: float = 0.0) -> Any:
    return _pose(fm, values.pose(Pose2D(x, y, yaw), z))


def _quaternion(fm: Any, q: values.Quaternion) -> Any:
    return fm.Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)


class FoxgloveLive:
    """A Foxglove WebSocket server on ``host:port`` (``port=0``: a free one, see :attr:`port`) with
    bimnav's channels. Each method sends one message now; call them from any one thread.
    Use it as a context manager, or call :meth:`close`."""

    def __init__(self, port: int, host: str = "127.0.0.1", *, name: str = "bimnav") -> None:
        foxglove = foxglove_sdk()
        self._fm = foxglove.messages
        channels = foxglove.channels
        self._lock = threading.Lock()
        self._latest: dict[int, Any] = {}  # what a late subscriber is sent again
        self._context = foxglove.Context()
        self._map = channels.GridChannel(TOPICS["map"], context=self._context)
        self._scan = channels.LaserScanChannel(TOPICS["scan"], context=self._context)
        self._pose = channels.PoseInFrameChannel(TOPICS["pose"], context=self._context)
        self._tf = channels.FrameTransformChannel(TOPICS["tf"], context=self._context)
        self._plan = channels.PosesInFrameChannel(TOPICS["plan"], context=self._context)
        self._beacons = channels.SceneUpdateChannel(TOPICS["beacons"], context=self._context)
        self._building = channels.SceneUpdateChannel(TOPICS["building"], context=self._context)
        self._latched = {c.id(): c for c in (self._map, self._plan, self._beacons, self._building)}
        self._closed = False
        self._server = foxglove.start_server(name=name, host=host, port=port, context=self._context,
                                             server_listener=_relatch(self))

    def __enter__(self) -> FoxgloveLive:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self.port}"

    def map(self, time_s: float, grid: OccupancyGrid) -> None:
        """The occupancy grid on ``/map``."""
        fm, info = self._fm, values.map_info(grid.frame)
        message = fm.Grid(
            timestamp=_timestamp(fm, time_s), frame_id=MAP_FRAME, pose=_pose(fm, info.origin),
            column_count=info.width, cell_size=fm.Vector2(x=info.resolution, y=info.resolution),
            row_stride=info.width, cell_stride=1,
            fields=[fm.PackedElementField(name="occupancy", offset=0, type=fm.PackedElementFieldNumericType.Int8)],
            data=values.map_cells(grid.frame, grid.occupied, grid.unknown).tobytes())
        self._log_latched(self._map, message)

    def scan(self, scan: LaserScan) -> None:
        """A sweep on ``/scan``, in ``base_link``: beams evenly spaced from the first angle to the last."""
        fm = self._fm
        angles = values.scan_angles(scan.angles_rad)
        self._log(self._scan, fm.LaserScan(
            timestamp=_timestamp(fm, scan.time_s), frame_id=BASE_LINK_FRAME, pose=_planar_pose(fm, 0.0, 0.0, 0.0),
            start_angle=angles.angle_min, end_angle=angles.angle_max,
            ranges=[float(r) for r in scan.ranges_m], intensities=[]))

    def pose(self, time_s: float, pose: Pose2D) -> None:
        """The robot's pose on ``/robot/pose`` and as the ``map`` → ``base_link`` transform on ``/tf``."""
        fm = self._fm
        stamp = _timestamp(fm, time_s)
        placed = values.pose(pose)
        self._log(self._pose, fm.PoseInFrame(timestamp=stamp, frame_id=MAP_FRAME, pose=_pose(fm, placed)))
        self._log(self._tf, fm.FrameTransform(
            timestamp=stamp, parent_frame_id=MAP_FRAME, child_frame_id=BASE_LINK_FRAME,
            translation=fm.Vector3(x=placed.position.x, y=placed.position.y, z=placed.position.z),
            rotation=_quaternion(fm, placed.orientation)))

    def path(self, time_s: float, points: np.ndarray) -> None:
        """The metric path (N×2 map points, in driving order) on ``/plan``; each pose faces the next point."""
        fm = self._fm
        self._log_latched(self._plan, fm.PosesInFrame(
            timestamp=_timestamp(fm, time_s), frame_id=MAP_FRAME,
            poses=[_pose(fm, pose) for pose in values.path_poses(points)]))

    def beacons(self, time_s: float, beacons: Iterable[Beacon]) -> None:
        """The located beacons on ``/beacons``: one scene entity ``beacon/ID`` each (a sphere and its id);
        the scene is replaced as a whole (beacons no longer given are deleted)."""
        fm = self._fm
        stamp = _timestamp(fm, time_s)
        size = fm.Vector3(x=BEACON_DIAMETER_M, y=BEACON_DIAMETER_M, z=BEACON_DIAMETER_M)
        entities = [fm.SceneEntity(
            timestamp=stamp, frame_id=MAP_FRAME, id=f"beacon/{b.id}", frame_locked=True,
            spheres=[fm.SpherePrimitive(pose=_planar_pose(fm, b.x_m, b.y_m, 0.0, b.z_m), size=size,
                                        color=fm.Color(r=1.0, g=0.55, b=0.0, a=1.0))],
            texts=[fm.TextPrimitive(pose=_planar_pose(fm, b.x_m, b.y_m, 0.0, b.z_m + BEACON_DIAMETER_M), billboard=True,
                                    font_size=14.0, scale_invariant=True, color=fm.Color(r=1.0, g=1.0, b=1.0, a=1.0),
                                    text=b.id)]) for b in beacons]
        deletions = [fm.SceneEntityDeletion(timestamp=stamp, type=fm.SceneEntityDeletionType.All)]
        self._log_latched(self._beacons, fm.SceneUpdate(deletions=deletions, entities=entities))

    def building(self, time_s: float, groups: Iterable[TriangleGroup]) -> None:
        """The building on ``/building``: a scene entity per triangle group (its key after ``building/``),
        replacing what was there."""
        fm = self._fm
        stamp = _timestamp(fm, time_s)
        entities = [fm.SceneEntity(
            timestamp=stamp, frame_id=MAP_FRAME, id=f"building/{g.key}", frame_locked=True,
            triangles=[fm.TriangleListPrimitive(pose=_planar_pose(fm, 0.0, 0.0, 0.0),
                                                points=[fm.Point3(x=x, y=y, z=z) for x, y, z in g.points.tolist()],
                                                color=fm.Color(r=g.rgba[0], g=g.rgba[1], b=g.rgba[2], a=g.rgba[3]))])
            for g in groups]
        deletions = [fm.SceneEntityDeletion(timestamp=stamp, type=fm.SceneEntityDeletionType.All)]
        self._log_latched(self._building, fm.SceneUpdate(deletions=deletions, entities=entities))

    def close(self) -> None:
        """Stop the server (clients are disconnected). Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._server.stop()

    def _log(self, channel: Any, message: Any) -> None:
        if not self._closed:
            channel.log(message)

    def _log_latched(self, channel: Any, message: Any) -> None:
        with self._lock:
            self._latest[channel.id()] = message
        self._log(channel, message)

    def _relatch(self, channel_id: int) -> None:
        """A client subscribed to ``channel_id``: send it the last map, plan, beacons or building again."""
        with self._lock:
            message = self._latest.get(channel_id)
            channel = self._latched.get(channel_id)
        if message is not None and channel is not None:
            self._log(channel, message)


def _relatch(live: FoxgloveLive) -> Any:
    """The server listener that resends the latched channels to each new subscriber. The server calls
    every method of ``foxglove.websocket.ServerListener`` (an unsubscribe, a client's disconnect, …):
    the others are that class's own, which do nothing."""
    from foxglove.websocket import ServerListener

    class Relatch(ServerListener):
        def on_subscribe(self, client: Any, channel: Any) -> None:
            live._relatch(channel.id)

    return Relatch()


class LiveFeed:
    """What to send to a :class:`FoxgloveLive`, and when: the pose (and the newest scan) at most
    ``rate_hz`` times a second of wall time, the map, plan and beacons whenever they change."""

    def __init__(self, live: FoxgloveLive, *, rate_hz: float = 10.0, clock: Callable[[], float] = time.monotonic):
        if rate_hz <= 0:
            raise ValueError(f"rate_hz must be positive, got {rate_hz}")
        self.live = live
        self.period_s = 1.0 / rate_hz
        self._clock = clock
        self._next_s = -math.inf
        self._sent: dict[str, Any] = {}

    def update(self, time_s: float, pose: Pose2D, *, scan: LaserScan | None = None, path: np.ndarray | None = None,
               grid: OccupancyGrid | None = None, grid_version: object = None,
               beacons: Iterable[Beacon] | None = None) -> bool:
        """Send what is due; True if this call sent the pose. ``grid`` is sent when it is another
        object or ``grid_version`` changed (a door closed in place); ``path`` when it is another
        array; ``beacons`` when they differ from those last sent; ``scan`` with the pose, if new."""
        if grid is not None and self._changed("grid", (id(grid), grid_version)):
            self.live.map(time_s, grid)
        if path is not None and self._changed("path", id(path)):
            self.live.path(time_s, path)
        if beacons is not None:
            listed = tuple(beacons)
            if self._changed("beacons", listed):
                self.live.beacons(time_s, listed)
        now = self._clock()
        if now < self._next_s:
            return False
        due = self._next_s + self.period_s  # a steady rate; after a stall, one period from now (no burst)
        self._next_s = due if due > now else now + self.period_s
        self.live.pose(time_s, pose)
        if scan is not None and self._changed("scan", id(scan)):
            self.live.scan(scan)
        return True

    def _changed(self, what: str, key: object) -> bool:
        if what in self._sent and self._sent[what] == key:
            return False
        self._sent[what] = key
        return True


def send_building(live: FoxgloveLive, building: Building) -> threading.Thread:
    """The building's triangles (``export-3d``'s bodies) on ``/building``, once, from a thread of its own
    (reading a large model's bodies takes a while, and nothing need wait for it): the thread, started."""

    def send() -> None:
        from bimnav.ifc.bodies import read_bodies
        from bimnav.rosmsg.building_meshes import triangle_groups

        try:
            groups = triangle_groups(read_bodies(building.source))
        except BimnavError as exc:  # a building not read from a file (or the file gone): no 3-D view
            print(f"bimnav: no building in Foxglove: {exc}", flush=True)
            return
        live.building(time.time(), groups)

    thread = threading.Thread(target=send, name="bimnav-foxglove-building", daemon=True)
    thread.start()
    return thread


def runtime_beacons(runtime: MissionRuntime) -> list[Beacon]:
    """The beacons the site has located (its assets), in the map frame."""
    return [Beacon(str(a["id"]), float(a["x"]), float(a["y"]), float(a["z"] or 0.0)) for a in runtime.site.assets()]


def mission_hook(live: FoxgloveLive, *, rate_hz: float = 10.0) -> Callable[[MissionRuntime], None]:
    """A :meth:`MissionRuntime.run` ``on_tick`` callback that shows the mission in Foxglove: the map
    (again when the site changes), the plan when a new one is made, the located beacons, and the
    estimated pose with the newest scan at most ``rate_hz`` times a second of wall time.

    ``--foxglove PORT`` is ``runtime.run(on_tick=mission_hook(FoxgloveLive(PORT)))``; an
    ``on_tick`` already in use is chained as ``lambda r: (theirs(r), hook(r))``.
    """
    feed = LiveFeed(live, rate_hz=rate_hz)

    def on_tick(runtime: MissionRuntime) -> None:
        path = runtime.path
        feed.update(runtime.now_s(), runtime.poses.pose(), scan=runtime.last_scan,
                    path=None if path is None else path.points, grid=runtime.grid, grid_version=runtime.site.version,
                    beacons=runtime_beacons(runtime) if feed._changed("site", runtime.site.version) else None)

    return on_tick
