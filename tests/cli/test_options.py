"""The option groups several commands share: their choices are the library's, their defaults the
documented ones, and a bad value is refused before any work."""

from __future__ import annotations

import argparse

import pytest

from bimnav.cli._options import localization_option, model_option, server_options, site_options, storey_options


def test_the_localization_choices_are_the_twins():
    from bimnav.cli._options import LOCALIZATION
    from bimnav.navigation import Localization

    assert LOCALIZATION == tuple(m.value for m in Localization)


def _parser(*groups) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="t", exit_on_error=False)
    for group in groups:
        group(parser)
    return parser


def test_the_server_options_default_to_this_machine_the_twin_and_the_simulated_tag_s_bias():
    """(``--uwb-bias`` unset: the serve command takes the simulated sensor's, :class:`bimnav.sim.SensorSpec`.)"""
    args = _parser(server_options).parse_args([])
    assert (args.host, args.port, args.robot, args.distro, args.localization) == (
        "127.0.0.1", 8765, "twin", "jazzy", "bridge")
    assert args.uwb_bias is None and args.allowed_host == [] and args.topic == [] and args.foxglove is None


def test_repeatable_options_gather_every_value_in_order():
    args = _parser(site_options, storey_options).parse_args(
        ["--hazard", "A", "--closed-door", "D1", "--hazard", "B", "--out-of-service", "L1", "--allow-handover"])
    assert args.hazard == ["A", "B"] and args.closed_door == ["D1"] and args.out_of_service == ["L1"]
    assert args.allow_handover


@pytest.mark.parametrize("argv", [["--uwb-bias", "nan"], ["--robot", "ros1"], ["--distro", "iron"],
                                  ["--localization", "gps"], ["--port", "http"]])
def test_a_bad_server_option_value_is_refused(argv):
    with pytest.raises(argparse.ArgumentError):
        _parser(server_options).parse_args(argv)


def test_the_model_options_default_to_the_model_as_it_is(tmp_path):
    args = _parser(model_option, localization_option).parse_args([])
    assert not args.derive_rooms and args.connectors is None
    args = _parser(model_option).parse_args(["--derive-rooms", "--connectors", str(tmp_path / "site.toml")])
    assert args.derive_rooms and args.connectors == tmp_path / "site.toml"
