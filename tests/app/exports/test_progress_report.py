"""The progress page of three runs of the scheduled demo (weeks 3, 5 and 7 of its build series, each element
as that week's file has it): a row per task, the late south partitions behind; each element in its task's
section with the date it was first seen built (the first of the weeks whose file has it); the plan's pixels
read back, each element in its state's colour; the progress curves beside it."""

from __future__ import annotations

from datetime import datetime

import numpy as np
import pytest
from PIL import Image
from shapely.ops import unary_union

from bimnav.app.exports.progress_report import COLOURS, CURVES, write_progress_report
from bimnav.app.exports.survey_report import PX_PER_M
from bimnav.app.services.progress import progress
from progress_weeks import judged_built, recorded_runs


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    _, building, runs, truths = recorded_runs(tmp_path_factory)
    reports = [progress(building, run, None, runs) for run in runs]
    page = write_progress_report(building, reports, tmp_path_factory.mktemp("progress-report"))
    return building, truths, reports, page


def test_each_task_is_a_row_and_the_late_ones_are_behind(written):
    building, _, reports, page = written
    text = page.read_text(encoding="utf-8")
    assert text.count('<tr class="behind">') == 2 and text.count('<tr class="on-time">') == 10
    behind = {t["identification"] for t in reports[-1]["tasks"] if t["behind"]}
    assert behind == {"CL", "CL.2"}  # the south partitions run a week late, and their trade with them
    assert "Cloisons – zone sud" in text and f'src="{CURVES}"' in text and "3 run(s)" in text
    assert Image.open(page.parent / CURVES).size[0] > 600


def test_each_element_shows_when_it_was_first_seen_built(written):
    building, truths, _, page = written
    glass = {w.id for w in building.walls if w.is_glass}
    text = page.read_text(encoding="utf-8")
    first: dict[str, str] = {}
    for truth in truths:
        for element in judged_built(truth, glass):
            first.setdefault(element, datetime.fromisoformat(truth["date"]).isoformat(timespec="seconds"))
    assert len(set(first.values())) == 3  # something first stood in each of the three weeks
    for element, when in first.items():
        row = text[text.index(f"<td>{element}</td>"):]
        assert row[:row.index("</tr>")].endswith(f"<td>{when}</td>")


def test_the_plan_draws_each_element_in_its_state_s_colour(written):
    building, truths, _, page = written
    storey = building.storeys[0].id
    picture = np.asarray(Image.open(page.parent / "states-1.png").convert("RGB")).astype(float)
    # the plan spans the storey's rooms and elements, a metre round
    shapes = [s.footprint for s in building.spaces_on(storey)] + [
        e.footprint for g in (building.walls, building.columns, building.windows, building.doors) for e in g
        if e.storey == storey]
    bounds = np.array([s.bounds for s in shapes])
    x0, y0, x1, y1 = (*(bounds[:, :2].min(axis=0) - 1), *(bounds[:, 2:].max(axis=0) + 1))
    assert picture.shape[1] == pytest.approx((x1 - x0) * PX_PER_M, abs=2)
    states = {e["id"]: e["state"] for e in truths[-1]["elements"]}
    walls = {w.id: w for w in building.walls}
    openings = unary_union([e.footprint for e in (*building.windows, *building.doors)]).buffer(0.3)
    checked = {"built": 0, "not_built": 0}
    for element, state in states.items():
        wall = walls.get(element)
        if wall is None or wall.is_glass or wall.footprint.minimum_rotated_rectangle.length < 4:
            continue
        point = wall.footprint.difference(openings).representative_point()  # not where a door is drawn over it
        col = int((point.x - x0) / (x1 - x0) * picture.shape[1])
        row = int((y1 - point.y) / (y1 - y0) * picture.shape[0])
        assert np.abs(picture[row, col] - np.array(COLOURS[state]) * 255).max() < 40, (wall.name, state)
        checked[state] += 1
    assert checked["built"] >= 5 and checked["not_built"] >= 2
