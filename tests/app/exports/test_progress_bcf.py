"""The late tasks as BCF topics, from the last of three runs of the scheduled demo (week 7 of its build
series, each element as that week's file has it): every XML part against buildingSMART's schemas, and read
back with bcf-client: a topic per task behind, selecting the task's elements that week's file lacks, its
GUID the same when the next report is written."""

from __future__ import annotations

from datetime import datetime

import pytest
from bcf_schemas import PARTS, validate_bcf

from bimnav.app.exports.progress_bcf import write_progress_bcf
from bimnav.app.services.progress import progress
from bimnav.navigation import Site
from progress_weeks import JUDGED, recorded_runs

pytest.importorskip("xmlschema")
bcf_v3 = pytest.importorskip("bcf.v3.bcfxml")


@pytest.fixture(scope="module")
def late(tmp_path_factory):
    _, building, runs, truths = recorded_runs(tmp_path_factory)
    site = Site(building)
    where = tmp_path_factory.mktemp("progress-bcf")
    files = []
    for name in ("first", "again"):
        files.append(where / f"{name}.bcf")
        write_progress_bcf(files[-1], site, progress(building, runs[-1], None, runs))
    return building, truths[-1], files


def test_each_late_task_is_a_topic_selecting_what_is_not_built(late):
    building, truth, files = late
    assert validate_bcf(files[0]) == set(PARTS.values())
    schedule = building.schedule
    glass = {w.id for w in building.walls if w.is_glass}
    state = {e["id"]: e["state"] for e in truth["elements"] if e["class"] in JUDGED and e["id"] not in glass}
    planned = schedule.planned_built(datetime.fromisoformat(truth["date"]))
    expected = {}  # each task behind on the truth: fewer of its judged elements built than the plan has of them
    for task in schedule.tasks:
        judged = [e for e in schedule.elements_of(task.id) if e in state]
        built = sum(state[e] == "built" for e in judged)
        if judged and built < sum(e in planned for e in judged):
            expected[task.name] = {e for e in judged if state[e] == "not_built"}
    assert len(expected) == 2  # the south partitions, and the partitions' trade with them
    read = bcf_v3.BcfXml.load(files[0])
    found = {}
    for topic in read.topics.values():
        (viewpoint,) = topic.viewpoints.values()
        found[topic.topic.title.removeprefix("Behind schedule: ").split(" ", 1)[1]] = set(viewpoint.get_selected_guids())
        assert topic.topic.topic_type == "Task behind schedule" and topic.topic.topic_status == "Open"
        assert viewpoint.snapshot.startswith(b"\x89PNG")
    assert found == expected
    assert set(bcf_v3.BcfXml.load(files[1]).topics) == set(read.topics)  # the next report holds the same topics
