"""The names a recovery table may use: conditions and actions, each a function registered by name.

A condition is ``f(runtime, row, tick) -> bool`` (whether it holds now, and has held the row's
``after_s``); an action is ``f(runtime, row, tick) -> None``. The built-in ones are in
:mod:`bimnav.navigation.recovery_behaviours`; a new one is a function decorated with
``@CONDITIONS.register("name", "what it means")`` (or ``ACTIONS``) beside them, and a row of
:class:`bimnav.navigation.recovery.Recovery` refers to it by that name.

>>> reg = Registry("condition")
>>> @reg.register("always", "it always holds")
... def always(runtime, row, tick):
...     return True
>>> reg["always"] is always, reg.describe()
(True, {'always': 'it always holds'})
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from bimnav.errors import BimnavError

F = TypeVar("F", bound=Callable[..., Any])


class Registry:
    """Functions by name, with what each means for people reading the policy."""

    def __init__(self, what: str) -> None:
        self.what = what
        self._functions: dict[str, Callable[..., Any]] = {}
        self._meanings: dict[str, str] = {}

    def register(self, name: str, meaning: str) -> Callable[[F], F]:
        """A decorator registering its function as ``name``; a name is registered once."""

        def add(function: F) -> F:
            if name in self._functions:
                raise BimnavError(f"recovery {self.what} {name!r} is registered already")
            self._functions[name] = function
            self._meanings[name] = meaning
            return function

        return add

    def __contains__(self, name: object) -> bool:
        return name in self._functions

    def __getitem__(self, name: str) -> Callable[..., Any]:
        try:
            return self._functions[name]
        except KeyError:
            raise BimnavError(f"recovery {self.what} {name!r} is not one of {', '.join(self._functions)}") from None

    def __iter__(self):
        return iter(self._functions)

    def describe(self) -> dict[str, str]:
        """Each name and what it means, in the order they were registered."""
        return dict(self._meanings)


CONDITIONS = Registry("condition")
ACTIONS = Registry("action")
