"""The site: the one way to change the conditions on site, and everything that follows them.

A hazard flagged, a door closed, the weights moved, a room scanned, an asset found, a deviation from
the model found (a door found blocked is closed to the planner, as one closed by hand): each is one
method of :class:`Site`, which writes it to the site store (SQLite, so it survives a crash),
re-prices the room planner, updates the zone layers of every grid it has handed out, bumps its
version and tells its subscribers. The API, the CLI, the simulator runs, the exports and the
experiments all change the site through it, so none of them can forget one of those steps.

A fleet of robots of different profiles plans on one site: :meth:`Site.for_robot` gives the site as
another robot plans it (its own room planner and grids, for the doors it fits through and what it
climbs), sharing the store, the version and the subscribers; a change made through any of them is made
on every one.
"""

from __future__ import annotations

import copy
import weakref
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from shapely import wkt

from bimnav.building import Building, Door, Space, VerticalConnection
from bimnav.building.kept import kept
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import WeightError
from bimnav.grid import OccupancyGrid, build_occupancy_grid, rasterize
from bimnav.grid.frame import RESOLUTION_M
from bimnav.navigation.deviation_record import DOOR_KINDS, Deviation
from bimnav.navigation.element_state import NOT_OBSERVED
from bimnav.navigation.site_store import SiteStore
from bimnav.semantic import RoomPlanner, SiteConditions, WeightProfile, build_semantic_map


@dataclass(frozen=True)
class SiteChange:
    """What changed: ``kind`` is ``hazard``, ``door`` (a door, or a stair, ramp or lift out of service),
    ``handover``, ``weights``, ``scan``, ``asset``, ``element`` (a newly seen element, found or cleared) or
    ``deviation`` (an as-built deviation, found or cleared) or ``survey`` (a survey run recorded); ``ref``
    the room, door, connection, asset, element or deviation id, or the run's number (None for the weights
    and hand-overs)."""

    kind: str
    ref: str | None
    version: int


class _Family:
    """The sites of one site state, one per robot profile: what they share besides the store."""

    def __init__(self) -> None:
        self.members: list[Site] = []
        self.version = 0
        self.subscribers: list[Callable[[SiteChange], None]] = []


class Site:
    """One building's site conditions: the store, the planner's live weights, the grids' zone layers.

    >>> from bimnav.building import Building
    >>> site = Site(Building("empty", "IFC4", "", (), (), (), ()))
    >>> site.version, sorted(site.conditions.hazards)
    (0, [])
    """

    def __init__(self, building: Building, *, store: SiteStore | None = None, robot: RobotSpec = JACKAL,
                 _family: _Family | None = None):
        self.building = building
        self.robot = robot
        self.store = store if store is not None else SiteStore()
        self._family = _family or _Family()
        first = self._family.members[0] if self._family.members else None
        # a robot of another profile plans with the conditions and weights of the site it joins
        smap = kept("semantic map", building, robot, lambda: build_semantic_map(building, robot=robot))
        self.planner = RoomPlanner(smap,
                                   profile=first.profile if first else self.store.profile(),
                                   conditions=copy.deepcopy(first.conditions) if first else self.store.conditions())
        self._grids: list[weakref.ref[OccupancyGrid]] = []  # the site does not keep a storey's grid alive
        # the cells each newly seen element blocks on each live grid, to free them when it is cleared
        self._element_cells: dict[str, list[tuple[weakref.ref[OccupancyGrid], np.ndarray]]] = {}
        self._family.members.append(self)

    def for_robot(self, robot: RobotSpec) -> Site:
        """This site as ``robot`` plans it: itself for its own robot, else the site of that profile on the
        same store (made at the first call), whose planner and grids every later change reaches too.

        >>> from bimnav.building import Building
        >>> from bimnav.building.robot_spec import LEGGED
        >>> site = Site(Building("empty", "IFC4", "", (), (), (), ()))
        >>> legged = site.for_robot(LEGGED)
        >>> (legged.robot.name, legged.store is site.store, site.for_robot(LEGGED) is legged)
        ('legged', True, True)
        """
        for member in self._family.members:
            if member.robot == robot:
                return member
        return Site(self.building, store=self.store, robot=robot, _family=self._family)

    @property
    def version(self) -> int:
        return self._family.version

    @property
    def conditions(self) -> SiteConditions:
        return self.planner.conditions

    @property
    def profile(self) -> WeightProfile:
        return self.planner.profile

    def close(self) -> None:
        self.store.close()

    # -- what follows the site ----------------------------------------------------------------------
    def grid(self, storey: str | None = None, *, resolution_m: float = RESOLUTION_M) -> OccupancyGrid:
        """A new occupancy grid of ``storey`` (default: the one with most rooms) for the site's robot,
        with today's construction zones and closed doors; it stays in step with later changes. A door
        the robot does not fit through (narrower than it and its margins, revolving) is closed on it, as
        the room planner leaves it out: basic mode's A* does not squeeze through either."""
        conditions = self.conditions
        grid = build_occupancy_grid(self.building, storey, resolution_m=resolution_m,
                                    band_m=self.robot.obstacle_band_m, hazards=sorted(conditions.hazards),
                                    closed_doors=sorted(set(conditions.closed_doors) | set(self.planner.map.impassable)))
        self._grids = [ref for ref in self._grids if ref() is not None] + [weakref.ref(grid)]
        for element in self.store.new_elements():
            self._block_element(grid, element["id"], element["storey"], element["footprint_wkt"])
        return grid

    def _live_grids(self) -> Iterator[OccupancyGrid]:
        return (grid for grid in (ref() for ref in self._grids) if grid is not None)

    def subscribe(self, listener: Callable[[SiteChange], None]) -> Callable[[], None]:
        """Call ``listener`` after every change; returns the function that unsubscribes it."""
        subscribers = self._family.subscribers
        subscribers.append(listener)
        return lambda: subscribers.remove(listener) if listener in subscribers else None

    def _sites(self) -> list[Site]:
        """Every robot profile's site of this site state (this one among them)."""
        return list(self._family.members)

    # -- changes ------------------------------------------------------------------------------------
    def set_hazard(self, room: str, flagged: bool = True) -> Space:
        """Flag (or clear) a room, by GlobalId, Name or LongName, as a construction zone."""
        space = self.building.space(room)
        self.store.set_hazard(space.id, flagged)
        for site in self._sites():
            site.planner.set_hazard(space.id, flagged)
            for grid in site._live_grids():
                grid.set_keepout([s.footprint for s in self.building.spaces
                                  if s.storey == grid.storey and s.id in site.conditions.hazards])
        self._changed("hazard", space.id)
        return space

    def set_door_closed(self, door: str, closed: bool = True) -> Door:
        """Close (or open) a door, by GlobalId or Name."""
        found = self.building.door(door)
        self.store.set_door_closed(found.id, closed)
        for site in self._sites():
            site.planner.set_door_closed(found.id, closed)
            for grid in site._live_grids():
                if found.id in grid.door_cells:
                    grid.set_door_closed(found.id, closed or found.id in site.planner.map.impassable)
        self._changed("door", found.id)
        return found

    def set_out_of_service(self, connection: str, out: bool = True) -> VerticalConnection:
        """Take a stair, ramp or lift (by GlobalId or Name) out of service (or put it back): no route takes
        it, not even by a hand-over."""
        found = self.building.connection(connection)
        for site in self._sites():
            site.planner.set_door_closed(found.id, out)
        self.store.set_door_closed(found.id, out)
        self._changed("door", found.id)
        return found

    def set_handover_allowed(self, allowed: bool = True) -> None:
        """Let an operator carry the robot over the stairs (ramps, lifts) it cannot climb, or not."""
        for site in self._sites():
            site.planner.set_handover_allowed(allowed)
        self._changed("handover", None)

    def set_profile(self, profile: WeightProfile) -> None:
        for site in self._sites():
            site.planner.set_profile(profile)
        self.store.set_profile(profile)
        self._changed("weights", None)

    def set_weights(self, weights: Mapping[str, float]) -> WeightProfile:
        """Set some of the planner's weights (term → value); the others keep theirs."""
        profile = self.profile
        for term, value in weights.items():
            try:
                profile = profile.with_weight(term, value)
            except KeyError as exc:
                raise WeightError(exc.args[0]) from None
            except ValueError as exc:
                raise WeightError(f"weight {term}: {exc}") from None
        self.set_profile(profile)
        return profile

    def mark_scanned(self, room: str, when_s: float) -> None:
        """The robot's lidar has covered the room (a GlobalId) at ``when_s``."""
        for site in self._sites():
            site.planner.mark_scanned(room, when_s)
        self.store.mark_scanned(room, when_s)
        self._changed("scan", room)

    def record_asset(self, asset_id: str, x_m: float, y_m: float, z_m: float, *, std_x_m: float = 0.0,
                     std_y_m: float = 0.0, space_id: str | None = None, detections: int = 1,
                     when_s: float = 0.0) -> None:
        """An asset found (or found again, elsewhere) at a world point."""
        self.store.record_asset(asset_id, x_m, y_m, z_m, std_x_m=std_x_m, std_y_m=std_y_m, space_id=space_id,
                                detections=detections, when_s=when_s)
        self._changed("asset", asset_id)

    def assets(self) -> list[dict]:
        return self.store.assets()

    def record_new_element(self, element_id: str, footprint, *, storey: str | None, scans: int, poses: int,
                           points: int, first_s: float, last_s: float) -> None:
        """An element the robot saw that the BIM lacks (found, or grown): its footprint (a shapely
        polygon, world metres) is blocked on every grid of its storey from now on."""
        self.store.record_new_element(element_id, footprint.wkt, storey=storey, x_m=footprint.centroid.x,
                                      y_m=footprint.centroid.y, area_m2=footprint.area, scans=scans, poses=poses,
                                      points=points, first_s=first_s, last_s=last_s)
        for site in self._sites():
            site._unblock_element(element_id)
            for grid in site._live_grids():
                site._block_element(grid, element_id, storey, footprint.wkt)
        self._changed("element", element_id)

    def clear_new_element(self, element_id: str) -> None:
        """The robot saw the place of a newly seen element empty again: it is gone, and so is its block."""
        self.store.clear_new_element(element_id)
        for site in self._sites():
            site._unblock_element(element_id)
        self._changed("element", element_id)

    def new_elements(self) -> list[dict]:
        return self.store.new_elements()

    def new_element_id(self) -> str:
        """An id for an element just found that no element of the site had before (``new-N``, N rising), so
        that one found on a later run is never taken for another of an earlier one."""
        return f"new-{self.store.next_element_number()}"

    def record_deviation(self, deviation: Deviation) -> None:
        """An as-built deviation found (or its evidence grown). A door found closed or blocked is closed
        to the planner and on every grid, until the deviation is cleared."""
        self.store.record_deviation(deviation)
        if deviation.kind in DOOR_KINDS and deviation.element is not None:
            self._door_usable(deviation.element, False)
        self._changed("deviation", deviation.id)

    def clear_deviation(self, deviation_id: str) -> None:
        """The robot saw that a deviation is no more (the wall seen after all, the door's way clear)."""
        gone = next((d for d in self.store.deviations() if d.id == deviation_id), None)
        self.store.clear_deviation(deviation_id)
        if gone is not None and gone.kind in DOOR_KINDS and gone.element is not None:
            self._door_usable(gone.element, gone.element not in self.store.conditions().closed_doors)
        self._changed("deviation", deviation_id)

    def deviations(self) -> list[Deviation]:
        return self.store.deviations()

    def record_element_state(self, element_id: str, storey: str | None, state: str, evidence: dict,
                             observed_s: float) -> None:
        """What the lidar showed of one of the model's elements: ``built``, ``not_built`` or ``not_observed``
        (:mod:`bimnav.navigation.build_progress`). A verdict is not undone by a later look that shows nothing."""
        old = self.store.element_states().get(element_id) if state == NOT_OBSERVED else None
        if old is not None and old["state"] != NOT_OBSERVED:
            return
        self.store.record_element_state(element_id, storey, state, evidence, observed_s)

    def element_states(self) -> dict[str, dict]:
        """The states of the elements seen since the last survey run was recorded, by element id."""
        return self.store.element_states()

    def record_survey_run(self, started_s: float, finished_s: float, record: dict) -> int:
        """A survey run done (what it saw, how it went): its number in the site's history of runs. The record
        keeps, as ``element_states``, what the lidar showed of each element during the run (from ``started_s``:
        a resumed run's earlier part included)."""
        states = {e: s for e, s in self.store.element_states().items() if s["observed_s"] >= started_s}
        run = self.store.record_survey_run(started_s, finished_s, record | {"element_states": states})
        self._changed("survey", str(run))
        return run

    def survey_runs(self) -> list[dict]:
        return self.store.survey_runs()

    def _door_usable(self, door_id: str, usable: bool) -> None:
        for site in self._sites():
            site.planner.set_door_closed(door_id, not usable)
            for grid in site._live_grids():
                if door_id in grid.door_cells:
                    grid.set_door_closed(door_id, not usable or door_id in site.planner.map.impassable)

    def element_cells(self, grid: OccupancyGrid) -> np.ndarray:
        """The cells of ``grid`` that newly seen elements block (and the model does not)."""
        cells = np.zeros(grid.frame.shape, bool)
        for blocks in self._element_cells.values():
            for ref, blocked in blocks:
                if ref() is grid:
                    cells |= blocked
        return cells

    def _block_element(self, grid: OccupancyGrid, element_id: str, storey: str | None, footprint_wkt: str) -> None:
        if storey != grid.storey:
            return
        cells = rasterize(grid.frame, [wkt.loads(footprint_wkt)]) & ~grid.occupied
        grid.occupied |= cells
        self._element_cells.setdefault(element_id, []).append((weakref.ref(grid), cells))

    def _unblock_element(self, element_id: str) -> None:
        for ref, cells in self._element_cells.pop(element_id, []):
            grid = ref()
            if grid is not None:
                grid.occupied &= ~cells
                for door in grid.closed_doors:  # an element in a closed doorway does not open the door
                    grid.set_door_closed(door, True)

    def _changed(self, kind: str, ref: str | None) -> None:
        self._family.version += 1
        change = SiteChange(kind, ref, self.version)
        for listener in list(self._family.subscribers):
            listener(change)
