"""``bimnav changes``' BCF: a topic per change between two survey runs (a deviation, a new element, an
asset moved, a room not seen), written as ``bimnav bcf`` writes its topics (:mod:`bimnav.app.exports.bcf`:
a viewpoint above the finding, its IFC GlobalIds as components, a snapshot of the map around it), and
keeping each finding's topic from report to report.

A topic's GUID is its finding's thread's (:mod:`bimnav.app.services.change_history`), fixed where the
finding was first reported; the topic holds a comment per run up to *until* that saw the finding, dated
at the run's end and naming the run, and the comment of the run that no longer saw it. A resolved
finding's topic is Closed, any other's Open. A BIM tool that imports the next night's file finds the
topic it already holds, with one more comment, rather than a copy.
"""

from __future__ import annotations

import uuid
from dataclasses import replace
from pathlib import Path

from bimnav.app.exports.bcf import (
    Finding,
    TopicComment,
    TopicHistory,
    deviation_finding,
    element_finding,
    elevation_m,
    ids_of,
    room_finding,
    space_or_none,
    write_bcf,
)
from bimnav.app.sanitize import shown
from bimnav.app.services.change_history import NAMESPACE, FindingHistory, Thread
from bimnav.app.services.changes import Change
from bimnav.building import Building
from bimnav.navigation import Site
from bimnav.navigation.deviation_record import Deviation

FILE_NAME = "changes.bcf"
STATUS_WORDS = {"new": "New", "still": "Still there", "resolved": "Resolved"}


def write_changes_bcf(path: str | Path, site: Site, runs: list[dict], since: dict, until: dict,
                      changes: list[Change]) -> list[Finding]:
    """Write ``changes`` (:func:`~bimnav.app.services.changes.compare` of run ``since`` and run ``until``,
    two of ``runs``, the site's every run record) to ``path`` as BCF 3.0; the topics written."""
    findings = changes_findings(site.building, FindingHistory(runs), since, until, changes)
    project = str(uuid.uuid5(NAMESPACE, f"{float(runs[0]['started_s'])!r}/project"))
    write_bcf(path, site, findings, project_id=project, project_name=f"{site.building.name or 'bimnav survey'}: changes")
    return findings


def changes_findings(building: Building, history: FindingHistory, since: dict, until: dict,
                     changes: list[Change]) -> list[Finding]:
    """The BCF findings of ``changes``, each with its topic's history up to run ``until``. Two changes
    of one finding's thread (a finding that crept further than the same place from run to run between
    ``since`` and ``until``) are one topic, open."""
    topics: dict[str, Finding] = {}
    for change in changes:
        thread = history.of_change(change, since["run"], until["run"])
        finding = _finding(building, change, since, until)
        if finding is None or (thread.guid in topics and change.status == "resolved"):
            continue
        topics[thread.guid] = replace(finding, history=_history(thread, until, change.status))
    return list(topics.values())


def _history(thread: Thread, until: dict, status: str) -> TopicHistory:
    sightings = thread.until(until["run"])
    comments = tuple(TopicComment(str(uuid.uuid5(uuid.UUID(thread.guid), f"run {s.run}")), s.when_s, s.text)
                     for s in sightings)
    # an asset that crept between the runs compared, never far enough from one run to the next, has none
    first, last = (sightings[0].when_s, sightings[-1].when_s) if sightings else (until["finished_s"],) * 2
    return TopicHistory(thread.guid, "Closed" if status == "resolved" else "Open", first, last, comments)


def _finding(building: Building, change: Change, since: dict, until: dict) -> Finding | None:
    """The finding of ``change`` as it was last seen (in run ``since`` when resolved, else ``until``),
    its description saying what changed between the two runs."""
    record = (since if change.status == "resolved" else until)["record"]
    between = f"{STATUS_WORDS[change.status]} from survey run {since['run']} to run {until['run']}. "
    found: Finding | None
    if change.kind == "asset_moved":
        found = _moved_finding(building, change, since["run"], until["run"])
    elif change.kind == "room_not_seen":
        found = _room_finding(building, change, until["run"])
    elif change.kind == "new_element":
        found = element_finding(building, record["new_elements"][change.source])
    else:
        found = deviation_finding(building, Deviation.from_dict(record["deviations"][change.source]))
    return None if found is None else replace(found, description=between + found.description)


def _moved_finding(building: Building, change: Change, since: int, until: int) -> Finding:
    space = space_or_none(building, change.room)
    where = f" in {shown(space.label)}" if space is not None else ""
    (fx, fy), (tx, ty) = change.evidence["from"], change.evidence["to"]
    description = (f"Beacon {change.asset} moved {change.evidence['moved_m']:.2f} m between survey run {since} and "
                   f"run {until}, from x={fx:.2f} m, y={fy:.2f} m to x={tx:.2f} m, y={ty:.2f} m{where}: further "
                   f"than its located uncertainty ({change.evidence['uncertainty_m']:.2f} m) allows.")
    storey = space.storey if space is not None else None
    half_width_m = max(3.0, abs(tx - fx) + 1.0, abs(ty - fy) + 1.0)
    return Finding("moved", f"Asset {change.asset} moved{where}", description, ids_of(space), storey, tx, ty,
                   elevation_m(building, storey), half_width_m=half_width_m,
                   rooms=(space.id,) if space is not None else ())


def _room_finding(building: Building, change: Change, until: int) -> Finding | None:
    space = space_or_none(building, change.room)
    if space is None:  # a room of another model than this one
        return None
    label, evidence = shown(space.label), change.evidence
    reason = f": {shown(evidence['reason'])}" if evidence.get("reason") else ""
    if change.status == "resolved":
        description = f"Survey run {until} saw {evidence['coverage']:.0%} of its floor, its target."
    else:
        description = f"Survey run {until} saw {evidence['coverage']:.0%} of its floor, short of its target{reason}."
    return room_finding(building, space, "not_seen", f"Room not seen: {label}", description)
