"""Small buildings made in code, for unit tests of the parts that need a building."""

from __future__ import annotations

from shapely.geometry import box

from bimnav.building import Building, Door, LinkSource, Space, Storey, Wall

STOREY = Storey("L0", "Ground", 0.0)


def _wall(id_: str, x0: float, y0: float, x1: float, y1: float, material: str = "Concrete") -> Wall:
    return Wall(id_, id_, STOREY.id, box(x0, y0, x1, y1), 0.0, 3.0, (material,), False)


def two_rooms(*, door_width_m: float = 0.9) -> Building:
    """West (0–4 m) and East (4–8 m), 4 m deep, joined by door D1 (``door_width_m`` wide) in the
    wall at x = 4; walls 0.2 m thick round both."""
    west = Space("W", "1", "West", STOREY.id, box(0.1, 0.1, 3.9, 3.9))
    east = Space("E", "2", "East", STOREY.id, box(4.1, 0.1, 7.9, 3.9))
    half = door_width_m / 2
    walls = (
        _wall("south", -0.1, -0.1, 8.1, 0.1), _wall("north", -0.1, 3.9, 8.1, 4.1),
        _wall("west", -0.1, -0.1, 0.1, 4.1), _wall("east", 7.9, -0.1, 8.1, 4.1),
        _wall("middle-s", 3.9, 0.1, 4.1, 2.0 - half), _wall("middle-n", 3.9, 2.0 + half, 4.1, 3.9),
    )
    door = Door("D1", "D1", STOREY.id, (4.0, 2.0), door_width_m, 2.1, (1.0, 0.0), "SINGLE_SWING_LEFT",
                ("W", "E"), LinkSource.SPACE_BOUNDARY, swing_space="E", host_wall="middle-s", wall_thickness_m=0.2,
                footprint=box(3.9, 2.0 - half, 4.1, 2.0 + half))
    return Building("two rooms", "IFC4", "-", (STOREY,), (west, east), (door,), walls)


UPPER = Storey("L1", "Upper", 3.0)


def two_floors(*, lift: bool = True) -> Building:
    """Two storeys 3 m apart, each a hall (0–6 m) and a stairwell (6.2–9 m) joined by a door at x = 6.1;
    a stair in the stairwells (2.8 m high, filed on the ground floor) and, with ``lift``, a lift in the
    halls' west corner whose shaft the upper hall is drawn over."""
    from bimnav.building import VerticalConnection
    from bimnav.building.connectors import land

    storeys = (STOREY, UPPER)
    spaces = tuple(
        Space(f"{kind}{n}", f"{kind}{n}", name, storey.id, footprint)
        for n, storey in enumerate(storeys)
        for kind, name, footprint in (("H", ("Hall", "Office")[n], box(0.1, 0.1, 6.0, 3.9)),
                                      ("S", f"Stair {n}", box(6.2, 0.1, 9.0, 3.9)))
    )
    doors = tuple(
        Door(f"D{n}", f"D{n}", storey.id, (6.1, 3.0), 0.9, 2.1, (1.0, 0.0), "SLIDING_TO_LEFT", (f"H{n}", f"S{n}"),
             LinkSource.SPACE_BOUNDARY, wall_thickness_m=0.2, footprint=box(6.0, 2.55, 6.2, 3.45))
        for n, storey in enumerate(storeys)
    )
    connections = [VerticalConnection("ST", "Stair A", "stair", STOREY.id, box(6.5, 0.2, 8.7, 2.2), z_range_m=(0.0, 2.8))]
    if lift:
        connections.append(VerticalConnection("LF", "Lift 1", "lift", STOREY.id, box(0.3, 0.3, 1.5, 1.5),
                                              z_range_m=(0.0, 2.4)))
    landed = tuple(land(c, storeys, spaces) for c in connections)
    return Building("two floors", "IFC4", "-", storeys, spaces, doors, (), vertical_connections=landed)


def lift_floors(*, stair_west: bool = False) -> Building:
    """Two storeys 3 m apart, each West (0–4 m), a hall (4–10 m) and East (10–14 m), 4 m deep, joined
    by doors 0.9 m wide (one robot wide) at x = 4 and x = 10; a lift in the hall's north side whose
    shaft the upper hall is drawn over; with ``stair_west``, a stair in West as well."""
    from bimnav.building import VerticalConnection
    from bimnav.building.connectors import land

    storeys = (STOREY, UPPER)
    spaces, doors = [], []
    for n, storey in enumerate(storeys):
        for key, name, x0, x1 in (("W", "West", 0.1, 3.9), ("H", "Hall", 4.1, 9.9), ("E", "East", 10.1, 13.9)):
            spaces.append(Space(f"{key}{n}", f"{key}{n}", f"{name} {n}", storey.id, box(x0, 0.1, x1, 3.9)))
        for key, x, rooms in (("DW", 4.0, ("W", "H")), ("DE", 10.0, ("H", "E"))):
            doors.append(Door(f"{key}{n}", f"{key}{n}", storey.id, (x, 2.0), 0.9, 2.1, (1.0, 0.0), "SLIDING_TO_LEFT",
                              (f"{rooms[0]}{n}", f"{rooms[1]}{n}"), LinkSource.SPACE_BOUNDARY, wall_thickness_m=0.2,
                              footprint=box(x - 0.1, 1.55, x + 0.1, 2.45)))
    connections = [VerticalConnection("LF", "Lift 1", "lift", "L0", box(6.4, 2.7, 7.6, 3.8), z_range_m=(0.0, 2.4))]
    if stair_west:
        connections.append(VerticalConnection("ST", "Stair A", "stair", "L0", box(0.4, 0.3, 3.0, 1.5),
                                              z_range_m=(0.0, 2.8)))
    return Building("lift floors", "IFC4", "-", storeys, tuple(spaces), tuple(doors), (),
                    vertical_connections=tuple(land(c, storeys, tuple(spaces)) for c in connections))
