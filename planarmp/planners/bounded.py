"""Time limits held from outside, for planners whose solve planarmp cannot interrupt.

OMPL's planners loop in C++: if one stops checking its termination condition (OMPL 2.0.1's
AORRTC did, on a Reeds-Shepp car), nothing inside the process can stop it.  Such a solve runs
under an alarm: the kernel ends the process that runs it `grace(time_limit)` seconds after the
solve began (SIGALRM, whose default action ends a process; planarmp installs no handler for it).

- In a process that is one plan's worker and nothing else (a bench trial's worker, a web plan's
  worker: `mark_disposable`), the solve runs in place; the worker's parent sees the SIGALRM and
  reports the overrun (`overrun_reason`).
- Anywhere else (`planarmp plan`, `planarmp.plan` in a user's session), the solve runs in a
  forked child, which pre-faults its copy-on-write memory before the solve's clock starts, as a
  bench worker does, so the solve is timed as it would be in place; the caller's process goes
  on, with a failed result whose reason says the planner did not return.
"""
from __future__ import annotations

import os
import pickle
import signal
import time
from typing import Any, Callable

_disposable = False


def grace(time_limit: float) -> float:
    """Seconds a solve may run before it is stopped: its limit plus max(1 s, 10%)."""
    return float(time_limit) + max(1.0, 0.1 * float(time_limit))


def mark_disposable() -> None:
    """This process is one plan's worker: an overrunning solve may end it."""
    global _disposable
    _disposable = True


def overrun_reason(planner: str, time_limit: float) -> str:
    return (f"{planner} did not return within its time limit of {time_limit:g} s: stopped after "
            f"{grace(time_limit):.3g} s")


class Overrun(Exception):
    """The solve did not return within its time limit and was stopped."""


def _arm(seconds: float) -> None:
    signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.setitimer(signal.ITIMER_REAL, seconds)


def _disarm() -> None:
    signal.setitimer(signal.ITIMER_REAL, 0)


def call_bounded(fn: Callable[[], Any], time_limit: float) -> tuple[Any, float]:
    """(fn(), seconds it took), fn being stopped `grace(time_limit)` s after it started; raises
    Overrun when it was.  fn's return value must pickle (it may come from a child process)."""
    if _disposable or not hasattr(os, "fork"):
        _arm(grace(time_limit))
        try:
            t0 = time.perf_counter()
            out = fn()
            return out, time.perf_counter() - t0
        finally:
            _disarm()
    return _in_child(fn, time_limit)


def _in_child(fn: Callable[[], Any], time_limit: float) -> tuple[Any, float]:
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into the caller's code
        code = 0
        try:
            os.close(read)
            from ..bench.prefault import prefault
            prefault()
            _arm(grace(time_limit))
            t0 = time.perf_counter()
            try:
                payload = (True, fn(), time.perf_counter() - t0)
            except BaseException as exc:  # the caller re-raises it
                payload = (False, exc, 0.0)
            _disarm()
            try:
                data = pickle.dumps(payload)
            except Exception as exc:
                data = pickle.dumps((False, RuntimeError(f"the planner's result does not pickle: {exc}"), 0.0))
            with os.fdopen(write, "wb") as f:
                f.write(data)
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    os.close(write)
    with os.fdopen(read, "rb") as f:
        data = f.read()
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGALRM:
        raise Overrun()
    if not data:
        how = (f"signal {signal.Signals(os.WTERMSIG(status)).name}" if os.WIFSIGNALED(status)
               else f"status {os.WEXITSTATUS(status)}")
        raise RuntimeError(f"the planner's process ended ({how}) before it reported")
    ok, out, seconds = pickle.loads(data)
    if not ok:
        raise out
    return out, seconds
