"""Every CSV the CLI reads, fuzzed: range logs, anchor files, study logs with NaN, inf, huge,
negative, text, duplicate or missing columns, or nothing at all. Each is read (the bad rows of a range
log counted and skipped) or refused with one BimnavError line naming the file and the line or column;
nothing downstream sees a NaN."""

from __future__ import annotations

import csv
import io
import math
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bimnav.app.services.locate_assets import calibrate, locate_assets
from bimnav.app.services.study import StudyLog, analyze, read_log
from bimnav.app.services.uwb_files import read_anchors, read_ranges
from bimnav.errors import BimnavError
from conftest import SHARED, bimnav_cli

ANCHORS = ("anchor_id", "x", "y", "z")
RANGES = ("t", "anchor_id", "range_m", "tag_x", "tag_y", "tag_z")
STUDY = ("participant", "mode", "t_s", "kind", "name", "value")
COLUMNS = {*ANCHORS, *RANGES, *STUDY}
FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture],
                derandomize=True)
CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "NaN", "inf", "-inf", "1e308", "-1e308", "", " ", "-0", "abc", "1,5", "0x10"]),
    st.integers(-10**12, 10**12).map(str),
    st.text(max_size=12),
)


def _csv(header: list[str], rows: list[list[str]]) -> str:
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(header)
    writer.writerows(rows)
    return out.getvalue()


@st.composite
def tables(draw, columns: tuple[str, ...], keys: dict[str, st.SearchStrategy] | None = None):
    header = draw(st.lists(st.sampled_from([*columns, "extra"]), min_size=0, max_size=len(columns) + 2))
    if draw(st.booleans()):
        header = list(columns) + draw(st.lists(st.sampled_from(columns), max_size=2))  # duplicated columns
    rows = draw(st.lists(st.lists(st.one_of(CELLS, *(keys or {}).values()), min_size=0, max_size=len(header) + 1),
                         max_size=8))
    return _csv(header, rows)


def _refused_in_one_line(exc: BimnavError, path) -> None:
    """One line that starts with the file, and with the line of the file when a row is at fault, and
    then names what is wrong (a column, the anchor, a whole-file problem)."""
    message = str(exc)
    assert "\n" not in message and re.match(rf"{re.escape(str(path))}(, line \d+)?: \w", message), message
    if ", line " in message:
        assert any(column in message for column in COLUMNS), message


@FUZZ
@given(text=tables(ANCHORS, {"id": st.sampled_from(["A1", "A2", "A1"])}))
def test_anchor_files(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "anchors.csv"
    path.write_text(text)
    for z_only in (False, True):
        try:
            anchors = read_anchors(path, z_only=z_only)
        except BimnavError as exc:
            _refused_in_one_line(exc, path)
            continue
        assert anchors and all(math.isfinite(v) for values in anchors.values() for v in values)


@FUZZ
@given(text=tables(RANGES))
def test_range_logs(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "ranges.csv"
    path.write_text(text)
    try:
        log = read_ranges(path)
    except BimnavError as exc:
        _refused_in_one_line(exc, path)
        return
    for times, tags, ranges in log.groups.values():
        assert all(math.isfinite(v) for v in [*times, *tags.ravel(), *ranges]) and (ranges >= 0).all()
    try:
        result = locate_assets(path, anchor_height=1.0)
    except BimnavError as exc:
        _refused_in_one_line(exc, path)
        return
    assert all(math.isfinite(a["x"]) and math.isfinite(a["y"]) for a in result["anchors"])


@FUZZ
@given(text=tables(STUDY,
                   {"kind": st.sampled_from(["click", "result"]), "mode": st.sampled_from(["semantic", "basic"])}))
def test_study_logs(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "study.csv"
    path.write_text(text)
    try:
        rows = read_log(path)
    except BimnavError as exc:
        _refused_in_one_line(exc, path)
        return
    assert all(math.isfinite(r["t_s"]) and math.isfinite(r["value"]) for r in rows)
    analyze(rows)


def test_a_nan_anchor_coordinate_is_refused_not_turned_into_a_nan_bias(tmp_path):
    """uwb-calibrate with a NaN anchor x used to print 'bias +nan m' and exit 0."""
    ranges, anchors = SHARED / "uwb" / "rcv_uwb" / "ranges.csv", tmp_path / "anchors.csv"
    lines = (SHARED / "uwb" / "rcv_uwb" / "anchors.csv").read_text().splitlines()
    lines[1] = ",".join([lines[1].split(",")[0], "nan", *lines[1].split(",")[2:]])
    anchors.write_text("\n".join(lines) + "\n")
    with pytest.raises(BimnavError, match=r"line 2: x of anchor 's1_a1' is not a finite number"):
        calibrate(ranges, anchors, ["s1_a1"])
    out = bimnav_cli("uwb-calibrate", ranges, "--anchors", anchors, "--use", "s1_a1")
    assert out.returncode == 2 and "nan" not in out.stdout and "Traceback" not in out.stderr


def test_a_nan_anchor_height_is_refused_with_its_line(tmp_path):
    """locate-assets --anchors-z with 'nan' used to end in a scipy traceback ('Initial guess is outside of
    provided bounds')."""
    heights = tmp_path / "z.csv"
    heights.write_text("anchor_id,z\ns1_a1,nan\n")
    out = bimnav_cli("locate-assets", SHARED / "uwb" / "rcv_uwb" / "ranges.csv", "--anchors-z", heights)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "line 2: z of anchor 's1_a1' is not a finite number" in out.stderr


def test_a_nan_in_a_study_log_names_its_line_instead_of_tables_of_nan(tmp_path):
    log = StudyLog()
    log.result("p1", "semantic", 10.0, "completion_time_s", float("nan"))
    path = tmp_path / "study.csv"
    path.write_text(log.csv())
    with pytest.raises(BimnavError, match="line 2: value is not a finite number"):
        read_log(path)


def test_names_a_spreadsheet_would_run_are_exported_as_text_and_read_back_as_they_were(tmp_path):
    log = StudyLog()
    for name in ("=HYPERLINK(\"http://evil\")", "+1", "-2+3", "@SUM(A1)", "'quoted", "plain"):
        log.click(name, "semantic", 1.0, "move")
        log.result(name, "semantic", 2.0, "completion_time_s", 5.0)
    text = log.csv()
    cells = [row[0] for row in csv.reader(io.StringIO(text))][1:]
    assert all(not c.startswith(("=", "+", "-", "@")) for c in cells)
    path = tmp_path / "study.csv"
    path.write_text(text)
    assert {r["participant"] for r in read_log(path)} == {"=HYPERLINK(\"http://evil\")", "+1", "-2+3", "@SUM(A1)",
                                                          "'quoted", "plain"}
