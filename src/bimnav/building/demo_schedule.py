"""The demo building's 4-D schedule, as plain data: tasks by trade and zone over nine weeks, each building
elements of :mod:`bimnav.building.demo` named by their IFC class and key (the author in
:mod:`bimnav.ifc.demo_schedule` turns them into GlobalIds), and the site's own pace: which tasks run late.

========  =====================================  =========  ==========================================
weeks     task                                   trade      builds
========  =====================================  =========  ==========================================
1–2       GO.1 Gros oeuvre – enveloppe           structure  the exterior walls
2–3       GO.2 Gros oeuvre – noyau et poteaux    structure  the corridor walls W-OUEST, W-EST, columns
4–6       FA.1 Façade – mur-rideau sud           facade     the curtain wall's mullions and panels
4–4       FA.2 Façade – fenêtres est             facade     the east windows
4–5       CL.1 Cloisons – zone nord              partition  the offices' and the north corridor's walls
6–7       CL.2 Cloisons – zone sud               partition  the hall's south wall and the south rooms'
7–8       ME.1 Menuiseries – zone nord           doors      the doors in the north zone's walls
8–9       ME.2 Menuiseries – zone sud et noyau   doors      the others
========  =====================================  =========  ==========================================

Each trade is a summary task (GO, FA, CL, ME) over its zones'. On site, CL.2 runs a week late
(:data:`LATE_DAYS`): the truth of the series (:mod:`bimnav.ifc.demo_schedule`) builds its walls a week after
the plan, and the doors of the south zone wait for them.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta

from bimnav.building import demo as layout

START = datetime(2026, 3, 2, 9, 0)  # a Monday


@dataclass(frozen=True)
class DemoTask:
    ident: str
    name: str
    parent: str | None
    weeks: tuple[int, int] | None  # the first and last week it runs (1 = the week of START); None: its subtasks'
    elements: tuple[tuple[str, str], ...] = ()  # (IFC class, key) of what it builds, in the order it builds them

    @property
    def start(self) -> datetime | None:
        return None if self.weeks is None else START + timedelta(weeks=self.weeks[0] - 1)

    @property
    def finish(self) -> datetime | None:  # the Friday of its last week, at 17:00
        return None if self.weeks is None else START + timedelta(weeks=self.weeks[1] - 1, days=4, hours=8)


def _walls(*names: str) -> tuple[tuple[str, str], ...]:
    return tuple(("IfcWall", name) for name in names)


def _doors(walls: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
    hosts = {name for _, name in walls}
    return tuple(("IfcDoor", d.name) for d in layout.DOORS if d.wall in hosts)


_CURTAIN_COUNT = max(1, round((layout.CURTAIN_WALL_X[1] - layout.CURTAIN_WALL_X[0]) / layout.CURTAIN_PANEL_WIDTH_M))
_NORTH = _walls("W-NORD", "W-HALL-N", "W-B201-B202", "W-B202-B203", "W-B203-B204")
_SOUTH = _walls("W-SUD", "W-HALL-S", "W-HALL-S-GLASS", "W-ESSAI-LOCAL", "W-LOCAL-REUNION")
_CORE = _walls("W-OUEST", "W-EST")

TASKS: tuple[DemoTask, ...] = (
    DemoTask("GO", "Gros oeuvre", None, None),
    DemoTask("GO.1", "Gros oeuvre – enveloppe", "GO", (1, 2),
             _walls("W-EXT-W", "W-EXT-N", "W-EXT-E", "W-EXT-S1", "W-EXT-S2")),
    DemoTask("GO.2", "Gros oeuvre – noyau et poteaux", "GO", (2, 3),
             _CORE + tuple(("IfcColumn", f"C{i + 1}") for i in range(len(layout.COLUMNS)))),
    DemoTask("FA", "Façade", None, None),
    DemoTask("FA.1", "Façade – mur-rideau sud", "FA", (4, 6),
             tuple(part for i in range(_CURTAIN_COUNT + 1)
                   for part in (("IfcMember", f"CW-SUD-M{i:02d}"),
                                *((("IfcPlate", f"CW-SUD-P{i:02d}"),) if i < _CURTAIN_COUNT else ())))),
    DemoTask("FA.2", "Façade – fenêtres est", "FA", (4, 4),
             tuple(("IfcWindow", f"F{i + 1}") for i in range(len(layout.WINDOWS)))),
    DemoTask("CL", "Cloisons", None, None),
    DemoTask("CL.1", "Cloisons – zone nord", "CL", (4, 5), _NORTH),
    DemoTask("CL.2", "Cloisons – zone sud", "CL", (6, 7), _SOUTH),
    DemoTask("ME", "Menuiseries", None, None),
    DemoTask("ME.1", "Menuiseries – zone nord", "ME", (7, 8), _doors(_NORTH)),
    DemoTask("ME.2", "Menuiseries – zone sud et noyau", "ME", (8, 9), _doors(_SOUTH + _CORE)),
)

SCHEDULE_NAME = "Planning Pavillon B"
LATE_DAYS: dict[str, int] = {"CL.2": 7, "ME.2": 7}  # on site: the south partitions a week late, their doors after
WEEKS = 9  # the schedule's length: from week 10 on, everything is built
