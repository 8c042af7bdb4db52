"""The history of each finding over a site's survey runs, walked from the first: the thread one finding
(a deviation, a newly seen element, a room not seen to its target, an asset that moved) follows from run
to run, so that a report of any two runs names a finding as every other report of the same site does.

Walking the runs in order, a deviation or new element of run *k* continues the thread of the one of run
*k − 1* that the changes service takes for the same (:func:`~bimnav.app.services.changes.pair_findings`:
the same id, or the same kind on the same place); one without a twin there takes up the thread of the
latest finding no longer seen that it matches (the door blocked again), else starts a thread of its own.
A room has one thread, an asset one. A thread's GUID is a UUID 5 of the site's first run's start time and
of where the thread started (the run and the finding's id; the room's or the asset's id): no table keeps
them, and since the runs' records are never rewritten, every report, of any runs in any order, gives a
finding the same GUID.

Each run that sees the finding (or finds the asset moved, or the room short of its target) adds a
:class:`Sighting` to its thread; the first run that no longer sees it (or sees the room to its target)
adds one with ``seen`` False, and the thread is closed until a later run sees it again.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from dataclasses import dataclass, field

from bimnav.app.services.changes import FINDING_KINDS, Change, assets_moved, pair_findings, same_finding

NAMESPACE = uuid.UUID("5d0f6c8e-3f1b-5a51-9c2e-6b696d6e6176")  # bimnav's, for the GUIDs of findings


@dataclass(frozen=True)
class Sighting:
    """What one run said of a finding: ``seen`` (there, moved, short of target) or no longer (False)."""

    run: int
    when_s: float  # the run's end, in seconds since the Unix epoch (as the run's record keeps it)
    seen: bool
    text: str


@dataclass
class Thread:
    """One finding's history: its GUID (fixed by where it started), its kind and its sightings in run order."""

    guid: str
    kind: str
    sightings: list[Sighting] = field(default_factory=list)

    def until(self, run: int) -> list[Sighting]:
        """The sightings of the runs up to ``run``."""
        return [s for s in self.sightings if s.run <= run]

    @property
    def open(self) -> bool:
        return bool(self.sightings) and self.sightings[-1].seen


class FindingHistory:
    """The threads of every finding of ``runs`` (``Site.survey_runs``: the run records, in order)."""

    def __init__(self, runs: list[dict]):
        self._site = repr(float(runs[0]["started_s"])) if runs else ""
        self._threads: dict[tuple, Thread] = {}
        for group, kind in FINDING_KINDS.items():
            self._walk_findings(runs, group, kind)
        self._walk_rooms(runs)
        self._walk_assets(runs)

    def of_change(self, change: Change, since: int, until: int) -> Thread:
        """The thread of ``change``, one of the changes from run ``since`` to run ``until``."""
        if change.kind == "room_not_seen":
            return self._threads[("room", change.room)]
        if change.kind == "asset_moved":
            return self._threads[("asset", change.asset)]
        group = "new_elements" if change.kind == "new_element" else "deviations"
        return self._threads[(group, since if change.status == "resolved" else until, change.source)]

    def _thread(self, key: tuple, name: str, kind: str) -> Thread:
        thread = self._threads.get(key)
        if thread is None:
            thread = self._threads[key] = Thread(str(uuid.uuid5(NAMESPACE, f"{self._site}/{name}")), kind)
        return thread

    def _walk_findings(self, runs: list[dict], group: str, kind: Callable[[dict], str]) -> None:
        before: list[dict] = []
        threads: list[Thread] = []
        closed: list[tuple[Thread, dict]] = []  # the threads no longer seen, with their last finding, latest last
        for run in runs:
            number, when_s, items = run["run"], float(run["finished_s"]), run["record"].get(group, [])
            twins = pair_findings(before, items, kind)
            now = []
            for index, (item, twin) in enumerate(zip(items, twins)):
                if twin is not None:
                    thread, text = threads[twin], f"Still there in survey run {number}"
                else:
                    again = next((i for i in range(len(closed) - 1, -1, -1)
                                  if same_finding(closed[i][1], item, kind)), None)
                    if again is not None:
                        thread = closed.pop(again)[0]
                        text = f"Seen again in survey run {number} (no longer seen in run {thread.sightings[-1].run})"
                    else:
                        thread = self._thread((group, number, index), f"{group}/{number}/{item['id']}", kind(item))
                        text = f"Found in survey run {number}"
                thread.sightings.append(Sighting(number, when_s, True, text + _detail(item, full=twin is None)))
                self._threads[(group, number, index)] = thread
                now.append(thread)
            for index, thread in enumerate(threads):
                if index not in twins:
                    thread.sightings.append(Sighting(number, when_s, False,
                                                     f"No longer seen in survey run {number}: closed."))
                    closed.append((thread, before[index]))
            before, threads = items, now

    def _walk_rooms(self, runs: list[dict]) -> None:
        for run in runs:
            number, when_s = run["run"], float(run["finished_s"])
            for room in run["record"].get("rooms", []):
                key = ("room", room["id"])
                if not room["reached"]:
                    reason = f": {room['reason']}" if room.get("reason") else ""
                    self._thread(key, f"room/{room['id']}", "room_not_seen").sightings.append(Sighting(
                        number, when_s, True, f"Survey run {number} saw {room['coverage']:.0%} of its floor{reason}."))
                elif key in self._threads and self._threads[key].open:
                    self._threads[key].sightings.append(Sighting(
                        number, when_s, False, f"Survey run {number} saw {room['coverage']:.0%} of its floor, "
                                               "its target: closed."))

    def _walk_assets(self, runs: list[dict]) -> None:
        before: list[dict] = []
        for run in runs:
            number, when_s, assets = run["run"], float(run["finished_s"]), run["record"].get("assets", [])
            for asset in assets:
                self._thread(("asset", asset["id"]), f"asset/{asset['id']}", "asset_moved")
            for moved in assets_moved(before, assets):
                (fx, fy), (tx, ty) = moved.evidence["from"], moved.evidence["to"]
                self._threads[("asset", moved.asset)].sightings.append(Sighting(
                    number, when_s, True, f"Moved {moved.evidence['moved_m']:.2f} m by survey run {number}, from "
                                          f"x={fx:.2f} m, y={fy:.2f} m to x={tx:.2f} m, y={ty:.2f} m."))
            before = assets


def _detail(item: dict, *, full: bool) -> str:
    """What a run saw of ``item``: the evidence in short, and ``full``, its summary too."""
    if "area_m2" in item:  # a new element
        return f": {item['area_m2']:.2f} m² seen, in {item.get('scans', 0)} scans."
    confidence = item.get("confidence")
    summary = f": {item['summary']}" if full and item.get("summary") else ""
    return (f" (confidence {confidence:.2f})" if confidence is not None else "") + summary + "."
