"""The change report's BCF over three survey runs, made from the findings of a real survey of the demo's
as-built variant: run 1 without the blocked door, run 2 with everything, run 3 with the wall built after
all, one new element gone and LOCAL TECHNIQUE seen to its target. The reports of runs 1 → 2 and 2 → 3
are read back by hand (zipfile and xml.etree) and with bcf-client, and checked against the runs' records:
a finding's topic keeps its GUID, gains a comment per run that saw it, and is Closed in the run that no
longer did."""

from __future__ import annotations

import copy
import datetime
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from bcf_schemas import PARTS, validate_bcf

from bimnav.app.exports.changes_bcf import write_changes_bcf
from bimnav.app.services.changes import compare
from bimnav.navigation import Site, SiteStore
from conftest import DEMO_SURVEYS

pytestmark = DEMO_SURVEYS

pytest.importorskip("xmlschema")
bcf_v3 = pytest.importorskip("bcf.v3.bcfxml")

DAY_S = 86400.0
NOT_SEEN = "LOCAL TECHNIQUE"  # the room the real survey could not see to its target


def _alone(elements: list[dict]) -> str:
    """A new element of the real survey with no other within SAME_PLACE_M (not a face of a box the others
    still show): the one gone by run 3."""
    from shapely import wkt

    from bimnav.app.services.changes import SAME_PLACE_M

    shapes = {e["id"]: wkt.loads(e["footprint_wkt"]) for e in elements}
    return next(i for i, s in shapes.items() if all(s.distance(t) > SAME_PLACE_M for j, t in shapes.items() if j != i))


@pytest.fixture(scope="module")
def surveyed(demo_survey_runs, tmp_path_factory):
    """The record of a real survey of the as-built demo (planned on the design): the shared run 2."""
    state, _ = demo_survey_runs(tmp_path_factory.mktemp("changes-bcf"))
    store = SiteStore(state)
    run = store.survey_runs()[1]
    store.close()
    kinds = {d["kind"] for d in run["record"]["deviations"]}
    assert {"wall_not_built", "extra_partition", "door_blocked"} <= kinds
    run["gone"] = _alone(run["record"]["new_elements"])
    assert not next(r for r in run["record"]["rooms"] if r["label"] == NOT_SEEN)["reached"]
    return run


def _variant(record: dict, *, drop_kind: str | None = None, drop_element: str | None = None,
             reached: str | None = None) -> dict:
    out = copy.deepcopy(record)
    out["deviations"] = [d for d in out["deviations"] if d["kind"] != drop_kind]
    out["new_elements"] = [e for e in out["new_elements"] if e["id"] != drop_element]
    for room in out["rooms"]:
        if room["label"] == reached:
            room.update(reached=True, coverage=0.95, reason="")
    return out


@pytest.fixture(scope="module")
def reports(surveyed, demo_building, tmp_path_factory):
    """The runs, and the BCF of 1 → 2 made before run 3 was, then of 2 → 3 (twice) and of 1 → 2 again."""
    where = tmp_path_factory.mktemp("changes-bcf-runs")
    record, start, end = surveyed["record"], surveyed["started_s"], surveyed["finished_s"]
    records = [_variant(record, drop_kind="door_blocked"), record,
               _variant(record, drop_kind="wall_not_built", drop_element=surveyed["gone"], reached=NOT_SEEN)]
    files = {}
    for number, made in enumerate(records, 1):
        site = Site(demo_building, store=SiteStore(where / "site.db"))
        try:
            assert site.record_survey_run(start + number * DAY_S, end + number * DAY_S, made) == number
            runs = site.survey_runs()
            pairs = {2: [("1-2", 1, 2)], 3: [("2-3", 2, 3), ("2-3 again", 2, 3), ("1-2 again", 1, 2)]}
            for name, since, until in pairs.get(number, []):
                before, after = runs[since - 1], runs[until - 1]
                files[name] = where / name / "changes.bcf"
                write_changes_bcf(files[name], site, runs, before, after, compare(before["record"], after["record"]))
        finally:
            site.close()
    return runs, files


def read_topics(path: Path) -> dict[str, dict]:
    """GUID → the topic's status, type, title, selected GlobalIds and comments (date, text), read by hand."""
    topics = {}
    with zipfile.ZipFile(path) as bcf:
        for name in (n for n in bcf.namelist() if n.endswith("/markup.bcf")):
            folder = name.rsplit("/", 1)[0]
            topic = ET.fromstring(bcf.read(name)).find("Topic")
            assert topic.get("Guid") == folder
            (viewpoint,) = topic.findall("Viewpoints/ViewPoint")
            visinfo = ET.fromstring(bcf.read(f"{folder}/{viewpoint.findtext('Viewpoint')}"))
            topics[folder] = {
                "status": topic.get("TopicStatus"), "type": topic.get("TopicType"), "title": topic.findtext("Title"),
                "ids": [c.get("IfcGuid") for c in visinfo.findall("Components/Selection/Component")],
                "comments": [(c.findtext("Date"), c.findtext("Comment")) for c in topic.findall("Comments/Comment")]}
    return topics


def finding_of(topic: dict, record: dict, building) -> str:
    """Which finding of the records a topic is: a deviation by the GlobalIds it selects, an element by its
    id in the title, a room by its GlobalId."""
    if topic["type"] == "As-built deviation":
        (deviation,) = [d for d in record["deviations"] if d["global_ids"] == topic["ids"]]
        return deviation["id"]
    if topic["type"] == "Element not in the model":
        (element,) = [e["id"] for e in record["new_elements"] if topic["title"].endswith(f"({e['id']})")]
        return element
    assert topic["type"] == "Room not seen"
    (room,) = topic["ids"]
    return f"room:{room}"


def present(record: dict) -> set[str]:
    """The findings a run's record holds: its deviations, new elements and rooms short of their target."""
    return ({d["id"] for d in record["deviations"]} | {e["id"] for e in record["new_elements"]}
            | {f"room:{r['id']}" for r in record["rooms"] if not r["reached"]})


def _iso(when_s: float) -> str:
    return datetime.datetime.fromtimestamp(round(when_s), datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


@pytest.mark.slow
@pytest.mark.parametrize(("name", "since", "until"), [("1-2", 1, 2), ("2-3", 2, 3)])
def test_each_topic_holds_a_comment_per_run_that_saw_it_and_is_closed_when_no_longer_seen(
        reports, demo_building, name, since, until):
    runs, files = reports
    union = runs[1]["record"]  # run 2 holds every finding
    topics = {finding_of(t, union, demo_building): t for t in read_topics(files[name]).values()}
    held = [present(r["record"]) for r in runs]
    assert set(topics) == held[since - 1] | held[until - 1]
    for finding, topic in topics.items():
        seen = [n for n in range(1, until + 1) if finding in held[n - 1]]
        gone = [n for n in range(2, until + 1) if finding in held[n - 2] and finding not in held[n - 1]]
        assert topic["status"] == ("Open" if finding in held[until - 1] else "Closed"), finding
        expected = sorted(seen + gone)
        assert [date for date, _ in topic["comments"]] == [_iso(runs[n - 1]["finished_s"]) for n in expected]
        assert all(f"run {n}" in text for n, (_, text) in zip(expected, topic["comments"]))
        if gone:
            assert topic["comments"][-1][1].startswith(f"No longer seen in survey run {gone[-1]}") or \
                   topic["comments"][-1][1].startswith(f"Survey run {gone[-1]} saw")


@pytest.mark.slow
def test_a_finding_keeps_its_topics_guid_from_one_report_to_the_next(reports, surveyed, demo_building):
    runs, files = reports
    union = runs[1]["record"]
    first, second = ({finding_of(t, union, demo_building): (guid, t) for guid, t in read_topics(files[n]).items()}
                     for n in ("1-2", "2-3"))
    assert set(first) == set(second)  # run 2 saw every finding
    for finding, (guid, topic) in first.items():
        later_guid, later = second[finding]
        assert later_guid == guid and len(later["comments"]) == len(topic["comments"]) + 1
    closed = {f for f, (_, t) in second.items() if t["status"] == "Closed"}
    wall = next(d["id"] for d in union["deviations"] if d["kind"] == "wall_not_built")
    room = next(f"room:{r['id']}" for r in union["rooms"] if r["label"] == NOT_SEEN)
    assert closed == {wall, surveyed["gone"], room}
    assert len({guid for guid, _ in first.values()}) == len(first)


@pytest.mark.slow
def test_the_same_range_exported_again_or_after_a_later_run_is_the_same_file_but_for_its_zip_dates(reports):
    _, files = reports
    for one, other in (("2-3", "2-3 again"), ("1-2", "1-2 again")):
        with zipfile.ZipFile(files[one]) as a, zipfile.ZipFile(files[other]) as b:
            parts = [n for n in a.namelist() if n.endswith((".bcf", ".bcfv", ".bcfp"))]
            assert sorted(parts) == sorted(n for n in b.namelist() if n.endswith((".bcf", ".bcfv", ".bcfp")))
            assert all(a.read(n) == b.read(n) for n in parts)


@pytest.mark.slow
def test_the_report_is_valid_bcf_3_and_bcf_client_reads_its_history(reports):
    _, files = reports
    assert validate_bcf(files["2-3"]) == set(PARTS.values())
    read = bcf_v3.BcfXml.load(files["2-3"])
    by_hand = read_topics(files["2-3"])
    assert set(read.topics) == set(by_hand)
    for guid, topic in read.topics.items():
        assert topic.topic.topic_status == by_hand[guid]["status"]
        assert [c.comment for c in topic.comments] == [text for _, text in by_hand[guid]["comments"]]
        assert str(topic.topic.creation_date) == by_hand[guid]["comments"][0][0]  # dated by its first run
