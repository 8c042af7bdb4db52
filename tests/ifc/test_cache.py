"""The building cache (bimnav.ifc.cache): a model read again is the building a fresh read gives, the same
bytes under another name, path or link open from it, an edited model is read afresh, the same model saved
again is not, and a broken or unwritable cache never fails a load (a broken entry is said)."""

from __future__ import annotations

import pickle
import re
import shutil
from dataclasses import replace

import pytest

from bimnav.ifc import cache, load_building, reader
from bimnav.ifc.demo import write_demo_building
from conftest import shared_ifc


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("BIMNAV_CACHE_DIR", str(folder))
    return folder


def _entries(folder):
    return sorted((folder / "buildings").glob("*.building"))


@pytest.fixture
def unread(monkeypatch):
    """From here on, a load that reads the file fails the test: it must come from the cache."""
    def read(context):
        pytest.fail(f"{context.path} was read again")

    def start():
        monkeypatch.setattr(reader, "read_model", read)
    return start


@pytest.mark.parametrize("name", ["duplex.ifc", "04.ifc"])  # spaces from the model; rooms derived from walls
def test_a_model_opened_again_is_the_building_a_fresh_read_gives(name, cache_dir, tmp_path, unread):
    path = tmp_path / name
    shutil.copy(shared_ifc(name), path)
    fresh = load_building(path, cache=False)
    assert _entries(cache_dir) == []
    assert load_building(path) == fresh and len(_entries(cache_dir)) == 1
    unread()
    kept = load_building(path)
    assert kept == fresh and kept.warnings == fresh.warnings and kept.source == str(path)
    assert [s.label for s in kept.spaces] == [s.label for s in fresh.spaces]
    # other options are another building
    with pytest.raises(pytest.fail.Exception, match="read again"):
        load_building(path, use_space_boundaries=False)


def test_an_edited_model_is_read_afresh_and_one_saved_again_is_not(cache_dir, tmp_path, unread):
    path = write_demo_building(tmp_path / "demo.ifc")
    original = load_building(path)
    text = path.read_text(encoding="utf-8")
    assert "'SALLE D''ESSAI'" in text
    path.write_text(text.replace("'SALLE D''ESSAI'", "'SALLE DE TEST'"), encoding="utf-8")
    edited = load_building(path)
    assert edited.space("SALLE DE TEST").id == original.space("SALLE D'ESSAI").id
    assert len(_entries(cache_dir)) == 2
    # the same model saved again: only the header's time stamp differs, and the kept building opens
    restamped = re.sub(r"FILE_NAME\('([^']*)','[^']*'", r"FILE_NAME('\1','2001-01-01T00:00:00'", text)
    assert restamped != text
    path.write_text(restamped, encoding="utf-8")
    unread()
    assert load_building(path) == original


def test_a_broken_entry_is_read_afresh_said_and_written_again(cache_dir, tmp_path):
    path = write_demo_building(tmp_path / "demo.ifc")
    building = load_building(path)
    (entry,) = _entries(cache_dir)
    good = entry.read_bytes()
    for garbage, reason in ((b"", "EOFError"), (b"not a pickle", "UnpicklingError"), (good[:100], "Error"),
                            (pickle.dumps({"a": "dict"}), "it holds no building")):
        entry.write_bytes(garbage)
        rebuilt = load_building(path)
        said, *rest = rebuilt.warnings
        assert "cache cannot be read" in said and entry.name in said and reason in said, said
        assert replace(rebuilt, warnings=tuple(rest)) == building
        assert entry.read_bytes() not in (b"", b"not a pickle") and len(entry.read_bytes()) > 1000
        assert load_building(path) == building  # kept again: opened as it was, with nothing to say


def test_an_entry_that_is_no_file_is_passed_by_and_said(cache_dir, tmp_path):
    path = write_demo_building(tmp_path / "demo.ifc")
    building = load_building(path)
    (entry,) = _entries(cache_dir)
    entry.unlink()
    entry.mkdir()  # something in the way of the entry: it can be neither read nor written
    (kept_out, *_), again = load_building(path).warnings, load_building(path)
    assert "cache cannot be read" in kept_out and "IsADirectoryError" in kept_out
    assert replace(again, warnings=again.warnings[1:]) == building and entry.is_dir()


def test_a_cache_that_cannot_be_written_or_is_off_is_passed_by(tmp_path, monkeypatch):
    path = write_demo_building(tmp_path / "demo.ifc")
    blocker = tmp_path / "a file"
    blocker.write_text("in the way")
    monkeypatch.setenv("BIMNAV_CACHE_DIR", str(blocker))  # its buildings/ cannot be made
    assert load_building(path).name
    monkeypatch.setenv("BIMNAV_CACHE_DIR", "off")
    assert cache.cache_dir() is None and load_building(path).name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a file", "demo.ifc"]


def test_the_least_recently_used_go_past_the_limits(cache_dir, tmp_path, monkeypatch, unread):
    monkeypatch.setattr(cache, "KEEP", 2)
    paths = [write_demo_building(tmp_path / f"demo{i}.ifc", as_built=bool(i % 2), upper_floor=i >= 2)
             for i in range(4)]  # four models: four entries
    for path in paths[:3]:
        load_building(path)
    assert len(_entries(cache_dir)) == 2
    size = max(entry.stat().st_size for entry in _entries(cache_dir))
    monkeypatch.setattr(cache, "KEEP_BYTES", int(1.2 * size))  # room for one, not two
    load_building(paths[3])
    assert len(_entries(cache_dir)) == 1  # the newest stays
    unread()
    assert load_building(paths[3]).source == str(paths[3])


def test_a_building_that_cannot_be_kept_leaves_nothing_half_written(cache_dir, tmp_path, monkeypatch):
    path = write_demo_building(tmp_path / "demo.ifc")

    def disk_full(building, stream, protocol):
        stream.write(b"half a building")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(cache.pickle, "dump", disk_full)
    assert load_building(path).space("SALLE D'ESSAI")
    assert list((cache_dir / "buildings").iterdir()) == []


def test_the_same_bytes_under_another_name_path_or_link_open_from_the_cache_as_that_file(cache_dir, tmp_path,
                                                                                         unread, monkeypatch):
    original = write_demo_building(tmp_path / "demo.ifc")
    first = load_building(original)
    (tmp_path / "copies").mkdir()
    copy = tmp_path / "copies" / "renamed.ifc"
    shutil.copyfile(original, copy)
    link = tmp_path / "link.ifc"
    link.symlink_to(original)
    monkeypatch.chdir(tmp_path / "copies")
    unread()
    for path in (copy, link, "../demo.ifc", "renamed.ifc"):
        opened = load_building(path)
        assert opened.source == str(path) and opened.name == first.name and opened.spaces == first.spaces
    assert len(_entries(cache_dir)) == 1


def test_a_model_that_names_no_building_is_named_by_the_file_it_is_opened_from(cache_dir, tmp_path, unread):
    import ifcopenshell

    model = ifcopenshell.open(str(write_demo_building(tmp_path / "demo.ifc")))
    for entity in (*model.by_type("IfcBuilding"), *model.by_type("IfcProject")):
        entity.Name = None
    model.write(str(tmp_path / "unnamed.ifc"))
    assert load_building(tmp_path / "unnamed.ifc").name == "unnamed"
    shutil.copyfile(tmp_path / "unnamed.ifc", tmp_path / "other.ifc")
    unread()
    assert load_building(tmp_path / "other.ifc").name == "other"


def test_a_result_made_from_a_building_is_kept_by_the_buildings_content_and_made_once(cache_dir, tmp_path):
    building = load_building(write_demo_building(tmp_path / "demo.ifc"), progress=False)
    made = []

    def count_rooms(b):
        made.append(b.name)
        return len(b.spaces)

    assert cache.derived("rooms", (building,), lambda: count_rooms(building)) == 12
    assert cache.derived("rooms", (building,), lambda: count_rooms(building)) == 12
    assert len(made) == 1  # the second call read it
    # the same building read from another file (a copy): the same content, the same result, not made again
    copy = load_building(shutil.copy(tmp_path / "demo.ifc", tmp_path / "copy.ifc"), progress=False)
    assert cache.derived("rooms", (copy,), lambda: count_rooms(copy)) == 12 and len(made) == 1
    # another building, another name or other inputs: made afresh
    fewer = replace(building, spaces=building.spaces[:3])
    assert cache.derived("rooms", (fewer,), lambda: count_rooms(fewer)) == 3
    assert cache.derived("others", (building,), lambda: count_rooms(building)) == 12
    assert cache.derived("rooms", (building, "jackal"), lambda: count_rooms(building)) == 12
    assert len(made) == 4
    # an entry cut short is made again and written whole
    for kept in (cache_dir / "derived").glob("*.pickle"):
        kept.write_bytes(kept.read_bytes()[:2])
    assert cache.derived("rooms", (building,), lambda: count_rooms(building)) == 12 and len(made) == 5
    assert cache.derived("rooms", (building,), lambda: count_rooms(building)) == 12 and len(made) == 5


def test_a_result_is_made_every_time_with_the_cache_off_or_inputs_that_cannot_be_keys(monkeypatch):
    monkeypatch.setenv("BIMNAV_CACHE_DIR", "off")
    made = []
    for _ in range(2):
        cache.derived("x", (1,), lambda: made.append(1))
    monkeypatch.setenv("BIMNAV_CACHE_DIR", "/nonexistent-for-bimnav/cache")
    for _ in range(2):
        cache.derived("x", (lambda: None,), lambda: made.append(1))  # a lambda pickles not
    assert len(made) == 4


def _settled(path, monkeypatch):
    """Taken as changed long ago: its digest is recorded at its next read (a file's change time cannot be set back)."""
    monkeypatch.setattr(cache, "SETTLED_S", 0.0)
    return path


def test_a_file_digest_is_recorded_and_an_edit_that_keeps_its_size_and_mtime_is_seen(tmp_path, monkeypatch):
    import hashlib
    import os

    path = tmp_path / "model.ifc"
    path.write_bytes(b"ISO-10303-21;\nHEADER;\nFILE_NAME('a','2001-01-01');\nENDSEC;\nDATA;\n#1=IFCWALL('x');\n")
    records = tmp_path / "records"
    first = cache.content_digest(path, records)
    assert first == cache.content_digest(path) and not list(records.glob("*")), "a file just written is not recorded"
    _settled(path, monkeypatch)
    assert cache.content_digest(path, records) == first and len(list(records.iterdir())) == 1
    with monkeypatch.context() as unhashed:  # unchanged: the record answers, the file is not read
        unhashed.setattr(cache, "_content_digest", lambda p: pytest.fail(f"{p} was hashed again"))
        assert cache.content_digest(path, records) == first
    times = os.stat(path)
    path.write_bytes(path.read_bytes().replace(b"'x'", b"'y'"))  # same size
    os.utime(path, ns=(times.st_atime_ns, times.st_mtime_ns))  # and the same modification time
    edited = cache.content_digest(path, records)
    # the oracle: a digest of the new bytes worked out here, the header's FILE_NAME left out
    head, sep, data = path.read_bytes().partition(b"ENDSEC;")
    expected = hashlib.blake2b(digest_size=20)
    for part in (re.sub(rb"FILE_NAME\s*\(.*?\)\s*;", b"", head, flags=re.DOTALL), sep, data):
        expected.update(len(part).to_bytes(8, "little"))
        expected.update(part)
    assert edited != first and edited == expected.digest()


def test_a_settled_model_edited_in_place_is_read_afresh(cache_dir, tmp_path, monkeypatch, unread):
    import os

    path = _settled(write_demo_building(tmp_path / "demo.ifc"), monkeypatch)
    original = load_building(path)
    assert load_building(path) == original and len(list((cache_dir / "files").iterdir())) == 1
    times, text = os.stat(path), path.read_bytes()
    path.write_bytes(text.replace(b"'SALLE D''ESSAI'", b"'SALLE D''ESSAX'"))  # as long, its times put back
    os.utime(path, ns=(times.st_atime_ns, times.st_mtime_ns))
    edited = load_building(path)
    assert edited.space("SALLE D'ESSAX").id == original.space("SALLE D'ESSAI").id
    unread()
    assert load_building(path) == edited
