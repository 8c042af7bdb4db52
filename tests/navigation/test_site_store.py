"""The site state's SQLite file: what is written is read back, also by another connection after the
writer is gone; survey runs are only ever appended; a file that is not a site state is refused by name."""

from __future__ import annotations

import sqlite3

import pytest

from bimnav.errors import BimnavError
from bimnav.navigation.deviation_record import DOOR_BLOCKED, WALL_NOT_BUILT, Deviation
from bimnav.navigation.site_store import SiteStore
from bimnav.semantic import DEFAULT_PROFILE


def _deviation(kind: str, element: str) -> Deviation:
    return Deviation(f"{kind}:{element}", kind, "S", element, (element,), "POINT (1 2)", 1.0, 2.0, 0.8,
                     {"scans": 4}, 10.0, 20.0, f"{element} {kind}")


def test_what_is_written_is_read_back_after_the_writer_closed(tmp_path):
    path = tmp_path / "site.db"
    store = SiteStore(path)
    store.mark_scanned("R1", 100.0)
    store.mark_scanned("R1", 50.0)  # an older scan never moves the time back
    store.set_hazard("R2")
    store.set_door_closed("D1")
    store.set_profile(DEFAULT_PROFILE.with_weight(next(iter(DEFAULT_PROFILE.as_dict())), 7.5))
    store.record_deviation(_deviation(DOOR_BLOCKED, "D2"))
    store.record_deviation(_deviation(WALL_NOT_BUILT, "W1"))
    store.record_asset("A1", 1.0, 2.0, 0.5, std_x_m=0.1, std_y_m=0.2, space_id="R1", detections=3, when_s=5.0)
    store.close()

    again = SiteStore(path)
    try:
        conditions = again.conditions()
        assert conditions.last_scanned_s == {"R1": 100.0}
        assert conditions.hazards == {"R2"}
        assert conditions.closed_doors == {"D1", "D2"}  # by hand, and the door a deviation found blocked
        assert again.closed_doors() == {"D1"} and again.unusable_doors() == {"D2"}
        assert next(iter(again.profile().as_dict().values())) == 7.5
        assert {d.id for d in again.deviations()} == {"door_blocked:D2", "wall_not_built:W1"}
        assert again.assets()[0] == {"id": "A1", "x": 1.0, "y": 2.0, "z": 0.5, "std_x": 0.1, "std_y": 0.2,
                                      "space": "R1", "detections": 3, "updated_s": 5.0}
    finally:
        again.close()
    # the file itself, read by plain sqlite3, holds the same rows
    with sqlite3.connect(path) as db:
        assert db.execute("SELECT last_scanned_s FROM scans WHERE space_id = 'R1'").fetchone() == (100.0,)
        assert db.execute("SELECT count(*) FROM deviations").fetchone() == (2,)


def test_survey_runs_are_numbered_in_order_and_kept_as_written(tmp_path):
    path = tmp_path / "site.db"
    store = SiteStore(path)
    numbers = [store.record_survey_run(float(k), float(k) + 0.5, {"rooms": [k], "note": f"run {k}"}) for k in range(3)]
    store.close()
    assert numbers == [1, 2, 3]
    store = SiteStore(path)
    try:
        assert store.record_survey_run(9.0, 9.5, {"rooms": []}) == 4
        runs = store.survey_runs()
    finally:
        store.close()
    assert [r["run"] for r in runs] == [1, 2, 3, 4]
    assert runs[1] == {"run": 2, "started_s": 1.0, "finished_s": 1.5, "record": {"note": "run 1", "rooms": [1]}}


def test_a_file_that_is_not_a_site_state_is_refused_by_name(tmp_path):
    path = tmp_path / "notes.db"
    path.write_bytes(b"this is not SQLite at all " * 100)
    with pytest.raises(BimnavError, match="notes.db: not a bimnav site state"):
        SiteStore(path)
    assert path.read_bytes() == b"this is not SQLite at all " * 100  # and left as it was


def test_element_numbers_rise_and_are_never_handed_out_again(tmp_path):
    path = tmp_path / "site.db"
    store = SiteStore(path)
    # a state written before the counter was kept: the elements held set where numbers go on
    store.record_new_element("new-7", "POINT (0 0)", storey="S", x_m=0.0, y_m=0.0, area_m2=0.1, scans=9, poses=3,
                             points=20, first_s=0.0, last_s=1.0)
    assert store.next_element_number() == 8
    store.clear_new_element("new-7")
    store.close()
    again = SiteStore(path)
    assert [again.next_element_number() for _ in range(2)] == [9, 10]  # new-7 gone, its number not reused
    again.close()
