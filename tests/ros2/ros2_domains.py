"""Helpers of the DDS tests: a fresh domain id per test, so that tests neither hear each other nor
another run's, and waiting for a state with a deadline (never for the clock)."""

from __future__ import annotations

import itertools
import os

import pytest

from conftest import until

# 1..200: clear of 0 (everyone's default) and of the doctests' 231. Each pytest-xdist worker has a band of
# its own (gw0 1..50, gw1 51..100, ...; one band per worker up to 4) and each run starts at a place of its own
# in it (from its pid) and walks on, so the tests of one run never share a domain.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
_BAND = 50
_FIRST = 1 + _BAND * (int(_WORKER.removeprefix("gw") or 0) % 4)
_NEXT = itertools.count((os.getpid() * 37) % _BAND)


def fresh_domain() -> int:
    return _FIRST + next(_NEXT) % _BAND


def wait_until(condition, what: str, timeout_s: float, every_s: float = 0.01):
    """``condition()``'s first truthy value, polled every ``every_s``; the test fails after ``timeout_s``."""
    value = until(condition, timeout_s, every_s)
    if not value:
        pytest.fail(f"no {what} within {timeout_s} s")
    return value
