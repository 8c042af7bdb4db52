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
