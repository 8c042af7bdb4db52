"""Ready-made worlds: the demo building's site (boxes, beacons, a person walking)."""

from __future__ import annotations

from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.grid import OccupancyGrid
from bimnav.sim.world import Beacon, Box, SimWorld, Walker, build_world

DEMO_WALKER = Walker((39.0, 3.0), (39.0, 18.0), speed_mps=0.8)


def demo_world(building: Building, grid: OccupancyGrid, *, walker: bool = True) -> SimWorld:
    """The demo building with its test-room boxes (1.65 m and 0.70 m high), its four UWB beacons on
    equipment, and a person pacing the east side of CORRIDOR EST."""
    return build_world(
        building, grid,
        boxes=[Box(b.name, b.centre, b.size_m, b.height_m) for b in layout.BOXES],
        walkers=[DEMO_WALKER] if walker else [],
        beacons=[Beacon(b.id, b.position_m) for b in layout.BEACONS],
    )
