"""Foxglove live: a real WebSocket client on 127.0.0.1 speaks the Foxglove protocol to bimnav's server.

The client (the ``websockets`` package) connects with the SDK's subprotocol, reads the ``serverInfo``
and ``advertise`` ops, subscribes, and decodes each binary message frame (opcode 1, subscription id,
log time, payload) with Google's protobuf runtime from the schema the server advertised (a
FileDescriptorSet): an implementation independent of the SDK that encoded it. Expected values are
written by hand (a 3 × 4 grid, a quarter turn) or taken from the runtime the server shows.
"""

from __future__ import annotations

import asyncio
import base64
import json
import math
import struct
import sys
import threading
import time

import numpy as np
import pytest
import websockets
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from bimnav.app.telemetry.foxglove_live import (
    SUBPROTOCOL,
    TOPICS,
    Beacon,
    FoxgloveLive,
    LiveFeed,
    mission_hook,
)
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import GridFrame, OccupancyGrid

DEADLINE_S = 20.0
SCHEMAS = {"/map": "foxglove.Grid", "/scan": "foxglove.LaserScan", "/robot/pose": "foxglove.PoseInFrame",
           "/tf": "foxglove.FrameTransform", "/plan": "foxglove.PosesInFrame", "/beacons": "foxglove.SceneUpdate",
           "/building": "foxglove.SceneUpdate"}


def decoder(channel: dict):
    """The protobuf message class of an advertised channel, built from its FileDescriptorSet."""
    files = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"])).file
    pool = descriptor_pool.DescriptorPool()
    pending = list(files)
    while pending:  # dependencies first, whatever order the set lists them in
        added = [f for f in pending if all(pool_has(pool, d) for d in f.dependency)]
        assert added, "a schema file depends on a file that is not in the set"
        for f in added:
            pool.Add(f)
            pending.remove(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))


def pool_has(pool, name: str) -> bool:
    try:
        pool.FindFileByName(name)
        return True
    except KeyError:
        return False


class Client:
    """A Foxglove WebSocket client: the channels the server advertised, subscriptions, decoded messages."""

    def __init__(self, websocket):
        self.ws = websocket
        self.server_info: dict = {}
        self.channels: dict[str, dict] = {}
        self.subscriptions: dict[int, str] = {}  # subscription id -> topic
        self.received: dict[str, list] = {}
        self.frames: list[tuple[int, int]] = []  # (subscription id, log time) of each message frame
        self._decoders: dict[str, object] = {}

    async def handshake(self, topics=tuple(TOPICS.values())) -> None:
        while not self.server_info or not set(topics) <= set(self.channels):
            await self._receive_one(DEADLINE_S)

    async def subscribe(self, *topics: str) -> None:
        subscriptions = []
        for topic in topics:
            sid = len(self.subscriptions) + 1
            self.subscriptions[sid] = topic
            self.received.setdefault(topic, [])
            subscriptions.append({"id": sid, "channelId": self.channels[topic]["id"]})
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))

    async def until(self, condition, what: str, *, poke=None) -> None:
        """Receive until ``condition()``; ``poke()`` (a publish) before each wait, if given."""
        deadline = time.monotonic() + DEADLINE_S
        while not condition():
            left = deadline - time.monotonic()
            if left <= 0:
                pytest.fail(f"no {what} within {DEADLINE_S} s")
            if poke is not None:
                poke()
            try:
                await self._receive_one(min(left, 0.2))
            except TimeoutError:
                pass

    async def _receive_one(self, timeout_s: float) -> None:
        frame = await asyncio.wait_for(self.ws.recv(), timeout_s)
        if isinstance(frame, str):
            op = json.loads(frame)
            if op["op"] == "serverInfo":
                self.server_info = op
            elif op["op"] == "advertise":
                self.channels.update({c["topic"]: c for c in op["channels"]})
            return
        opcode, sid, log_time = struct.unpack_from("<BIQ", frame, 0)
        assert opcode == 1, f"binary opcode {opcode} is not a message frame"
        topic = self.subscriptions[sid]
        if topic not in self._decoders:
            self._decoders[topic] = decoder(self.channels[topic])
        self.frames.append((sid, log_time))
        self.received[topic].append(self._decoders[topic].FromString(frame[13:]))


async def connect(live: FoxgloveLive) -> Client:
    websocket = await websockets.connect(f"ws://127.0.0.1:{live.port}", subprotocols=[SUBPROTOCOL])
    assert websocket.subprotocol == SUBPROTOCOL
    client = Client(websocket)
    await client.handshake()
    return client


def tiny_grid() -> OccupancyGrid:
    frame = GridFrame(origin_x_m=-1.0, origin_y_m=2.0, resolution_m=0.5, rows=3, cols=4)
    occupied = np.zeros((3, 4), bool)
    unknown = np.zeros((3, 4), bool)
    occupied[0, 1] = occupied[2, 3] = True
    unknown[1, 0] = True
    zeros = np.zeros((3, 4), bool)
    return OccupancyGrid(frame=frame, storey=None, occupied=occupied, unknown=unknown, keepout=zeros,
                         glass_zone=zeros, speed=np.ones((3, 4)))


def test_a_client_gets_server_info_the_channels_and_a_scan_it_subscribed_to():
    with FoxgloveLive(0, name="bimnav-test") as live:
        async def session():
            client = await connect(live)
            async with client.ws:
                assert client.server_info["name"] == "bimnav-test"
                assert {t: c["schemaName"] for t, c in client.channels.items()} == SCHEMAS
                assert {c["encoding"] for c in client.channels.values()} == {"protobuf"}
                await client.subscribe("/scan")
                scan = LaserScan(time_s=12.25, angles_rad=np.array([-1.5, 0.0, 1.5]),
                                 ranges_m=np.array([1.25, math.inf, 0.5]), range_min_m=0.1, range_max_m=30.0)
                # the subscription takes effect on the server's side some time after it is sent: publish until heard
                await client.until(lambda: client.received["/scan"], "scan frame", poke=lambda: live.scan(scan))
                return client

        client = asyncio.run(session())
    got = client.received["/scan"][0]
    assert (got.timestamp.seconds, got.timestamp.nanos) == (12, 250_000_000)
    assert got.frame_id == "base_link"
    assert (got.start_angle, got.end_angle) == (-1.5, 1.5)
    assert list(got.ranges) == [1.25, math.inf, 0.5]
    assert client.frames[0][0] == 1  # the subscription id the client chose


def test_a_late_subscriber_gets_the_map_plan_and_beacons_sent_before_it_came():
    with FoxgloveLive(0) as live:
        live.map(3.0, tiny_grid())
        live.path(3.0, np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]))
        live.beacons(3.0, [Beacon("B7", 4.0, 5.0, 1.65)])

        async def session():
            client = await connect(live)
            async with client.ws:
                await client.subscribe("/map", "/plan", "/beacons", "/robot/pose", "/tf")
                await client.until(lambda: all(client.received[t] for t in ("/map", "/plan", "/beacons")),
                                   "map, plan and beacons")
                await client.until(lambda: client.received["/tf"] and client.received["/robot/pose"], "pose",
                                   poke=lambda: live.pose(4.5, Pose2D(1.0, -2.0, math.pi / 2)))
                return client

        client = asyncio.run(session())
    grid = client.received["/map"][0]
    assert (grid.column_count, grid.row_stride, grid.cell_stride) == (4, 4, 1)
    assert (grid.cell_size.x, grid.cell_size.y) == (0.5, 0.5)
    assert (grid.pose.position.x, grid.pose.position.y, grid.frame_id) == (-1.0, 2.0, "map")
    assert [(f.name, f.offset, f.type) for f in grid.fields] == [("occupancy", 0, 2)]  # INT8
    # row 0 (nearest the origin, lowest y) first: written by hand from tiny_grid
    expected = [0, 100, 0, 0,
                -1, 0, 0, 0,
                0, 0, 0, 100]
    assert list(np.frombuffer(grid.data, np.int8)) == expected

    plan = client.received["/plan"][0]
    assert [(p.position.x, p.position.y) for p in plan.poses] == [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0)]
    yaws = [2 * math.atan2(p.orientation.z, p.orientation.w) for p in plan.poses]
    assert yaws == pytest.approx([0.0, math.pi / 2, math.pi / 2])  # each faces the next point

    scene = client.received["/beacons"][0]
    assert [e.id for e in scene.entities] == ["beacon/B7"]
    sphere = scene.entities[0].spheres[0]
    assert (sphere.pose.position.x, sphere.pose.position.y, sphere.pose.position.z) == (4.0, 5.0, 1.65)
    assert scene.entities[0].texts[0].text == "B7"

    tf = client.received["/tf"][0]
    assert (tf.parent_frame_id, tf.child_frame_id) == ("map", "base_link")
    assert (tf.translation.x, tf.translation.y) == (1.0, -2.0)
    half = math.sqrt(0.5)  # a quarter turn about z
    assert (tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w) == pytest.approx((0.0, 0.0, half, half))
    pose = client.received["/robot/pose"][0]
    assert (pose.frame_id, pose.pose.position.x, pose.pose.position.y) == ("map", 1.0, -2.0)


def test_a_late_subscriber_gets_the_building_as_triangle_lists_per_storey_and_class():
    from bimnav.building.model import Storey
    from bimnav.ifc.bodies import Bodies, Body
    from bimnav.rosmsg.building_meshes import triangle_groups

    square = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 0.0, 3.0], [0.0, 0.0, 3.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    bodies = Bodies("b", (Storey("s0", "Ground", 0.0),), (
        Body("w1", "IfcWallStandardCase", "W", "s0", (), "concrete", square, faces),
        Body("g1", "IfcWindow", "G", "s0", ("Glass",), "glass", square + [0.0, 5.0, 0.0], faces[:1])))
    with FoxgloveLive(0) as live:
        live.building(1.0, triangle_groups(bodies))

        async def session():
            client = await connect(live)
            async with client.ws:
                await client.subscribe("/building")
                await client.until(lambda: client.received["/building"], "building")
                return client

        client = asyncio.run(session())
    scene = client.received["/building"][0]
    assert [d.type for d in scene.deletions] == [1]  # ALL: what an earlier building drew goes
    assert [e.id for e in scene.entities] == ["building/Ground/IfcWall", "building/Ground/IfcWindow/glass"]
    wall, window = (e.triangles[0] for e in scene.entities)
    assert [(p.x, p.y, p.z) for p in wall.points] == [tuple(p) for p in square[faces].reshape(-1, 3)]
    assert [(p.x, p.y, p.z) for p in window.points] == [(0.0, 5.0, 0.0), (2.0, 5.0, 0.0), (2.0, 5.0, 3.0)]
    assert window.color.a == pytest.approx(0.3) and wall.color.a == 1.0
    assert {e.frame_id for e in scene.entities} == {"map"}


class Recorded:
    """A stand-in for FoxgloveLive that lists the calls made on it."""

    def __init__(self):
        self.calls: list[tuple[str, float]] = []

    def __getattr__(self, name):
        return lambda time_s, *args: self.calls.append((name, time_s if name != "scan" else time_s.time_s))


def test_clients_that_unsubscribe_and_leave_leave_no_error_in_the_server_s_log(caplog):
    """The server calls its listener on every event (an unsubscribe, a disconnect): none may fail."""
    with FoxgloveLive(0) as live:
        live.map(3.0, tiny_grid())

        async def mapped(*, then_unsubscribe: bool) -> None:
            client = await connect(live)
            async with client.ws:
                await client.subscribe("/map")
                await client.until(lambda: client.received["/map"], "map")
                if then_unsubscribe:
                    await client.ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [1]}))

        async def session():
            await mapped(then_unsubscribe=True)
            await mapped(then_unsubscribe=False)  # leaves subscribed
            # a third client's latched map comes after the server has handled the others' leaving
            await mapped(then_unsubscribe=False)

        with caplog.at_level("WARNING"):
            asyncio.run(session())
    assert [r.getMessage() for r in caplog.records if r.name.startswith("foxglove")] == []


def test_the_feed_sends_the_pose_at_its_rate_and_the_rest_when_it_changes():
    now = [0.0]
    live = Recorded()
    feed = LiveFeed(live, rate_hz=4.0, clock=lambda: now[0])  # at most every 0.25 s of wall time
    grid, path = tiny_grid(), np.zeros((2, 2))
    scan = LaserScan(time_s=0.0, angles_rad=np.zeros(2), ranges_m=np.ones(2), range_min_m=0.1, range_max_m=5.0)
    sent = []
    for tick in range(10):  # ticks 0.1 s of wall time apart
        now[0] = tick * 0.1
        sent.append(feed.update(float(tick), Pose2D(0.0, 0.0, 0.0), scan=scan, path=path, grid=grid, grid_version=1,
                                beacons=[Beacon("a", 0.0, 0.0)]))
    # wall times 0, 0.3, 0.5, 0.8 are the first at or past each 0.25 s step (0, 0.25, 0.5, 0.75)
    assert [t for t, s in enumerate(sent) if s] == [0, 3, 5, 8]
    assert [c for c in live.calls if c[0] == "pose"] == [("pose", 0.0), ("pose", 3.0), ("pose", 5.0), ("pose", 8.0)]
    assert [c[0] for c in live.calls[:4]] == ["map", "path", "beacons", "pose"]
    assert [c for c in live.calls if c[0] == "scan"] == [("scan", 0.0)]  # the same sweep is sent once
    assert sum(c[0] in ("map", "path", "beacons") for c in live.calls) == 3
    feed.update(10.0, Pose2D(0.0, 0.0, 0.0), grid=grid, grid_version=2)  # a door closed in place
    assert live.calls[-1] == ("map", 10.0)


def test_the_mission_hook_shows_a_running_mission(demo_building):
    from bimnav.navigation import GroundTruthPose, MissionRuntime, Site
    from bimnav.sim import Simulator, build_world

    site = Site(demo_building)
    grid = site.grid()
    simulator = Simulator(build_world(demo_building, grid), Pose2D(2.0, 12.0, 0.0), seed=0)
    runtime = MissionRuntime(site, grid, simulator, GroundTruthPose(simulator))
    runtime.move("CORRIDOR EST")
    assert runtime.path is not None

    with FoxgloveLive(0) as live:
        async def session():
            client = await connect(live)
            async with client.ws:
                await client.subscribe("/map", "/plan", "/robot/pose", "/scan")
                # the subscription is in place once the latched map comes back after a first tick
                hook = mission_hook(live, rate_hz=1000.0)
                hook(runtime)
                await client.until(lambda: client.received["/map"], "map")
                mission = threading.Thread(target=runtime.run, kwargs={"max_time_s": 3.0, "on_tick": hook})
                mission.start()
                await asyncio.to_thread(mission.join, DEADLINE_S)
                final = runtime.poses.pose()

                def final_pose_heard():
                    poses = client.received["/robot/pose"]
                    return poses and (poses[-1].pose.position.x, poses[-1].pose.position.y) == (final.x_m, final.y_m)

                # the hook called again, as a session's next ticks call it: the pose where the run left the
                # robot goes out once the rate's period since the last pose sent has passed
                await client.until(final_pose_heard, "final pose", poke=lambda: hook(runtime))
                return client

        client = asyncio.run(session())
    runtime.close()
    site.close()
    grid_message = client.received["/map"][0]
    values = np.frombuffer(grid_message.data, np.int8).reshape(grid.frame.rows, grid.frame.cols)
    assert np.array_equal(values == 100, grid.occupied)
    assert np.array_equal(values == -1, grid.unknown & ~grid.occupied)
    assert grid_message.column_count == grid.frame.cols
    plan = client.received["/plan"][-1]
    assert np.allclose([(p.position.x, p.position.y) for p in plan.poses], runtime.path.points)
    assert len(client.received["/robot/pose"]) > 10  # the robot drove on, tick after tick
    assert client.received["/scan"] and len(client.received["/scan"][-1].ranges) == len(runtime.last_scan.ranges_m)


def test_without_foxglove_sdk_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "foxglove", None)  # import foxglove now raises ImportError
    with pytest.raises(BimnavError, match=r"bimnav\[foxglove\]"):
        FoxgloveLive(0)
