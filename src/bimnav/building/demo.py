"""The demo building, as plain data: the floor the IFC author in :mod:`bimnav.ifc.demo` writes.

It mirrors the test floor of Gomes Braga et al. 2025: a west corridor ``CORRIDOR OUEST`` and an
east open area ``CORRIDOR EST`` joined by three routes (the north corridor, the central hall,
and the south corridor along a glass curtain wall), a dozen rooms with doors of several swing
and operation types, walls of concrete, gypsum and glass, a hall that can be flagged as a
construction zone, and a test room with boxes and four UWB beacons on equipment.

Plan (metres; wall centre lines; north is +y)::

    y=24 +----+--------------------------------------+------------+
         |    |  CORRIDOR NORD                        |            |
    y=21 |    +--D07--+--D08--+---D09--+---D10--------+            |
         |    | B201  | B202  | B203   | B204         |  CORRIDOR  |
         |    |       |       |        |              |    EST     |
    y=13 | C  +-------+--D15--+--------+--------------+ (open area)|
         | O  D02   HALL CENTRAL                     D05            |
    y=8  | R  +----------+---------+=====glass==D14===+            |
         | . |SALLE D'ESSAI| LOCAL | SALLE DE REUNION |            |
    y=3  |    +----D11-----+--D12--+-------D13--------+            |
         |    D03  CORRIDOR SUD (glass curtain wall south)  D06      |
    y=0  +----+~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~+------------+
        x=0   4           14      20                  30           42
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from bimnav.building.scenario import Beacon, Box, Scenario, StudyTask, Walker

BUILDING_NAME = "Pavillon B (bimnav demo)"
STOREY_NAME = "RDC"
STOREY_HEIGHT_M = 3.0
WALL_HEIGHT_M = 3.0
EXTERIOR_THICKNESS_M = 0.3
PARTITION_THICKNESS_M = 0.15


@dataclass(frozen=True)
class DemoRoom:
    number: str  # IFC Name
    name: str  # IFC LongName
    x0: float
    y0: float
    x1: float
    y1: float


@dataclass(frozen=True)
class DemoWall:
    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    thickness_m: float
    material: str  # key of MATERIALS


@dataclass(frozen=True)
class DemoDoor:
    name: str
    wall: str  # DemoWall.name that hosts it
    centre: tuple[float, float]
    width_m: float
    swing_room: str | None  # number of the room the panel swings into (None: sliding)
    operation: str
    operation_on_type: bool  # IFC4 allows both: exercise the door and its IfcDoorType
    rooms: tuple[str, str]
    one_way: bool = False
    height_m: float = 2.1


# Materials: name -> (layers). A single-layer set is written as one IfcMaterial layer.
MATERIALS: dict[str, tuple[str, ...]] = {
    "concrete": ("Concrete",),
    "gypsum": ("Gypsum board", "Steel stud", "Gypsum board"),
    "glass": ("Verre trempé",),  # tempered glass, named in French as on the paper's site
}

ROOMS: tuple[DemoRoom, ...] = (
    DemoRoom("B-100", "CORRIDOR OUEST", 0, 0, 4, 24),
    DemoRoom("B-101", "CORRIDOR EST", 30, 0, 42, 24),
    DemoRoom("B-102", "CORRIDOR NORD", 4, 21, 30, 24),
    DemoRoom("B-103", "CORRIDOR SUD", 4, 0, 30, 3),
    DemoRoom("B-104", "HALL CENTRAL", 4, 8, 30, 13),
    DemoRoom("B-201", "BUREAU 201", 4, 13, 11, 21),
    DemoRoom("B-202", "BUREAU 202", 11, 13, 18, 21),
    DemoRoom("B-203", "BUREAU 203", 18, 13, 24, 21),
    DemoRoom("B-204", "BUREAU 204", 24, 13, 30, 21),
    DemoRoom("B-105", "SALLE D'ESSAI", 4, 3, 14, 8),
    DemoRoom("B-106", "LOCAL TECHNIQUE", 14, 3, 20, 8),
    DemoRoom("B-107", "SALLE DE REUNION", 20, 3, 30, 8),
)

_E, _P = EXTERIOR_THICKNESS_M, PARTITION_THICKNESS_M
WALLS: tuple[DemoWall, ...] = (
    # The envelope (the south side between x=4 and x=30 is the curtain wall).
    DemoWall("W-EXT-W", (0, 0), (0, 24), _E, "concrete"),
    DemoWall("W-EXT-N", (0, 24), (42, 24), _E, "concrete"),
    DemoWall("W-EXT-E", (42, 24), (42, 0), _E, "concrete"),
    DemoWall("W-EXT-S1", (42, 0), (30, 0), _E, "concrete"),
    DemoWall("W-EXT-S2", (4, 0), (0, 0), _E, "concrete"),
    # Corridor walls, concrete (structural core).
    DemoWall("W-OUEST", (4, 0), (4, 24), _E, "concrete"),
    DemoWall("W-EST", (30, 0), (30, 24), _E, "concrete"),
    DemoWall("W-NORD", (4, 21), (30, 21), _P, "gypsum"),
    DemoWall("W-SUD", (4, 3), (30, 3), _P, "gypsum"),
    DemoWall("W-HALL-N", (4, 13), (30, 13), _P, "gypsum"),
    DemoWall("W-HALL-S", (4, 8), (20, 8), _P, "gypsum"),
    DemoWall("W-HALL-S-GLASS", (20, 8), (30, 8), _P, "glass"),
    # Partitions between rooms.
    DemoWall("W-B201-B202", (11, 13), (11, 21), _P, "gypsum"),
    DemoWall("W-B202-B203", (18, 13), (18, 21), _P, "gypsum"),
    DemoWall("W-B203-B204", (24, 13), (24, 21), _P, "gypsum"),
    DemoWall("W-ESSAI-LOCAL", (14, 3), (14, 8), _P, "gypsum"),
    DemoWall("W-LOCAL-REUNION", (20, 3), (20, 8), _P, "gypsum"),
)

# The curtain wall along CORRIDOR SUD: glass panels between aluminium mullions.
CURTAIN_WALL_X = (4.0, 30.0)
CURTAIN_WALL_Y = 0.0
CURTAIN_PANEL_WIDTH_M = 1.3
CURTAIN_PANEL_THICKNESS_M = 0.03
CURTAIN_MULLION_SIZE_M = (0.06, 0.15)
CURTAIN_PANEL_MATERIAL = "Glass"
CURTAIN_MULLION_MATERIAL = "Aluminium"

DOORS: tuple[DemoDoor, ...] = (
    DemoDoor("D01", "W-OUEST", (4, 22.5), 1.0, "B-102", "SINGLE_SWING_LEFT", False, ("B-100", "B-102")),
    DemoDoor("D02", "W-OUEST", (4, 10.5), 1.8, "B-104", "DOUBLE_DOOR_SINGLE_SWING", True, ("B-100", "B-104")),
    DemoDoor("D03", "W-OUEST", (4, 1.5), 1.0, "B-100", "SINGLE_SWING_RIGHT", False, ("B-100", "B-103")),
    DemoDoor("D04", "W-EST", (30, 22.5), 1.0, "B-101", "SINGLE_SWING_RIGHT", True, ("B-102", "B-101")),
    DemoDoor("D05", "W-EST", (30, 10.5), 1.8, "B-101", "DOUBLE_DOOR_SINGLE_SWING", False, ("B-104", "B-101")),
    DemoDoor("D06", "W-EST", (30, 1.5), 1.2, None, "SLIDING_TO_LEFT", True, ("B-103", "B-101")),
    DemoDoor("D07", "W-NORD", (7.5, 21), 0.9, "B-201", "SINGLE_SWING_LEFT", False, ("B-102", "B-201")),
    DemoDoor("D08", "W-NORD", (14.5, 21), 0.9, "B-202", "SINGLE_SWING_RIGHT", True, ("B-102", "B-202")),
    DemoDoor("D09", "W-NORD", (21.0, 21), 0.9, "B-102", "SINGLE_SWING_LEFT", False, ("B-102", "B-203")),
    DemoDoor("D10", "W-NORD", (27.0, 21), 0.9, "B-204", "SINGLE_SWING_RIGHT", True, ("B-102", "B-204")),
    DemoDoor("D11", "W-SUD", (9.0, 3), 1.2, "B-105", "SINGLE_SWING_LEFT", False, ("B-103", "B-105")),
    DemoDoor("D12", "W-SUD", (17.0, 3), 0.6, "B-106", "SINGLE_SWING_RIGHT", True, ("B-103", "B-106")),
    DemoDoor("D13", "W-SUD", (25.0, 3), 0.9, "B-107", "SINGLE_SWING_LEFT", False, ("B-103", "B-107")),
    DemoDoor("D14", "W-HALL-S-GLASS", (25.0, 8), 1.0, "B-104", "DOUBLE_SWING_LEFT", True, ("B-107", "B-104")),
    # A fire-exit style door: it only opens from BUREAU 202 into the hall.
    DemoDoor("D15", "W-HALL-N", (14.5, 13), 0.9, "B-104", "SINGLE_SWING_LEFT", False, ("B-202", "B-104"),
             one_way=True),
)

COLUMNS: tuple[tuple[float, float], ...] = ((34.0, 8.0), (34.0, 16.0), (38.0, 8.0), (38.0, 16.0))
COLUMN_SIZE_M = 0.4

STAIR_FOOTPRINT = (39.0, 20.5, 41.7, 23.7)  # x0, y0, x1, y1 in CORRIDOR EST's north-east corner

# The upper floor (``bimnav demo-building --upper-floor``): over CORRIDOR EST, a landing and an office,
# joined to the ground floor by a lift and a ramp (and the stair above, which a wheeled robot does not take).
UPPER_STOREY_NAME = "R+1"
UPPER_ELEVATION_M = STOREY_HEIGHT_M
UPPER_ROOMS: tuple[DemoRoom, ...] = (
    DemoRoom("B-301", "PALIER R+1", 30, 0, 42, 12),
    DemoRoom("B-302", "BUREAU 301", 30, 12, 42, 24),
)
UPPER_WALLS: tuple[DemoWall, ...] = (
    DemoWall("W1-EXT-W", (30, 0), (30, 24), _E, "concrete"),
    DemoWall("W1-EXT-N", (30, 24), (42, 24), _E, "concrete"),
    DemoWall("W1-EXT-E", (42, 24), (42, 0), _E, "concrete"),
    DemoWall("W1-EXT-S", (42, 0), (30, 0), _E, "concrete"),
    DemoWall("W1-PALIER", (30, 12), (42, 12), _P, "gypsum"),
)
UPPER_DOORS: tuple[DemoDoor, ...] = (
    DemoDoor("D31", "W1-PALIER", (36.0, 12), 1.2, "B-302", "SINGLE_SWING_LEFT", False, ("B-301", "B-302")),
)
LIFT_FOOTPRINT = (32.2, 9.4, 33.8, 11.0)  # in CORRIDOR EST beside D05, under PALIER R+1: its shaft
RAMP_FOOTPRINT = (31.0, 18.2, 38.0, 19.8)  # along CORRIDOR EST's north part, rising east to BUREAU 301

WINDOWS: tuple[tuple[str, float, float], ...] = (  # (host wall, centre along y on the east facade, width)
    ("W-EXT-E", 5.0, 2.0),
    ("W-EXT-E", 12.0, 2.0),
    ("W-EXT-E", 19.0, 2.0),
)

# Construction-zone candidate: on the shortest way from CORRIDOR OUEST to CORRIDOR EST.
HAZARD_CANDIDATE = "HALL CENTRAL"
TEST_ROOM = "SALLE D'ESSAI"

BOXES: tuple[Box, ...] = (
    Box("BOX-HIGH", (7.0, 5.5), (1.0, 0.8), 1.65),
    Box("BOX-LOW", (11.0, 6.0), (0.8, 0.6), 0.70),
)

BEACONS: tuple[Beacon, ...] = (
    Beacon("A1", (5.0, 4.0, 0.5)),
    Beacon("A2", (13.2, 4.2, 1.0)),
    Beacon("A3", (12.6, 7.4, 1.5)),
    Beacon("A4", (6.0, 7.3, 0.5)),
)

WALKER = Walker((39.0, 3.0), (39.0, 18.0), speed_mps=0.8)  # pacing the east side of CORRIDOR EST

STUDY_TASK = StudyTask(visit=("BUREAU 201", "SALLE DE REUNION", "BUREAU 204", "SALLE D'ESSAI"),
                       avoid=HAZARD_CANDIDATE, start="CORRIDOR OUEST")

SCENARIO = Scenario(
    name="bimnav demo",
    start_room="CORRIDOR OUEST",
    test_room=TEST_ROOM,
    study=STUDY_TASK,
    boxes=BOXES,
    walkers=(WALKER,),
    beacons=BEACONS,
)

# The as-built variant (``bimnav demo-building --as-built``): the floor as it was built, unlike its model.
# The elements keep their names, and so their GlobalIds, in both files.
AS_BUILT_NOT_BUILT = "W-B202-B203"  # the partition between BUREAU 202 and BUREAU 203 was never put up
AS_BUILT_EXTRA_WALLS: tuple[DemoWall, ...] = (
    # a partition across HALL CENTRAL, on the shortest way from CORRIDOR OUEST to CORRIDOR EST
    DemoWall("W-HALL-EXTRA", (22.0, 8.0), (22.0, 13.0), _P, "gypsum"),
)
AS_BUILT_BLOCKED_DOOR = "D04"  # CORRIDOR NORD to CORRIDOR EST: pallets stacked against it on the east side
AS_BUILT_BOXES: tuple[Box, ...] = (
    Box("PALLETS-D04", (31.0, 22.5), (1.2, 1.2), 1.2),
    Box("PALLETS-SUD", (17.0, 2.2), (1.2, 1.0), 1.0),  # in CORRIDOR SUD, leaving 1.3 m to pass
)
AS_BUILT_WALLS: tuple[DemoWall, ...] = tuple(w for w in WALLS if w.name != AS_BUILT_NOT_BUILT) + AS_BUILT_EXTRA_WALLS
AS_BUILT_SCENARIO = replace(SCENARIO, name="bimnav demo (as built)", boxes=BOXES + AS_BUILT_BOXES)

# The series of site states (``bimnav demo-building --as-built-series``): what comes and goes on the floor
# from one survey to the next. The wall not built is put up, the partition across the hall is built, pallets
# are stacked against D04 and later cleared, and two pallet stacks are moved between these spots (each
# leaves a corridor or the hall wide enough to pass).
SERIES_PALLET_SIZE_M = (1.2, 1.0)
SERIES_PALLET_HEIGHT_M = 1.2
SERIES_PALLET_SPOTS: tuple[tuple[float, float], ...] = (
    (21.0, 2.2),  # CORRIDOR SUD, between D12 and D13
    (1.0, 6.0),  # CORRIDOR OUEST, against its west wall
    (1.0, 17.0),  # CORRIDOR OUEST, further north
    (35.0, 4.0),  # CORRIDOR EST, south
    (35.0, 19.0),  # CORRIDOR EST, north
    (9.0, 12.2),  # HALL CENTRAL, against its north wall
)
SERIES_STACKS = ("PALLETS-1", "PALLETS-2")


def room(number: str) -> DemoRoom:
    return next(r for r in ROOMS + UPPER_ROOMS if r.number == number)


def wall(name: str) -> DemoWall:
    return next(w for w in WALLS + UPPER_WALLS if w.name == name)
