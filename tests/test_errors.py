"""The error hierarchy: every error bimnav raises on purpose is a BimnavError whose message names the
problem, that reaches the command line as one line and its exit status, and that pickles (a render
process or a worker sends it back to its parent)."""

from __future__ import annotations

import inspect
import pickle

import pytest

from bimnav import errors
from bimnav.building import demo as layout
from bimnav.errors import (
    BimnavError,
    IfcFileError,
    MissingExtraError,
    NoRouteError,
    UnknownDoorError,
    UnknownRoomError,
    UnsupportedSchemaError,
)
from bimnav.ifc import load_building
from conftest import bimnav_cli

ERRORS = [cls for _, cls in inspect.getmembers(errors, inspect.isclass) if cls.__module__ == errors.__name__]


def test_every_error_of_the_module_is_a_bimnav_error():
    assert len(ERRORS) >= 10
    assert all(issubclass(cls, BimnavError) for cls in ERRORS)
    assert issubclass(UnsupportedSchemaError, IfcFileError) and issubclass(UnknownDoorError, UnknownRoomError)


@pytest.mark.parametrize("cls", [c for c in ERRORS if c is not MissingExtraError], ids=lambda c: c.__name__)
def test_each_error_pickles_as_made_and_says_its_message_unquoted(cls):
    message = "no room called 'B-999' in Pavillon B"
    error = cls(message)
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is cls and back.args == (message,)
    assert str(back) == str(error) == message  # a KeyError would say repr(message)
    assert str(KeyError(message)) != message


def test_a_missing_extra_names_the_package_and_the_pip_line_and_pickles():
    error = MissingExtraError("BCF export", "bcf-client", "bcf")
    back = pickle.loads(pickle.dumps(error))
    assert str(back) == str(error) == "BCF export needs bcf-client: pip install 'bimnav[bcf]'"
    assert back.extra == "bcf" and back.args == ("BCF export", "bcf-client", "bcf")


def test_an_unknown_room_is_a_key_error_naming_the_room(demo_building):
    with pytest.raises(KeyError) as caught:  # also what a dict lookup of a room would raise
        demo_building.space("BUREAU 999")
    assert isinstance(caught.value, UnknownRoomError)
    assert "BUREAU 999" in str(caught.value) and layout.BUILDING_NAME in str(caught.value)


def test_a_missing_file_is_an_ifc_file_error_naming_the_path(tmp_path):
    path = tmp_path / "nowhere.ifc"
    with pytest.raises(IfcFileError) as caught:
        load_building(path)
    assert str(caught.value) == f"{path}: no such file"


def test_a_user_error_exits_with_status_2_in_one_line_and_no_route_with_status_3(tmp_path, demo_ifc):
    missing = bimnav_cli("inspect", tmp_path / "nowhere.ifc")
    assert missing.returncode == 2 and missing.stdout == ""
    assert missing.stderr.strip().splitlines() == [f"bimnav: error: {tmp_path / 'nowhere.ifc'}: no such file"]

    unknown = bimnav_cli("plan", demo_ifc, "--from", "SALLE D'ESSAI", "--to", "BUREAU 999")
    (line,) = unknown.stderr.strip().splitlines()
    assert unknown.returncode == 2 and line.startswith("bimnav: error: no room called 'BUREAU 999'")

    # SALLE D'ESSAI has one door, D11: closed, nothing leads out of it
    (d11,) = [d for d in layout.DOORS if "B-105" in d.rooms]
    cut = bimnav_cli("plan", demo_ifc, "--from", "SALLE D'ESSAI", "--to", "CORRIDOR SUD", "--closed-door", d11.name)
    (line,) = cut.stderr.strip().splitlines()
    assert cut.returncode == 3 and cut.stdout == ""
    assert line.startswith("bimnav: no route from SALLE D'ESSAI to CORRIDOR SUD") and "D11" in line


def test_no_route_is_a_bimnav_error_the_cli_tells_apart():
    assert issubclass(NoRouteError, BimnavError) and not issubclass(NoRouteError, KeyError)
