"""The recovery policy: what a moving robot does when something goes wrong, as a table of data.

Like Nav2's behaviour tree file, the policy is something a user reads and changes, not code.
Every control tick of a moving mission walks the rows in order; a row whose condition holds (for
``after_s``, when given) runs its action, then the tick goes on to the next row, stands still or
ends, as the row says — and ends anyway if the action ended the mission. The default table::

    condition     action    after   then      what it means
    lost          spin      -       end tick  the localizer lost the robot: turn on the spot; fail after 60 s
    found_again   replan    -       go on     localized again: plan from here to the goal
    arrived       succeed   -       end tick  at the end of the path
    blocked       detour    2 s     go on     stopped by what the BIM lacks: plan round it
    no_progress   detour    10 s    stand     not 0.5 m further in 10 s (Nav2's progress checker)

``detour`` spends one of ``max_detours`` per mission; past them the mission fails. A row names its
condition and action; each name is a function registered in :data:`CONDITIONS` or :data:`ACTIONS`
(:mod:`bimnav.navigation.recovery_registry`; the built-in ones are in
:mod:`bimnav.navigation.recovery_behaviours`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from bimnav.errors import BimnavError
from bimnav.navigation.recovery_behaviours import ACTIONS, CONDITIONS

THEN = ("go_on", "stand", "end_tick")


@dataclass(frozen=True)
class Recovery:
    """One row of the table (see :data:`CONDITIONS`, :data:`ACTIONS`, :data:`THEN`)."""

    condition: str
    action: str
    after_s: float = 0.0
    then: str = "go_on"
    give_up_s: float | None = None

    def __post_init__(self) -> None:
        for value, known, what in ((self.condition, CONDITIONS, "condition"), (self.action, ACTIONS, "action"),
                                   (self.then, THEN, "then")):
            if value not in known:
                raise BimnavError(f"recovery {what} {value!r} is not one of {', '.join(known)}")
        if self.after_s < 0 or (self.give_up_s is not None and self.give_up_s <= 0):
            raise BimnavError(f"recovery {self.condition}: after_s must be ≥ 0 and give_up_s > 0")


DEFAULT_RECOVERIES = (
    Recovery("lost", "spin", then="end_tick", give_up_s=60.0),
    Recovery("found_again", "replan"),
    Recovery("arrived", "succeed", then="end_tick"),
    Recovery("blocked", "detour", after_s=2.0),
    Recovery("no_progress", "detour", after_s=10.0, then="stand"),
)


@dataclass(frozen=True)
class RecoveryPolicy:
    """The rows in the order they are checked, and how many detours a mission may plan."""

    rows: tuple[Recovery, ...] = DEFAULT_RECOVERIES
    max_detours: int = 5

    @classmethod
    def from_rows(cls, rows: Iterable[Mapping], *, max_detours: int = 5) -> RecoveryPolicy:
        """From plain mappings, as a TOML or JSON file gives them:
        ``[{"condition": "blocked", "action": "detour", "after_s": 2.0}, …]``."""
        try:
            return cls(tuple(Recovery(**dict(row)) for row in rows), max_detours=max_detours)
        except TypeError as exc:
            raise BimnavError(f"a recovery row: {exc}") from None

    def row(self, condition: str) -> Recovery | None:
        return next((r for r in self.rows if r.condition == condition), None)

    def changed(self, condition: str, **fields) -> RecoveryPolicy:
        """The policy with the row of ``condition`` changed, e.g. ``changed("lost", give_up_s=5.0)``."""
        if self.row(condition) is None:
            raise BimnavError(f"the recovery policy has no row for {condition!r}")
        return replace(self, rows=tuple(replace(r, **fields) if r.condition == condition else r for r in self.rows))

    def table(self) -> str:
        """The policy as a text table, for people."""
        lines = [f"{'condition':<13} {'action':<9} {'after':>6}  {'then':<9} give up"]
        for r in self.rows:
            after = f"{r.after_s:g} s" if r.after_s else "-"
            give_up = f"{r.give_up_s:g} s" if r.give_up_s else "-"
            lines.append(f"{r.condition:<13} {r.action:<9} {after:>6}  {r.then:<9} {give_up}")
        return "\n".join(lines + [f"at most {self.max_detours} detours per mission"])
