"""Which robot an operator session drives: the seam between the session and its robot.

A :class:`RobotBackend` puts a robot on one storey of a site and gives the session a :class:`Drive`:
the mission runtime over that robot and pose source, and what the session may know beside it (the
simulator's truth, when the robot is simulated in process; the robot's link, when it is on a network).

- ``twin`` (:class:`TwinBackend`): the digital twin in process, as ``bimnav demo`` always drove it.
- ``ros2`` (:class:`Ros2Backend`): a robot on the ROS 2 wire (:class:`bimnav.ros2.robot_backend.Ros2Robot`),
  with the operator side's topics (:class:`bimnav.ros2.operator.OperatorTopics`).
- ``nav2`` (:class:`Nav2Backend`): a robot that runs Nav2, handed bimnav's legs on ``goal_pose`` and its
  semantic layer as a keepout mask, placed by Nav2's localization (:mod:`bimnav.ros2.nav2`).

A new backend (Nav2, a vendor SDK) is a class with :meth:`RobotBackend.drive` and an entry in
:data:`BACKENDS`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from bimnav.app.services.twin import Start, digital_twin, start_pose, storey_of
from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomTrail
from bimnav.localization import LocalizedPose
from bimnav.navigation import Localization, MissionRuntime, MissionState, Site
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.navigation.robot_interface import Robot
from bimnav.sim import Simulator

if TYPE_CHECKING:
    from bimnav.ros2.nav2 import FilterMasks, Nav2Legs, Nav2Robot
    from bimnav.ros2.operator import OperatorTopics
    from bimnav.ros2.robot_backend import Ros2Robot

SILENCE_S = 1.0  # no odometry or scan this long: the robot is silent
PUBLISH_EVERY_S = 0.1  # the operator side's pose, tf and path: 10 Hz


class RobotLink(Protocol):
    """What a robot on a network adds to a drive: whether it still speaks, and what the session says
    back on its network each control period."""

    def ready(self) -> bool:
        """Whether the robot has spoken at all: until then there is nothing to sense or steer on."""

    def silence(self) -> str | None:
        """Why the robot counts as silent now, or None while its data flows."""

    def heard_ago_s(self) -> float | None:
        """How long ago the robot last spoke (None: it never has)."""

    def after_tick(self, runtime: MissionRuntime) -> list[Pose2D]:
        """Publish what viewers see; return the poses an operator gave on the network (RViz's)."""


@dataclass
class Drive:
    """A robot driven on one storey: its runtime, the truth (``simulator``) only where the robot is
    simulated in process, ``link`` where it is on a network, and its ``score``: the truth's where there
    is one (:class:`bimnav.sim.TrialScore`), else the estimate's (:meth:`observe`)."""

    runtime: MissionRuntime
    simulator: Simulator | None = None
    score: RoomTrail | None = None
    link: RobotLink | None = None

    @property
    def robot(self) -> Robot:
        return self.runtime.robot

    def speed_mps(self) -> float:
        """The true speed of a simulated robot; a real one's measured (odometry)."""
        return self.simulator.speed_mps if self.simulator is not None else self.robot.odometry().v_mps

    def true_pose(self) -> Pose2D | None:
        """The simulator's truth, or None: a real robot has none."""
        return None if self.simulator is None else self.simulator.true_pose()

    def observe(self, estimate: Pose2D) -> None:
        """Score a robot that has no truth on where it believes it is, after each control period."""
        if self.simulator is None and self.score is not None:
            self.score.observe(estimate)

    def advance(self, dt_s: float) -> None:
        """Let a control period pass: the twin steps; a robot on a network moves by itself while the
        session's loop waits out the period."""
        if self.simulator is not None:
            self.simulator.advance(dt_s)

    def close(self) -> None:
        self.runtime.close()


class RobotBackend(Protocol):
    kind: str
    realtime: bool  # the robot's clock is the wall's: the session cannot speed it up

    def drive(self, site: Site, start: Start, *, seed: int, localization: Localization) -> Drive:
        """The robot standing in ``start``'s room, or on its storey (its storey's grid), steered on
        ``localization``."""

    def close(self) -> None: ...


class TwinBackend:
    """The digital twin in process (:func:`bimnav.app.services.twin.digital_twin`); its clock counted from now."""

    kind = "twin"
    realtime = False

    def __init__(self, world: Building | None = None):
        self.world = world  # the floor as built, when the twin drives in another model than the one planned on

    def drive(self, site: Site, start: Start, *, seed: int, localization: Localization) -> Drive:
        finds = self.world is not None  # in a world unlike the model: what it lacks, and where it is wrong
        twin = digital_twin(site, start, seed=seed, clock_offset_s=time.time(), localization=localization,
                            world=self.world, elements=ElementFinderConfig() if finds else None,
                            deviations=DeviationConfig() if finds else None)
        return Drive(twin.runtime, twin.simulator, twin.score)

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class Ros2Options:
    """A robot on the ROS 2 wire: its namespace, domain (None: ``ROS_DOMAIN_ID``), distribution, topic
    remaps (``NAME=TOPIC``, :class:`bimnav.ros2.robot_backend.RobotTopics`) and command type."""

    namespace: str = ""
    domain_id: int | None = None
    distro: str = "jazzy"
    remaps: tuple[str, ...] = ()
    cmd_vel_stamped: bool = False
    wait_s: float = 0.0  # wait this long for the robot's first odometry and scan (0: do not wait)


@dataclass
class Ros2Backend:
    """A robot on the ROS 2 wire, steered on bimnav's localizer, assumed to stand where the site's
    start room puts it until the operator says otherwise (Set robot pose, RViz's 2D Pose Estimate, or
    a global relocalization)."""

    options: Ros2Options = field(default_factory=Ros2Options)
    kind = "ros2"
    realtime = True

    def __post_init__(self) -> None:
        from bimnav.ros2.node import Node
        from bimnav.ros2.operator import OperatorTopics
        from bimnav.ros2.robot_backend import RobotTopics

        o = self.options
        self.node = Node("bimnav", o.namespace, domain_id=o.domain_id, distro=o.distro)
        self.topics = RobotTopics().remapped(o.remaps)
        self.operator = OperatorTopics(self.node)
        self._robot: Ros2Robot | None = None
        self._building_sent = False

    def drive(self, site: Site, start: Start, *, seed: int, localization: Localization) -> Drive:
        from bimnav.ros2.robot_backend import Ros2Robot

        if localization == Localization.TRUTH:
            raise BimnavError("a robot on the ROS 2 wire has no truth to steer on: choose --localization "
                              "bridge, pf or naive")
        if self._robot is None:
            self._robot = Ros2Robot(self.node, site.robot, topics=self.topics,
                                    cmd_vel_stamped=self.options.cmd_vel_stamped)
            if self.options.wait_s > 0 and not self._robot.wait_for_data(timeout_s=self.options.wait_s):
                print(f"bimnav: no odometry and scan from the robot on {self.node.topic_name(self.topics.odom)} "
                      f"and {self.node.topic_name(self.topics.scan)} yet; waiting for it", flush=True)
        robot = self._robot
        grid = site.grid(storey_of(start))
        poses = LocalizedPose(grid, start_pose(site, grid, start), mode=localization.value, seed=seed)
        robot.tag_position = lambda: (*poses.pose().xy, site.robot.uwb_tag_height_m)
        runtime = MissionRuntime(site, grid, robot, poses)
        self.operator.publish_map(grid, time_s=time.time())
        if not self._building_sent:
            self._building_sent = True
            threading.Thread(target=self._publish_building, args=(site.building,), name="bimnav-building",
                             daemon=True).start()
        return Drive(runtime, score=_estimate_score(site, runtime), link=Ros2Link(robot, self.operator, poses))

    def _publish_building(self, building: Building) -> None:
        """The building's triangles (``export-3d``'s bodies) on ``bimnav/building``, once: read in a thread
        of their own, as a large model takes a while and the robot need not wait for it."""
        from bimnav.ifc.bodies import read_bodies
        from bimnav.rosmsg.building_meshes import triangle_groups

        try:
            groups = triangle_groups(read_bodies(building.source))
        except BimnavError as exc:  # a building not read from a file (or the file gone): no 3-D view
            print(f"bimnav: no building on {self.node.topic_name('bimnav/building')}: {exc}", flush=True)
            return
        self.operator.publish_building(groups, time_s=time.time())

    def close(self) -> None:
        if self._robot is not None:
            self._robot.stop()
        self.node.close()


class _WireLink:
    """What every robot on the wire shares: ready once heard, silent after :data:`SILENCE_S` without a
    message (``robot`` has ``heard()`` and ``silent_s()``; ``SILENT`` says what went quiet)."""

    SILENT = ""
    robot: Ros2Robot | Nav2Robot

    def ready(self) -> bool:
        return self.robot.heard()

    def heard_ago_s(self) -> float | None:
        return self.robot.silent_s() if self.robot.heard() else None

    def silence(self) -> str | None:
        silent = self.robot.silent_s()
        if silent < SILENCE_S:
            return None
        return f"{self.SILENT} for {silent:.1f} s"


class Ros2Link(_WireLink):
    """The silence watch, the command watchdog and the operator's topics of a :class:`Ros2Backend` drive."""

    SILENT = "the robot is silent: no odometry or scan"

    def __init__(self, robot: Ros2Robot, operator: OperatorTopics, poses: LocalizedPose) -> None:
        self.robot, self.operator, self.poses = robot, operator, poses
        self._published_at = -float("inf")

    def after_tick(self, runtime: MissionRuntime) -> list[Pose2D]:
        # the watchdog: a command stream never outlives its mission
        if runtime.state != MissionState.MOVING and self.robot.last_command != (0.0, 0.0):
            self.robot.stop()
        now = time.monotonic()
        if now - self._published_at >= PUBLISH_EVERY_S:
            self._published_at = now
            stamp = self.robot.time_s or time.time()
            covariance = np.asarray(self.poses.ekf.covariance, dtype=float)[:3, :3]
            self.operator.publish_pose(self.poses.pose(), covariance, self.robot.odometry(), time_s=stamp)
            path = runtime.path
            self.operator.publish_path(None if path is None else path.points, time_s=stamp)
        return self.operator.initial_poses()


@dataclass
class Nav2Backend:
    """A robot that already runs Nav2 (:mod:`bimnav.ros2.nav2`): bimnav plans the rooms and the path,
    Nav2 drives each leg (``goal_pose``) and localizes (tf, ``amcl_pose``); bimnav's own localizer and
    controller stay idle, so ``localization`` is not used. Nav2 must run on bimnav's map of the storey
    (``bimnav map``), so that both share the ``map`` frame the keepout mask is drawn in."""

    options: Ros2Options = field(default_factory=Ros2Options)
    kind = "nav2"
    realtime = True

    def __post_init__(self) -> None:
        from bimnav.ros2.node import Node

        o = self.options
        if o.remaps or o.cmd_vel_stamped:
            raise BimnavError("with --robot nav2, Nav2 drives the robot: --topic and --cmd-vel-stamped do not apply")
        self.node = Node("bimnav", o.namespace, domain_id=o.domain_id, distro=o.distro)
        self._robot: Nav2Robot | None = None
        self._masks: FilterMasks | None = None

    def drive(self, site: Site, start: Start, *, seed: int, localization: Localization) -> Drive:
        from bimnav.ros2.nav2 import FilterMasks, Nav2Legs, Nav2Pose, Nav2Robot

        grid = site.grid(storey_of(start))
        if self._robot is None:
            self._robot = Nav2Robot(self.node, site.robot, start=start_pose(site, grid, start))
        if self._masks is not None:
            self._masks.close()
        self._masks = FilterMasks(self.node, site, grid)
        runtime = MissionRuntime(site, grid, self._robot, Nav2Pose(self._robot))
        if self.options.wait_s > 0 and not _wait(self._robot.heard, self.options.wait_s):
            print(f"bimnav: no pose from Nav2 on {self.node.topic_name('/tf')} or "
                  f"{self.node.topic_name('amcl_pose')} yet; waiting for it", flush=True)
        return Drive(runtime, score=_estimate_score(site, runtime),
                     link=Nav2Link(self._robot, Nav2Legs(self._robot, runtime.room_at)))

    def close(self) -> None:
        if self._robot is not None:
            self._robot.stop()
        if self._masks is not None:
            self._masks.close()
        self.node.close()


def _estimate_score(site: Site, runtime: MissionRuntime) -> RoomTrail:
    """The rooms and construction zones a robot with no truth enters, by its estimate."""
    return RoomTrail(runtime.rooms, lambda: site.conditions.hazards)


def _wait(condition: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.01)
    return True


class Nav2Link(_WireLink):
    """The silence watch and the leg handoff of a :class:`Nav2Backend` drive."""

    SILENT = "Nav2 is silent: no pose (tf or amcl_pose)"

    def __init__(self, robot: Nav2Robot, legs: Nav2Legs) -> None:
        self.robot, self.legs = robot, legs

    def after_tick(self, runtime: MissionRuntime) -> list[Pose2D]:
        path = runtime.path
        self.legs.follow(None if path is None else path.points, moving=runtime.state == MissionState.MOVING)
        return []  # a pose given on initialpose is AMCL's, which reads it itself


BACKENDS: dict[str, Callable[[Ros2Options], RobotBackend]] = {
    "twin": lambda _: TwinBackend(),
    "ros2": Ros2Backend,
    "nav2": Nav2Backend,
}


def robot_backend(kind: str = "twin", *, ros2: Ros2Options | None = None) -> RobotBackend:
    """The backend ``kind`` (:data:`BACKENDS`: ``twin``, ``ros2``, ``nav2``); ``ros2`` configures a ROS 2
    or Nav2 one."""
    try:
        make = BACKENDS[kind]
    except KeyError:
        raise BimnavError(f"--robot must be one of {', '.join(BACKENDS)}, got {kind!r}") from None
    return make(ros2 or Ros2Options())
