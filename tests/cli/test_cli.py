"""The command line's shared parts: the command list, the argument types, the exit codes and the
one-line errors, and ``python -m bimnav`` as a process of its own for the entry itself."""

from __future__ import annotations

import argparse
import pkgutil
import subprocess
import sys

import pytest

import bimnav.cli as cli_package
from bimnav.cli import EXIT_INTERRUPTED, EXIT_USER_ERROR, build_parser, count, finite, main, positive
from bimnav.errors import BimnavError
from conftest import bimnav_cli as bimnav
from conftest import bimnav_process


def test_help_lists_the_commands():
    out = bimnav_process("--help")
    assert out.returncode == 0
    for command in ("demo", "inspect", "demo-building"):
        assert command in out.stdout


def test_a_usage_error_exits_2_without_traceback():
    out = bimnav("inspect")
    assert out.returncode == 2 and "Traceback" not in out.stderr


def test_parsing_the_command_line_imports_no_numerics():
    """``bimnav --help`` (and a wrong option) answers before numpy, numba or IfcOpenShell load."""
    code = ("import sys, bimnav.cli; bimnav.cli.build_parser(); "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'numpy', 'numba', 'scipy', 'ifcopenshell'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_every_command_module_is_in_the_command_list_and_registers_its_command():
    on_disk = {m.name for m in pkgutil.iter_modules(cli_package.__path__) if not m.name.startswith("_")}
    assert set(cli_package.COMMANDS) == on_disk and len(cli_package.COMMANDS) == len(on_disk)
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    module_of = {name: name.replace("-", "_") for name in action.choices}
    module_of["inspect"] = "inspect_cmd"  # named apart from the standard library's inspect
    assert list(module_of.values()) == list(cli_package.COMMANDS)  # one command a module, in --help's order
    for name, sub in action.choices.items():  # each command runs its own module's handler
        handler = sub.get_default("run") or next(
            p.get_default("run") for a in sub._actions if isinstance(a, argparse._SubParsersAction)
            for p in a.choices.values())
        assert handler.__module__ == f"bimnav.cli.{module_of[name]}", name


@pytest.mark.parametrize(("text", "value"), [("1", 1.0), ("-2.5", -2.5), ("1e3", 1000.0), (" 0.25 ", 0.25)])
def test_finite_reads_what_float_reads(text, value):
    assert finite(text) == value == float(text)


@pytest.mark.parametrize(("kind", "text", "message"), [
    (finite, "nan", "'nan' is not a finite number"), (finite, "-inf", "'-inf' is not a finite number"),
    (finite, "one", "'one' is not a number"), (positive, "0", "'0' is not a positive number"),
    (positive, "-1e-9", "is not a positive number"), (positive, "inf", "is not a finite number"),
    (count, "0", "'0' is not a positive number"), (count, "2.5", "'2.5' is not a whole number"),
    (count, "-3", "'-3' is not a positive number"),
])
def test_the_argument_types_refuse_with_the_value_in_the_message(kind, text, message):
    with pytest.raises(argparse.ArgumentTypeError, match=message):
        kind(text)


def test_positive_and_count_accept_what_they_promise():
    assert positive("0.05") == 0.05 and count("7") == 7 and isinstance(count("7"), int)


def test_a_bad_argument_value_is_a_usage_error_naming_the_option(demo_ifc, tmp_path):
    out = bimnav("map", demo_ifc, "-o", tmp_path, "--resolution", "-0.1")
    assert out.returncode == 2 and "argument --resolution: '-0.1' is not a positive number" in out.stderr


def test_an_error_of_several_lines_prints_its_first_after_the_prefix_and_the_others_indented(monkeypatch, capsys):
    from bimnav.cli import demo_building

    def refuse(args):
        raise BimnavError("two rooms match:\n\tA (id 1)\n B\x1b[31m (id 2)")

    monkeypatch.setattr(demo_building, "run", refuse)
    assert main(["demo-building", "x.ifc"]) == EXIT_USER_ERROR
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "bimnav: error: two rooms match:"
    assert err[1] == "  A (id 1)"
    assert err[2].startswith("  B") and "\x1b" not in err[2]  # a control character is shown, not sent


def test_an_interrupt_exits_130_with_one_line(monkeypatch, capsys):
    from bimnav.cli import demo_building

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(demo_building, "run", interrupted)
    assert main(["demo-building", "x.ifc"]) == EXIT_INTERRUPTED == 130
    assert capsys.readouterr().err == "bimnav: interrupted\n"
