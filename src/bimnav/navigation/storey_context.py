"""What the runtime keeps of the storey it drives on, built by one factory for each storey it enters:
the grid and the pose source, the rooms, the route planners, the planning grid, the obstacle memory,
and the observers of the drive (coverage, newly seen elements, deviations, what stands of the model)."""

from __future__ import annotations

from dataclasses import dataclass

from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.navigation.build_progress import BuildProgress, is_watched
from bimnav.navigation.cascade import PlanningGrid
from bimnav.navigation.config import MissionConfig
from bimnav.navigation.coverage import Coverage
from bimnav.navigation.deviation_finder import DeviationConfig, DeviationFinder
from bimnav.navigation.element_finder import ElementFinder, ElementFinderConfig
from bimnav.navigation.observers import DriveObserver
from bimnav.navigation.obstacles import ObstacleMemory
from bimnav.navigation.robot_interface import PoseSource
from bimnav.navigation.route_planners import Mode, RoutePlanner, planners_for
from bimnav.navigation.site import Site


@dataclass
class StoreyContext:
    """One storey's parts. ``planning`` is made again when the site fills or frees the grid's cells;
    ``poses`` may be swapped for another pose source."""

    grid: OccupancyGrid
    poses: PoseSource
    rooms: RoomIndex
    planners: dict[Mode, RoutePlanner]
    coverage: Coverage
    obstacles: ObstacleMemory
    elements: ElementFinder | None  # with ``elements``: what the lidar keeps seeing where the BIM has free floor
    deviations: DeviationFinder | None  # with ``deviations``: where the lidar contradicts the model
    planning: PlanningGrid
    progress: BuildProgress | None = None  # with ``deviations``, for a model with a schedule: what stands of it

    @property
    def observers(self) -> list[DriveObserver]:
        """The storey's observers of the drive, in the order they are fed."""
        found: list[DriveObserver] = [self.coverage]
        return found + [f for f in (self.elements, self.deviations, self.progress) if f is not None]


class StoreyContextFactory:
    """Builds a :class:`StoreyContext` for each storey the runtime enters, from the ``site`` and the
    mission's ``config``; ``planners`` (None: the site's own, per storey), ``elements`` and
    ``deviations`` (None: not looked for) as the runtime was given them."""

    def __init__(self, site: Site, config: MissionConfig, *, planners: dict[Mode, RoutePlanner] | None = None,
                 elements: ElementFinderConfig | None = None, deviations: DeviationConfig | None = None):
        if deviations is not None and elements is None:
            elements = ElementFinderConfig()  # partitions and blocked doors are read from the newly seen elements
        self.site, self.config = site, config
        self.planners, self.elements, self.deviations = planners, elements, deviations

    def __call__(self, grid: OccupancyGrid, poses: PoseSource) -> StoreyContext:
        site, config = self.site, self.config
        rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == grid.storey])
        elements = None if self.elements is None else ElementFinder(site, grid, config=self.elements)
        return StoreyContext(
            grid, poses, rooms, self.planners or planners_for(site, rooms),
            Coverage(grid, rooms, site, scanned_share=config.room_scanned_share, range_m=config.coverage_range_m),
            ObstacleMemory(grid, margin_m=config.obstacle_margin_m, radius_m=site.robot.inscribed_radius_m),
            elements,
            None if self.deviations is None else DeviationFinder(site, grid, config=self.deviations, elements=elements),
            self.planning_grid(grid),
            BuildProgress(site, grid, config=self.deviations)
            if self.deviations is not None and is_watched(site.building) else None)

    def planning_grid(self, grid: OccupancyGrid) -> PlanningGrid:
        """``grid`` as the planners and recoveries see it: inflated by the robot's radius."""
        return PlanningGrid.from_grid(grid, radius_m=self.site.robot.inscribed_radius_m)


class OnStorey:
    """What a runtime reads of the storey it is on (its :class:`StoreyContext`, made anew on each storey)."""

    _storey: StoreyContext

    @property
    def grid(self) -> OccupancyGrid:
        return self._storey.grid

    @property
    def poses(self) -> PoseSource:
        return self._storey.poses

    @poses.setter
    def poses(self, poses: PoseSource) -> None:
        self._storey.poses = poses

    @property
    def rooms(self) -> RoomIndex:
        return self._storey.rooms

    @property
    def planning(self) -> PlanningGrid:
        return self._storey.planning

    @property
    def coverage(self) -> Coverage:
        return self._storey.coverage

    @property
    def obstacles(self) -> ObstacleMemory:
        return self._storey.obstacles

    @property
    def elements(self) -> ElementFinder | None:
        return self._storey.elements

    @property
    def deviations(self) -> DeviationFinder | None:
        return self._storey.deviations

    def room_at(self, x: float, y: float):
        return self.rooms.room_at(x, y)
