"""Reading UWB range logs and anchor files: rows grouped and sorted, malformed rows counted, broken files
refused with the line and the value."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.services.uwb_files import read_anchors, read_ranges
from bimnav.errors import BimnavError

HEADER = "t,anchor_id,range_m,tag_x,tag_y,tag_z,seq,tag_id\n"


def test_ranges_are_grouped_by_sequence_tag_and_anchor_and_sorted_by_time(tmp_path):
    rows = [(2.0, "a", 3.0, 1, 2, 0.5, "s1", "t1"), (1.0, "a", 2.5, 0, 2, 0.5, "s1", "t1"),
            (1.5, "b", 4.0, 0, 1, 0.5, "s1", "t1"), (0.5, "a", 9.0, 5, 5, 0.5, "s2", "t1"),
            (3.0, "a", 1.0, 4, 4, 0.5, "s1", "t2")]
    (tmp_path / "r.csv").write_text(HEADER + "".join(",".join(map(str, r)) + "\n" for r in rows))
    log = read_ranges(tmp_path / "r.csv")
    assert log.rows == 5 and log.malformed_rows == 0 and log.anchors() == ["a", "b"]
    assert set(log.groups) == {("s1", "t1", "a"), ("s1", "t1", "b"), ("s2", "t1", "a"), ("s1", "t2", "a")}
    times, positions, ranges = log.groups["s1", "t1", "a"]
    assert times.tolist() == [1.0, 2.0] and ranges.tolist() == [2.5, 3.0]  # sorted by time, columns kept together
    assert positions.tolist() == [[0, 2, 0.5], [1, 2, 0.5]]


def test_malformed_rows_are_counted_and_skipped(tmp_path):
    good = "1.0,a,2.0,0,0,0\n"
    bad = ["1.0,a,-2.0,0,0,0\n", "1.0,a,nan,0,0,0\n", "x,a,2.0,0,0,0\n", "1.0,,2.0,0,0,0\n", "1.0,a,2.0,0,inf,0\n",
           "1.0,a\n"]
    (tmp_path / "r.csv").write_text("t,anchor_id,range_m,tag_x,tag_y,tag_z\n" + good + "".join(bad) + good)
    log = read_ranges(tmp_path / "r.csv")
    assert (log.rows, log.malformed_rows) == (8, len(bad))
    assert sum(len(r) for _, _, r in log.groups.values()) == 2 and set(log.groups) == {("", "", "a")}


def test_a_file_without_the_columns_or_missing_is_refused(tmp_path):
    (tmp_path / "r.csv").write_text("time,anchor_id,range\n1,a,2\n")
    with pytest.raises(BimnavError, match=r"missing column\(s\) t, range_m, tag_x, tag_y, tag_z"):
        read_ranges(tmp_path / "r.csv")
    with pytest.raises(BimnavError, match="no such file"):
        read_ranges(tmp_path / "none.csv")


def test_anchors_are_read_whole_or_by_height_only(tmp_path):
    (tmp_path / "a.csv").write_text("anchor_id,x,y,z,note\nA1,1.5,-2,0.4,wall\n A2 ,0,0,2.5,\n")
    assert read_anchors(tmp_path / "a.csv") == {"A1": (1.5, -2.0, 0.4), "A2": (0.0, 0.0, 2.5)}
    assert read_anchors(tmp_path / "a.csv", z_only=True) == {"A1": (0.4,), "A2": (2.5,)}
    (tmp_path / "z.csv").write_text("anchor_id,z\nA1,1\n")  # no x, y: enough for the heights
    assert read_anchors(tmp_path / "z.csv", z_only=True) == {"A1": (1.0,)}
    with pytest.raises(BimnavError, match=r"missing column\(s\) x, y"):
        read_anchors(tmp_path / "z.csv")


@pytest.mark.parametrize(("body", "message"), [
    ("A1,1,2,3\nA1,1,2,3\n", "line 3: anchor 'A1' is listed twice"),
    (",1,2,3\n", "line 2: anchor_id is empty"),
    ("A1,1,two,3\n", "line 2: y of anchor 'A1' is not a number: 'two'"),
    ("A1,1,2,inf\n", "line 2: z of anchor 'A1' is not a finite number: 'inf'"),
    ("", "the anchor file lists no anchors"),
])
def test_a_broken_anchor_file_names_the_line_and_the_value(tmp_path, body, message):
    (tmp_path / "a.csv").write_text("anchor_id,x,y,z\n" + body)
    with pytest.raises(BimnavError, match=message):
        read_anchors(tmp_path / "a.csv")


def test_what_is_read_is_what_was_written_for_a_random_log(tmp_path):
    for seed in range(3):
        rng = np.random.default_rng(seed)
        t = rng.permutation(200).astype(float) / 10
        data = np.column_stack([t, rng.uniform(0, 20, 200), rng.uniform(-5, 5, (200, 3))])
        lines = [",".join([repr(float(row[0])), "B7", *(repr(float(v)) for v in row[1:])]) + "\n" for row in data]
        (tmp_path / "r.csv").write_text("t,anchor_id,range_m,tag_x,tag_y,tag_z\n" + "".join(lines))
        times, positions, ranges = read_ranges(tmp_path / "r.csv").groups["", "", "B7"]
        order = np.argsort(data[:, 0])
        assert np.array_equal(times, data[order, 0]) and np.array_equal(ranges, data[order, 1])
        assert np.array_equal(positions, data[order, 2:5])
