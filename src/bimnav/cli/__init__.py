"""The ``bimnav`` command line: a thin layer over the library, one module per command.

Each command's module (named after it, ``locate-assets`` in ``locate_assets.py``, ``inspect`` in
``inspect_cmd.py`` beside the standard library's ``inspect``) holds its parser, ``add_parser``, and its
handler, ``run``; :data:`COMMANDS` lists them in the order ``bimnav --help`` shows them. Parsing imports
no numerics, so ``bimnav --help`` is instant: a handler imports what it needs when it runs.

Every command maps to a library call; errors a user can cause (a missing or broken file, an unknown
room, a folder that cannot be written, a port taken) print one line on stderr and exit with status 2,
never a traceback; no route is status 3, a mission or survey that does not succeed 4.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from importlib import import_module

from bimnav._version import __version__
from bimnav.app.sanitize import MAX_CHARS, shown
from bimnav.errors import BimnavError, NoRouteError

EXIT_USER_ERROR = 2
EXIT_NO_ROUTE = 3
EXIT_NOT_SUCCEEDED = 4  # a mission that ran and did not succeed (``simulate``)
EXIT_INTERRUPTED = 130

# the command modules of this package, in the order of ``bimnav --help``
COMMANDS = ("demo", "serve", "twin", "inspect_cmd", "plan", "map", "simulate", "locate_assets", "uwb_calibrate",
            "survey", "survey_plan", "changes", "progress", "experiment", "study", "bcf", "report", "export_3d",
            "export_gazebo", "demo_building")

__all__ = ["COMMANDS", "build_parser", "cli_reference", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except NoRouteError as exc:  # messages quote names from the model: printed as text
        _print_error("bimnav: ", exc)
        return EXIT_NO_ROUTE
    except BimnavError as exc:
        _print_error("bimnav: error: ", exc)
        return EXIT_USER_ERROR
    except OSError as exc:  # a path given that cannot be read or written, a port that cannot be taken
        _print_error("bimnav: error: ", _os_message(exc))
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("bimnav: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader went away (`bimnav ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def build_parser() -> argparse.ArgumentParser:
    """Every command, its options and their help; ``args.run`` is the handler of the command parsed."""
    parser = argparse.ArgumentParser(
        prog="bimnav",
        description="BIM-aided robot navigation: read an IFC model, plan by rooms, drive a robot.",
    )
    parser.add_argument("--version", action="version", version=f"bimnav {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:  # imported here: the command modules import this one's shared parts
        import_module(f"{__name__}.{name}").add_parser(commands)
    return parser


def _print_error(prefix: str, exc: Exception | str) -> None:
    """The error's message on stderr: its first line after ``prefix``, each line shown as text and cut (a
    message that lists candidates gives them a line each, indented)."""
    first, *more = str(exc).split("\n")
    print(prefix + shown(first, max_chars=4 * MAX_CHARS), file=sys.stderr)
    for line in more:
        print("  " + shown(line.strip(), max_chars=4 * MAX_CHARS), file=sys.stderr)


def _os_message(exc: OSError) -> str:
    """What the operating system refused, and on which path: ``/x/y: No such file or directory``."""
    reason = exc.strerror or str(exc)
    paths = [str(p) for p in (exc.filename, exc.filename2) if p is not None]
    return f"{' -> '.join(paths)}: {reason}" if paths else reason


def finite(text: str) -> float:
    """An argument type: a finite number (``'nan'`` and ``'inf'`` refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def positive(text: str) -> float:
    """An argument type: a finite number above zero."""
    value = finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number")
    return value


def port(text: str) -> int:
    """An argument type: a TCP port, 0-65535 (0: any free one)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port (0-65535)")
    return value


def count(text: str) -> int:
    """An argument type: a whole number above zero."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number")
    return value


def cli_reference() -> str:
    """docs/cli.md: every command's ``--help``, at a fixed width (``scripts/cli_docs.sh`` writes it,
    and a test fails when it drifts from the parser)."""
    previous = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        parser = build_parser()
        parts = ["# CLI reference", "", "Generated from `bimnav --help` by `bash scripts/cli_docs.sh`; "
                 "`tests/app/test_docs.py` fails when it drifts.", "", "```text", parser.format_help().rstrip(), "```"]
        actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        for action in actions:
            for name, sub in action.choices.items():
                parts += ["", f"## bimnav {name}", "", "```text", sub.format_help().rstrip(), "```"]
                for nested in (a for a in sub._actions if isinstance(a, argparse._SubParsersAction)):
                    for subname, subsub in nested.choices.items():
                        parts += ["", f"## bimnav {name} {subname}", "", "```text", subsub.format_help().rstrip(), "```"]
        return "\n".join(parts) + "\n"
    finally:
        if previous is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = previous
