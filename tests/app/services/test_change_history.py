"""The history of findings over survey runs, on hand-made records whose answer is written out: a finding
keeps its thread from run to run (by id, or by place under a new id), a door blocked again takes up its
old thread, a room and an asset have one thread each; a thread's GUID is fixed by where it started."""

from __future__ import annotations

import uuid

from bimnav.app.services.change_history import FindingHistory
from bimnav.app.services.changes import compare

SQUARE = "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))"
NEAR = "POLYGON ((1.2 0, 2 0, 2 1, 1.2 1, 1.2 0))"  # 0.2 m from SQUARE: the same place
FAR = "POLYGON ((5 5, 6 5, 6 6, 5 6, 5 5))"
DAY_S = 86400.0


def _deviation(id_, kind, footprint=SQUARE):
    return {"id": id_, "kind": kind, "element": None, "footprint_wkt": footprint, "confidence": 0.9, "summary": id_}


def _room(id_, reached, coverage):
    return {"id": id_, "label": id_.upper(), "coverage": coverage, "reached": reached, "reason": ""}


def _asset(x):
    return {"id": "A", "x": x, "y": 0.0, "std_x": 0.05, "std_y": 0.05, "space": "r1"}


def _runs(records, *, start_s=1.8e9):
    return [{"run": n, "started_s": start_s + n * DAY_S, "finished_s": start_s + n * DAY_S + 600.0, "record": r}
            for n, r in enumerate(records, 1)]


PARTITION_A = _deviation("extra_partition:a", "extra_partition")
PARTITION_B = _deviation("extra_partition:b", "extra_partition", NEAR)  # the same one, found again under a new id
DOOR = _deviation("door_blocked:D", "door_blocked", FAR)
RECORDS = [
    {"deviations": [PARTITION_A, DOOR], "rooms": [_room("r1", False, 0.2)], "assets": [_asset(0.0)]},
    {"deviations": [PARTITION_B], "rooms": [_room("r1", True, 0.95)], "assets": [_asset(0.0)]},
    {"deviations": [PARTITION_B, DOOR], "rooms": [_room("r1", False, 0.4)], "assets": [_asset(2.0)]},
]


def _thread(history, runs, since, until, kind, status):
    (change,) = [c for c in compare(runs[since - 1]["record"], runs[until - 1]["record"])
                 if c.kind == kind and c.status == status]
    return history.of_change(change, since, until)


def test_a_finding_keeps_its_thread_by_id_by_place_and_when_seen_again():
    runs = _runs(RECORDS)
    history = FindingHistory(runs)
    partition = _thread(history, runs, 1, 2, "extra_partition", "still")
    assert _thread(history, runs, 2, 3, "extra_partition", "still") is partition
    assert [(s.run, s.seen) for s in partition.sightings] == [(1, True), (2, True), (3, True)]
    door = _thread(history, runs, 1, 2, "door_blocked", "resolved")
    again = _thread(history, runs, 2, 3, "door_blocked", "new")  # new to run 3, yet the same door
    assert again is door and door.guid != partition.guid
    assert [(s.run, s.seen) for s in door.sightings] == [(1, True), (2, False), (3, True)]
    assert "Seen again in survey run 3 (no longer seen in run 2)" in door.sightings[-1].text
    assert [s.when_s for s in door.sightings] == [r["finished_s"] for r in runs]
    assert [s.run for s in door.until(2)] == [1, 2] and door.open  # open again after run 3


def test_a_room_and_an_asset_have_one_thread_each():
    runs = _runs(RECORDS)
    history = FindingHistory(runs)
    room = _thread(history, runs, 1, 2, "room_not_seen", "resolved")
    assert _thread(history, runs, 2, 3, "room_not_seen", "new") is room
    assert [(s.run, s.seen) for s in room.sightings] == [(1, True), (2, False), (3, True)]
    assert "40% of its floor" in room.sightings[-1].text
    asset = _thread(history, runs, 2, 3, "asset_moved", "new")
    assert _thread(history, runs, 1, 3, "asset_moved", "new") is asset
    assert [s.run for s in asset.sightings] == [3] and "Moved 2.00 m by survey run 3" in asset.sightings[0].text


def test_a_guid_is_fixed_by_the_runs_up_to_its_start_and_differs_between_sites():
    def guids(runs):
        history = FindingHistory(runs)
        return [history.of_change(c, 1, 2).guid for c in compare(runs[0]["record"], runs[1]["record"])]

    two = guids(_runs(RECORDS[:2]))
    assert two == guids(_runs(RECORDS)) == guids(_runs(RECORDS))  # a later run changes none of them
    assert len(set(two)) == len(two) and all(uuid.UUID(g).version == 5 for g in two)
    assert set(two).isdisjoint(guids(_runs(RECORDS, start_s=1.9e9)))  # another site state's runs
