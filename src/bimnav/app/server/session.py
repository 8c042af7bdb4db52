"""One operator session: a building, its digital twin, the mission runtime and its control loop."""

from __future__ import annotations

import math
import threading
import time
from collections import deque

from bimnav.app.study import StudyLog
from bimnav.app.twin import digital_twin
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, MissionState, Site


class OperatorSession:
    """Everything the GUI drives, behind one lock; :meth:`start` runs the control loop in a thread.

    The robot is the simulated one (the digital twin of the building); a real robot backend would
    take the simulator's place behind the same runtime. It steers on its own estimate
    (``localization``, see :func:`bimnav.app.twin.digital_twin`); the truth is shown beside it.

    The UWB beacons the robot hears are listed; one of them can be located by an active survey
    (:class:`bimnav.navigation.BeaconSurvey`), with the tag's range bias ``uwb_bias_m`` (from
    ``bimnav uwb-calibrate``) and the beacon's mounting height, from ``beacon_heights_m`` (the
    equipment register; the demo building's is built in) or given with the request.
    """

    def __init__(self, site: Site, *, start_room: str | None = None, seed: int = 0, speedup: float = 1.0,
                 localization: str = "bridge", uwb_bias_m: float = 0.2,
                 beacon_heights_m: dict[str, float] | None = None):
        building = self.building = site.building
        self.site = site
        self.planner = site.planner
        self.lock = threading.RLock()
        self.speedup = speedup
        self.seed = seed
        self.localization = localization
        self.uwb_bias_m = uwb_bias_m
        scenario = building.scenario
        if beacon_heights_m is None and scenario is not None:
            beacon_heights_m = scenario.beacon_heights_m
        self.beacon_heights_m = dict(beacon_heights_m or {})
        self.heard: dict[str, dict] = {}  # beacon id → how often and how far, last
        self.survey: BeaconSurvey | None = None
        rooms = [s for s in building.spaces if s.storey is not None]
        if not rooms:
            raise BimnavError(f"{building.name} has no rooms (IfcSpace) on any storey: nothing to navigate")
        if start_room is None:  # the scenario's; else the first room of the lowest storey
            lowest = min(rooms, key=lambda s: building.storey(s.storey).elevation_m)
            start_room = scenario.start_room if scenario is not None and scenario.start_room else lowest.id
        self._place(building.space(start_room))
        self.trail: deque[tuple[float, float]] = deque(maxlen=4000)
        self.study_log = StudyLog()
        self.study: dict | None = None
        self.task = scenario.study if scenario is not None else None
        self.loop_rate_hz = 0.0
        self._thread: threading.Thread | None = None
        self._running = False
        self.version = 0  # bumped whenever the plan or the site changes, so viewers refetch
        site.subscribe(lambda change: self.bump())

    def _place(self, start_space) -> None:
        """The robot, the grid and the twin for the storey of ``start_space``; the robot in that room."""
        self.start_space = start_space
        self.storey = start_space.storey
        if getattr(self, "twin", None) is not None:
            self.twin.runtime.close()
        self.twin = digital_twin(self.site, start_space, seed=self.seed, clock_offset_s=time.time(),
                                 localization=self.localization)
        self.runtime, self.grid, self.simulator = self.twin.runtime, self.twin.grid, self.twin.simulator

    def switch_storey(self, storey: str) -> None:
        """Move the operator (and the simulated robot) to another storey: the robot starts in its
        first room. The robot does not take stairs; a real one would be carried."""
        with self.lock:
            target = self.building.storey(storey)
            rooms = [s for s in self.building.spaces_on(target.id)]
            if not rooms:
                raise BimnavError(f"storey {target.name} has no rooms to navigate")
            self.runtime.stop()
            self._place(rooms[0])
            self.trail.clear()
            self.heard.clear()
            self.survey = None
            self.bump()

    # -- study mode -----------------------------------------------------------------------------------
    def study_start(self, participant: str, mode: str) -> dict:
        if self.task is None:
            raise BimnavError("this building's scenario has no study task (the demo building has one)")
        with self.lock:
            self.site.set_hazard(self.task.avoid)
            self.runtime.coverage.seen[:] = False
            score = self.twin.score
            self.study = {"participant": participant, "mode": mode, "t0": self.simulator.time_s,
                          "crossings0": score.hazard_crossings, "visited0": len(score.rooms_visited)}
            self.bump()
            return {"task": self.task.describe(), "participant": participant, "mode": mode}

    def study_click(self, name: str) -> None:
        with self.lock:
            if self.study is not None:
                self.study_log.click(self.study["participant"], self.study["mode"],
                                     self.simulator.time_s - self.study["t0"], name)

    def study_finish(self) -> dict:
        with self.lock:
            if self.study is None:
                raise BimnavError("no study task is running")
            run, self.study = self.study, None
            elapsed = self.simulator.time_s - run["t0"]
            score = self.twin.score
            visited = set(score.rooms_visited[run["visited0"]:])
            results = {
                "completion_time_s": round(elapsed, 2),
                "explored_area_m2": round(self.runtime.coverage.explored_m2, 1),
                "hazard_crossings": score.hazard_crossings - run["crossings0"],
                "rooms_visited": sum(1 for room in self.task.visit if room in visited),
            }
            for name, value in results.items():
                self.study_log.result(run["participant"], run["mode"], elapsed, name, value)
            self.bump()
            return results | {"participant": run["participant"], "mode": run["mode"]}

    # -- the control loop ---------------------------------------------------------------------------
    def start(self) -> None:
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="bimnav-control", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)

    def _loop(self) -> None:
        dt = self.runtime.dt_s
        next_tick = time.perf_counter()
        ticks, window_start = 0, time.perf_counter()
        while self._running:
            with self.lock:
                self.runtime.tick()  # when no mission moves, it keeps sensing and commands nothing
                self._listen()
                self.simulator.advance(dt)
                pose = self.runtime.poses.pose()  # the trail the robot believes it drove, as a real one shows
                if not self.trail or math.dist(self.trail[-1], pose.xy) > 0.05:
                    self.trail.append(pose.xy)
            ticks += 1
            now = time.perf_counter()
            if now - window_start >= 1.0:
                self.loop_rate_hz = ticks / (now - window_start)
                ticks, window_start = 0, now
            next_tick += dt / self.speedup
            delay = next_tick - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.perf_counter()

    # -- UWB beacons -----------------------------------------------------------------------------------
    def _listen(self) -> None:
        """The ranges since the last tick: who was heard, and the survey's share of them."""
        ranges = self.simulator.uwb_ranges()
        for r in ranges:
            heard = self.heard.setdefault(r.beacon_id, {"id": r.beacon_id, "ranges": 0})
            heard.update(ranges=heard["ranges"] + 1, last_range_m=round(r.range_m, 3), last_heard_s=round(r.time_s, 2))
        survey = self.survey
        if survey is not None and survey.phase in ("listening", "surveying"):
            survey.step(ranges)
            if survey.phase in ("done", "failed"):
                self.bump()  # a new asset on the map, or a reason to show

    def locate(self, beacon_id: str, *, room: str | None = None, height_m: float | None = None) -> None:
        """Survey one heard beacon: listen while the robot drives (to ``room``, when given and the
        robot stands still), loop round the beacon's rough position, and record it as an asset."""
        with self.lock:
            if beacon_id not in self.heard:
                heard = ", ".join(sorted(self.heard)) or "none yet"
                raise BimnavError(f"beacon {beacon_id!r} has not been heard (heard: {heard})")
            height = self.beacon_heights_m.get(beacon_id) if height_m is None else height_m
            if height is None:
                raise BimnavError(f"the mounting height of beacon {beacon_id!r} is not known: give height_m")
            space = self.building.space(room) if room is not None else None
            self.survey = BeaconSurvey(self.runtime, beacon_id, anchor_z=height, bias_m=self.uwb_bias_m, room=space)
            if space is not None and self.runtime.state not in (MissionState.MOVING, MissionState.PAUSED):
                self.runtime.move(space.id, mode="semantic")
            self.bump()

    def beacons(self) -> dict:
        with self.lock:
            rooms = {s.id: s.label for s in self.building.spaces}
            assets = {a["id"]: a | {"room": rooms.get(a["space"])} for a in self.site.assets()}
            on_storey = {s.id for s in self.building.spaces if s.storey == self.storey}
            return {
                "beacons": [b | {"height_m": self.beacon_heights_m.get(b["id"]), "asset": assets.get(b["id"])}
                            for b in sorted(self.heard.values(), key=lambda b: b["id"])],
                "assets": [a for a in assets.values() if a["space"] in on_storey],
                "survey": self._survey_state(), "uwb_bias_m": self.uwb_bias_m,
            }

    def _survey_state(self) -> dict | None:
        survey = self.survey
        if survey is None:
            return None
        out = {"beacon": survey.beacon_id, "phase": survey.phase, "reason": survey.reason,
               "ranges": len(survey.samples)}
        if survey.result is not None:
            r = survey.result
            out |= {"x": round(r.x_m, 3), "y": round(r.y_m, 3), "std_x": round(r.std_x_m, 3),
                    "std_y": round(r.std_y_m, 3), "windows": r.detections}
        return out

    # -- what viewers see -------------------------------------------------------------------------
    def state(self) -> dict:
        with self.lock:
            pose = self.runtime.poses.pose()
            route = self.runtime.route
            return {
                "time_s": round(self.simulator.time_s, 3),
                "robot": {"x": round(pose.x_m, 3), "y": round(pose.y_m, 3), "yaw": round(pose.yaw_rad, 4),
                          "speed": round(self.simulator.speed_mps, 3)},
                "localization": self._localization(pose),
                "mission": self.runtime.progress() | {"mode": self.runtime.mode.value},
                "route": route.to_dict() if route is not None else None,
                "survey": self._survey_state(),
                "version": self.version,
                "loop_rate_hz": round(self.loop_rate_hz, 1),
            }

    def _localization(self, estimate) -> dict:
        """What the robot steers on, how it is doing, and (the robot being simulated) its true pose."""
        poses, truth = self.runtime.poses, self.simulator.true_pose()
        out = {"source": self.localization,
               "truth": {"x": round(truth.x_m, 3), "y": round(truth.y_m, 3), "yaw": round(truth.yaw_rad, 4)},
               "error_m": round(math.dist(truth.xy, estimate.xy), 3)}
        if isinstance(poses, LocalizedPose):
            out |= {"dead_reckoning": poses.dead_reckoning, "lost": poses.lost, "kidnaps": poses.kidnaps,
                    "jumps_rejected": poses.rejected}
        return out

    def set_pose(self, x: float, y: float, yaw: float | None) -> None:
        """The operator says where the robot is (``yaw`` None: keep the estimate's heading)."""
        with self.lock:
            poses = self._estimator()
            cell = self.grid.frame.to_cell(x, y)
            if not self.grid.frame.contains(cell) or self.grid.occupied[cell] or self.grid.unknown[cell]:
                raise BimnavError(f"({x:.2f}, {y:.2f}) is not on the free floor of this storey: the robot cannot stand there")
            heading = poses.pose().yaw_rad if yaw is None else yaw
            poses.set_pose(Pose2D(x, y, heading))
            self.bump()

    def relocalize(self) -> None:
        with self.lock:
            self._estimator().relocalize()
            self.bump()

    def _estimator(self) -> LocalizedPose:
        if not isinstance(self.runtime.poses, LocalizedPose):
            raise BimnavError("the robot steers on the simulator's truth (--localization truth): there is no "
                              "estimate to set")
        return self.runtime.poses

    def path(self) -> list[list[float]]:
        with self.lock:
            path = self.runtime.path
            return [] if path is None else [[round(x, 3), round(y, 3)] for x, y in path.points[::4]]

    def bump(self) -> None:
        self.version += 1
