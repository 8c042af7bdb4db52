"""The survey plans of ``bimnav serve --state SITE.db``: each started when due, one at a time.

:meth:`SurveyScheduler.check` looks at the plans of the site state (about once a second, from a thread of
its own: :meth:`SurveyScheduler.start`): the plan due first starts, on the session's robot, when the robot
is free (no mission, no survey); a plan due while the robot is busy waits, and says so, and starts once it
is free. Missed times are coalesced (:mod:`bimnav.app.services.survey_plans`): a plan starts once however
many of its times passed while it waited, or while no server ran. When the survey of a plan ends, the run
it made is recorded as the plan's.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from bimnav.app.services.survey_plans import SurveyPlan, due, stored_plan, stored_plans
from bimnav.errors import BimnavError, BusyError

if TYPE_CHECKING:
    from bimnav.app.server.session import OperatorSession

PERIOD_S = 1.0  # how often the thread checks the plans


class SurveyScheduler:
    """Starts the due survey plans of ``session``'s site state on its robot, never two at once; ``clock``:
    the time now, epoch seconds (``time.time``; a test's own clock)."""

    def __init__(self, session: OperatorSession, *, clock: Callable[[], float] = time.time):
        self.session = session
        self.store = session.site.store
        self.clock = clock
        self.running: str | None = None  # the plan whose survey is under way (started by this scheduler)
        self.waiting: list[str] = []  # the plans due, not started: the robot is busy
        self.problems: dict[str, str] = {}  # why a plan's last start was refused
        self._last_run = 0  # the site state's last survey run when the plan running started
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def check(self, now_s: float | None = None) -> str | None:
        """At ``now_s`` (by default the clock's): record the run of the plan whose survey ended, and start the
        plan due first if the robot is free; the name of the plan started (None: none)."""
        with self._lock, self.session.lock:
            now_s = self.clock() if now_s is None else now_s
            self._settle()
            waiting = due(stored_plans(self.store), now_s)
            self.waiting = [plan.name for plan in waiting]
            if not waiting or self._busy():
                return None
            return self._start(waiting[0], now_s, asked=False)

    def run_now(self, name: str) -> None:
        """Start the plan ``name`` now (its schedule aside); :class:`BusyError` when the robot is busy,
        :class:`bimnav.app.services.survey_plans.UnknownPlanError` when there is no such plan."""
        with self._lock, self.session.lock:
            plan = stored_plan(self.store, name)
            self._settle()
            if self._busy():
                raise BusyError(f"the robot is busy ({self._why_busy()}): survey plan {name!r} cannot start now")
            self._start(plan, self.clock(), asked=True)

    def status(self) -> dict:
        """``running`` (the plan under way, or None), ``waiting`` (the plans due, not yet started), ``reason`` (why
        they wait, or None) and ``problems`` (plan: why its last start was refused)."""
        with self._lock:
            waiting = [name for name in self.waiting if name != self.running]
            reason = f"the robot is busy ({self._why_busy()}): the plan starts when it is free" if waiting else None
            return {"running": self.running, "waiting": waiting, "reason": reason, "problems": dict(self.problems)}

    # -- the thread ---------------------------------------------------------------------------------
    def start(self, period_s: float = PERIOD_S) -> None:
        """Check the plans every ``period_s`` in a thread of its own, until :meth:`close`."""
        self._thread = threading.Thread(target=self._loop, args=(period_s,), name="bimnav-survey-plans", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def _loop(self, period_s: float) -> None:
        said = ""
        while not self._stop.wait(period_s):
            try:
                self.check()
                said = ""
            except Exception as exc:  # one bad check (a locked file) must not end the schedule; said once
                if str(exc) != said:
                    print(f"bimnav: survey plans: {exc}", file=sys.stderr, flush=True)
                said = str(exc)

    # -- starting and ending -------------------------------------------------------------------------
    def _busy(self) -> bool:
        return self.running is not None or self.session.busy

    def _why_busy(self) -> str:
        return f"survey plan {self.running!r} runs" if self.running is not None else "a mission or a survey runs"

    def _start(self, plan: SurveyPlan, now_s: float, *, asked: bool) -> str | None:
        state = None if self.store.path == ":memory:" else Path(self.store.path)
        last_run = max((run["run"] for run in self.store.survey_runs()), default=0)
        try:
            for room in plan.hazards:  # the plan's conditions set on the site, as `bimnav survey --hazard` does
                self.session.site.set_hazard(room)
            for door in plan.closed_doors:
                self.session.site.set_door_closed(door)
            self.session.start_survey(plan.request(state=state))
        except BusyError:  # taken meanwhile (a mission started from the page): the plan waits
            if asked:
                raise
            return None
        except BimnavError as exc:
            self.problems[plan.name] = str(exc)
            # marked started all the same: a plan the session refuses is tried again at its next time, not each second
            self.store.mark_survey_plan_started(plan.name, now_s)
            if asked:
                raise
            return None
        self.store.mark_survey_plan_started(plan.name, now_s)
        self.problems.pop(plan.name, None)
        self.running, self._last_run = plan.name, last_run
        return plan.name

    def _settle(self) -> None:
        """The survey of the plan running has ended: the first run recorded since it started is the plan's."""
        if self.running is None or self.session.busy:
            return
        made = [run["run"] for run in self.store.survey_runs() if run["run"] > self._last_run]
        if made:
            self.store.add_survey_plan_run(self.running, made[0])
        self.running = None
