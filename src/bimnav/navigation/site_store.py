"""The site state, in SQLite (WAL): scan times per room, hazards, closed doors, assets, weights,
the elements the robot saw that the BIM lacks, the as-built deviations, the survey runs (numbered 1, 2, …
in the order they were made, never rewritten), the survey plans (a survey saved by name, with its
schedule), and the operator's last mission (so that a restart can say that one was cut short).

A file of an older bimnav gains the tables it lacks when it is opened (``CREATE TABLE IF NOT EXISTS``).

Every change is committed when it is made, so what was written survives a crash of the process.
The planner reads its conditions and weight profile from here.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

from bimnav.errors import BimnavError
from bimnav.navigation.deviation_record import DOOR_KINDS, Deviation
from bimnav.semantic import DEFAULT_PROFILE, SiteConditions, WeightProfile

_SCHEMA = """
CREATE TABLE IF NOT EXISTS scans (space_id TEXT PRIMARY KEY, last_scanned_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS hazards (space_id TEXT PRIMARY KEY);
CREATE TABLE IF NOT EXISTS closed_doors (door_id TEXT PRIMARY KEY);
CREATE TABLE IF NOT EXISTS weights (term TEXT PRIMARY KEY, value REAL NOT NULL);
CREATE TABLE IF NOT EXISTS assets (
    asset_id TEXT PRIMARY KEY, x_m REAL, y_m REAL, z_m REAL, std_x_m REAL, std_y_m REAL,
    space_id TEXT, detections INTEGER, updated_s REAL
);
CREATE TABLE IF NOT EXISTS new_elements (
    element_id TEXT PRIMARY KEY, storey TEXT, footprint_wkt TEXT NOT NULL, x_m REAL, y_m REAL, area_m2 REAL,
    scans INTEGER, poses INTEGER, points INTEGER, first_s REAL, last_s REAL
);
CREATE TABLE IF NOT EXISTS counters (name TEXT PRIMARY KEY, last INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS deviations (
    deviation_id TEXT PRIMARY KEY, kind TEXT NOT NULL, storey TEXT, element_id TEXT, global_ids TEXT NOT NULL,
    footprint_wkt TEXT NOT NULL, x_m REAL, y_m REAL, confidence REAL, evidence TEXT NOT NULL, first_s REAL,
    last_s REAL, summary TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS element_states (
    element_id TEXT PRIMARY KEY, storey TEXT, state TEXT NOT NULL, evidence TEXT NOT NULL, observed_s REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS survey_runs (
    run INTEGER PRIMARY KEY AUTOINCREMENT, started_s REAL NOT NULL, finished_s REAL NOT NULL, record TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS survey_progress (
    id INTEGER PRIMARY KEY CHECK (id = 1), plan TEXT NOT NULL, started_s REAL NOT NULL, done TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS survey_plans (
    name TEXT PRIMARY KEY, selection TEXT NOT NULL, schedule TEXT, timezone TEXT NOT NULL, created_s REAL NOT NULL,
    last_started_s REAL, runs TEXT NOT NULL DEFAULT '[]'
);
CREATE TABLE IF NOT EXISTS mission (
    id INTEGER PRIMARY KEY CHECK (id = 1), goal TEXT NOT NULL, mode TEXT NOT NULL, state TEXT NOT NULL
);
"""


class SiteStore:
    """One site's state in one SQLite file (or ``:memory:``)."""

    def __init__(self, path: str | Path = ":memory:"):
        self.path = str(path)
        try:
            self._db = sqlite3.connect(self.path, isolation_level=None, check_same_thread=False)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_SCHEMA)
        except sqlite3.DatabaseError as exc:
            raise BimnavError(f"{self.path}: not a bimnav site state file ({exc})") from None

    def close(self) -> None:
        self._db.close()

    # -- writes (each one committed) ----------------------------------------------------------------
    def mark_scanned(self, space_id: str, when_s: float) -> None:
        self._db.execute("INSERT INTO scans VALUES (?, ?) ON CONFLICT(space_id) DO UPDATE SET "
                         "last_scanned_s = MAX(last_scanned_s, excluded.last_scanned_s)", (space_id, when_s))

    def set_hazard(self, space_id: str, flagged: bool = True) -> None:
        sql = "INSERT OR IGNORE INTO hazards VALUES (?)" if flagged else "DELETE FROM hazards WHERE space_id = ?"
        self._db.execute(sql, (space_id,))

    def set_door_closed(self, door_id: str, closed: bool = True) -> None:
        sql = "INSERT OR IGNORE INTO closed_doors VALUES (?)" if closed else "DELETE FROM closed_doors WHERE door_id = ?"
        self._db.execute(sql, (door_id,))

    def set_profile(self, profile: WeightProfile) -> None:
        self._db.executemany("INSERT OR REPLACE INTO weights VALUES (?, ?)", profile.as_dict().items())

    def record_asset(self, asset_id: str, x_m: float, y_m: float, z_m: float, *, std_x_m: float = 0.0,
                     std_y_m: float = 0.0, space_id: str | None = None, detections: int = 1,
                     when_s: float = 0.0) -> None:
        self._db.execute("INSERT OR REPLACE INTO assets VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         (asset_id, x_m, y_m, z_m, std_x_m, std_y_m, space_id, detections, when_s))

    def record_new_element(self, element_id: str, footprint_wkt: str, *, storey: str | None, x_m: float, y_m: float,
                           area_m2: float, scans: int, poses: int, points: int, first_s: float, last_s: float) -> None:
        self._db.execute("INSERT OR REPLACE INTO new_elements VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         (element_id, storey, footprint_wkt, x_m, y_m, area_m2, scans, poses, points, first_s, last_s))
        if element_id.startswith("new-") and element_id[4:].isdigit():  # its number is taken, found or not
            self._db.execute("INSERT INTO counters VALUES ('new_element', ?) ON CONFLICT(name) DO UPDATE SET "
                             "last = MAX(last, excluded.last)", (int(element_id[4:]),))

    def next_element_number(self) -> int:
        """The next number of a newly seen element's id (``new-N``): above every one handed out or recorded
        before, and above those of the elements held (a state written before the counter was kept)."""
        held = [int(i[4:]) for (i,) in self._db.execute("SELECT element_id FROM new_elements")
                if i.startswith("new-") and i[4:].isdigit()]
        row = self._db.execute("SELECT last FROM counters WHERE name = 'new_element'").fetchone()
        number = max([row[0] if row else 0, *held]) + 1
        self._db.execute("INSERT OR REPLACE INTO counters VALUES ('new_element', ?)", (number,))
        return number

    def clear_new_element(self, element_id: str) -> None:
        self._db.execute("DELETE FROM new_elements WHERE element_id = ?", (element_id,))

    def record_deviation(self, deviation: Deviation) -> None:
        self._db.execute("INSERT OR REPLACE INTO deviations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         deviation.to_row())

    def clear_deviation(self, deviation_id: str) -> None:
        self._db.execute("DELETE FROM deviations WHERE deviation_id = ?", (deviation_id,))

    def record_mission(self, goal: str, mode: str, state: str) -> None:
        """The operator's mission now: its goal (as shown), mode and state (``RUNNING`` while it moves;
        ``INTERRUPTED`` for one that was running when the process stopped; else how it ended)."""
        self._db.execute("INSERT OR REPLACE INTO mission VALUES (1, ?, ?, ?)", (goal, mode, state))

    def record_element_state(self, element_id: str, storey: str | None, state: str, evidence: dict,
                             observed_s: float) -> None:
        """What the lidar showed of a model's element at ``observed_s`` (see :mod:`bimnav.navigation.build_progress`)."""
        self._db.execute("INSERT OR REPLACE INTO element_states VALUES (?, ?, ?, ?, ?)",
                         (element_id, storey, state, json.dumps(evidence, sort_keys=True), observed_s))

    def element_states(self) -> dict[str, dict]:
        """The elements' states seen since the last survey run was recorded, by element id: ``storey``,
        ``state``, ``evidence``, ``observed_s``."""
        rows = self._db.execute("SELECT element_id, storey, state, evidence, observed_s FROM element_states")
        return {element: {"storey": storey, "state": state, "evidence": json.loads(evidence), "observed_s": observed}
                for element, storey, state, evidence, observed in rows}

    def record_survey_run(self, started_s: float, finished_s: float, record: dict) -> int:
        """A survey run, kept as it was: its number (1, 2, … in the order the runs were made). The survey
        in progress, if any, is done with, and so are the elements' states seen (the record keeps them)."""
        with self._db:
            self._db.execute("BEGIN")
            self._db.execute("DELETE FROM element_states")
            cursor = self._db.execute("INSERT INTO survey_runs (started_s, finished_s, record) VALUES (?, ?, ?)",
                                      (started_s, finished_s, json.dumps(record, sort_keys=True)))
            self._db.execute("DELETE FROM survey_progress")
        return int(cursor.lastrowid or 0)

    def record_survey_progress(self, plan: dict, started_s: float, done: dict[str, float]) -> None:
        """The survey under way: what it was asked (``plan``), when it started, and the rooms seen to their
        target so far with their share; what a survey cut short resumes from."""
        self._db.execute("INSERT OR REPLACE INTO survey_progress VALUES (1, ?, ?, ?)",
                         (json.dumps(plan, sort_keys=True), started_s, json.dumps(done, sort_keys=True)))

    def save_survey_plan(self, name: str, selection: dict, *, schedule: str | None, timezone: str,
                         created_s: float) -> None:
        """Save the survey plan ``name``: what it surveys (``selection``, JSON), its cron ``schedule`` (None: run
        by hand only) read in ``timezone``. A plan of that name is replaced; its history (when it last started,
        the runs it made) stays with the name."""
        self._db.execute("INSERT INTO survey_plans (name, selection, schedule, timezone, created_s) VALUES (?, ?, ?, ?, ?) "
                         "ON CONFLICT(name) DO UPDATE SET selection = excluded.selection, schedule = excluded.schedule, "
                         "timezone = excluded.timezone",
                         (name, json.dumps(selection, sort_keys=True), schedule, timezone, created_s))

    def delete_survey_plan(self, name: str) -> bool:
        """Forget the plan ``name`` (its runs stay in the survey runs); False when there was none."""
        return self._db.execute("DELETE FROM survey_plans WHERE name = ?", (name,)).rowcount > 0

    def mark_survey_plan_started(self, name: str, when_s: float) -> None:
        self._db.execute("UPDATE survey_plans SET last_started_s = ? WHERE name = ?", (when_s, name))

    def add_survey_plan_run(self, name: str, run: int) -> None:
        """The survey run ``run`` was made by the plan ``name``."""
        with self._db:
            self._db.execute("BEGIN")
            row = self._db.execute("SELECT runs FROM survey_plans WHERE name = ?", (name,)).fetchone()
            if row is not None:
                self._db.execute("UPDATE survey_plans SET runs = ? WHERE name = ?",
                                 (json.dumps([*json.loads(row[0]), run]), name))

    # -- reads ------------------------------------------------------------------------------------------
    def conditions(self) -> SiteConditions:
        """The planner's conditions: a door found closed or blocked (a deviation) is closed to it too."""
        return SiteConditions(
            hazards={r[0] for r in self._db.execute("SELECT space_id FROM hazards")},
            closed_doors=self.closed_doors() | self.unusable_doors(),
            last_scanned_s=dict(self._db.execute("SELECT space_id, last_scanned_s FROM scans")),
        )

    def closed_doors(self) -> set[str]:
        """The doors closed by hand (the operator, ``--closed-door``)."""
        return {r[0] for r in self._db.execute("SELECT door_id FROM closed_doors")}

    def unusable_doors(self) -> set[str]:
        """The doors a deviation found closed or blocked."""
        marks = ",".join("?" * len(DOOR_KINDS))
        return {r[0] for r in self._db.execute(f"SELECT element_id FROM deviations WHERE kind IN ({marks})", DOOR_KINDS)}

    def profile(self) -> WeightProfile:
        profile = DEFAULT_PROFILE
        for term, value in self._db.execute("SELECT term, value FROM weights"):
            profile = profile.with_weight(term, value)
        return profile

    def mission(self) -> dict | None:
        """The last mission recorded (``goal``, ``mode``, ``state``), or None."""
        row = self._db.execute("SELECT goal, mode, state FROM mission").fetchone()
        return None if row is None else dict(zip(("goal", "mode", "state"), row))

    def assets(self) -> list[dict]:
        columns = ("id", "x", "y", "z", "std_x", "std_y", "space", "detections", "updated_s")
        return [dict(zip(columns, row)) for row in self._db.execute("SELECT * FROM assets ORDER BY asset_id")]

    def new_elements(self) -> list[dict]:
        columns = ("id", "storey", "footprint_wkt", "x", "y", "area_m2", "scans", "poses", "points", "first_s", "last_s")
        return [dict(zip(columns, row)) for row in self._db.execute("SELECT * FROM new_elements ORDER BY element_id")]

    def deviations(self) -> list[Deviation]:
        return [Deviation.from_row(row) for row in self._db.execute("SELECT * FROM deviations ORDER BY deviation_id")]

    def survey_progress(self) -> dict | None:
        """The survey cut short (``plan``, ``started_s``, ``done``), or None."""
        row = self._db.execute("SELECT plan, started_s, done FROM survey_progress").fetchone()
        return None if row is None else {"plan": json.loads(row[0]), "started_s": row[1], "done": json.loads(row[2])}

    def survey_runs(self) -> list[dict]:
        """Every survey run, in order: ``run``, ``started_s``, ``finished_s`` and its ``record``."""
        rows = self._db.execute("SELECT run, started_s, finished_s, record FROM survey_runs ORDER BY run")
        return [{"run": run, "started_s": started, "finished_s": finished, "record": json.loads(record)}
                for run, started, finished, record in rows]

    def survey_plans(self) -> list[dict]:
        """Every survey plan, by name: ``name``, ``selection``, ``schedule``, ``timezone``, ``created_s``,
        ``last_started_s`` (None: never started) and ``runs`` (the numbers of the survey runs it made)."""
        return [_plan(row) for row in self._db.execute(f"SELECT {_PLAN_COLUMNS} FROM survey_plans ORDER BY name")]

    def survey_plan(self, name: str) -> dict | None:
        """The survey plan ``name`` (as :meth:`survey_plans` gives each), or None."""
        row = self._db.execute(f"SELECT {_PLAN_COLUMNS} FROM survey_plans WHERE name = ?", (name,)).fetchone()
        return None if row is None else _plan(row)


_PLAN_COLUMNS = "name, selection, schedule, timezone, created_s, last_started_s, runs"


def _plan(row: tuple) -> dict:
    name, selection, schedule, timezone, created_s, last_started_s, runs = row
    return {"name": name, "selection": json.loads(selection), "schedule": schedule, "timezone": timezone,
            "created_s": created_s, "last_started_s": last_started_s, "runs": json.loads(runs)}
