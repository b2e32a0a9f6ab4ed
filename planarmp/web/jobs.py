"""The web app's jobs (parsing a scenario, a plan, a grid search, drawing a bench run), each in a
worker process with a time limit, at most `max_jobs` at once: a crash, a hang or a planner's
exception becomes a message, and the server keeps serving.

Workers fork from a server process that has planarmp, OMPL and numba's kernels loaded (the
benchmark's fork server preload), so a plan starts in milliseconds, not seconds; OMPL's RNG is
never touched in the server, so each plan seeds it itself as in `planarmp plan`."""
from __future__ import annotations

import math
import multiprocessing as mp
import signal
import threading
import time
from typing import Any

#: what the fork server imports once (the benchmark's: planarmp, OMPL, the compiled kernels)
PRELOAD = ["planarmp.planners.ompl_binding", "planarmp.bench.preload", "planarmp.web.shapes", "planarmp.web.work",
           "shapely"]
def slack_s(time_limit: float) -> float:
    """Seconds a worker may take beyond the plan's time limit (verification, drawing, start-up)."""
    return 10.0 + 0.5 * time_limit


class JobRefused(Exception):
    """A plan request this server will not run: a time limit out of range (status 400), or too
    many plans running (429)."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


def _child(job: dict, conn) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the server decides when a worker stops
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    from ..planners.bounded import mark_disposable
    from .work import do
    mark_disposable()  # a planner that overruns its limit ends this worker; the server says so
    conn.send(do(job))
    conn.close()


class PlanRunner:
    """Runs at most `max_jobs` plans at once, each with a time limit of at most `max_time` s."""

    def __init__(self, max_jobs: int = 2, max_time: float = 60.0):
        self.max_jobs, self.max_time = int(max_jobs), float(max_time)
        self._slots = threading.BoundedSemaphore(self.max_jobs)
        self._ctx = None
        self._active: set = set()
        self._stopping = False
        self._lock = threading.Lock()

    def _context(self):
        if self._ctx is None:
            try:
                self._ctx = mp.get_context("forkserver")
                self._ctx.set_forkserver_preload(PRELOAD)
            except ValueError:  # no forkserver on this platform
                self._ctx = mp.get_context("spawn")
        return self._ctx

    def warm(self) -> None:
        """Start the fork server and wait for its preload, so the first plan is not slow."""
        p = self._context().Process(target=_noop, daemon=True)
        p.start()
        p.join()

    def check(self, time_limit: Any) -> float:
        if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)):
            raise JobRefused(f"'time_limit' must be a number of seconds, got {time_limit!r}")
        t = float(time_limit)
        if not (math.isfinite(t) and 0 < t <= self.max_time):
            raise JobRefused(f"time limit must be in (0, {self.max_time:g}] s on this server, got {time_limit!r}")
        return t

    def run(self, job: dict) -> dict[str, Any]:
        """Run `job` in a worker; blocks until it reports, dies or overruns its time limit (the
        job's `time_limit`, checked against this server's longest)."""
        job = dict(job, time_limit=self.check(job.get("time_limit", 10.0)))
        if self._stopping:
            raise JobRefused("the server is stopping", 503)
        if not self._slots.acquire(blocking=False):
            raise JobRefused(f"{self.max_jobs} jobs (plans, searches, parses) are already running on this server; "
                             f"try again when one has finished", 429)
        try:
            return self._run(job)
        finally:
            self._slots.release()

    def _run(self, job: dict) -> dict[str, Any]:
        ctx = self._context()
        recv, send = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_child, args=(job, send), daemon=True)
        p.start()
        with self._lock:  # a stop that came while it started: it ends now, not at its time limit
            self._active.add(p)
            if self._stopping:
                p.kill()
        send.close()
        try:
            return self._wait(p, recv, job)
        finally:
            self._active.discard(p)

    def shutdown(self) -> None:
        """Kill every job still running, at once, and start no more (the server is stopping)."""
        with self._lock:
            self._stopping = True
            running = list(self._active)
        for p in running:
            if p.is_alive():
                p.kill()

    def _wait(self, p, recv, job: dict) -> dict[str, Any]:
        from ..bench.trial import await_child, exit_text, reap
        limit = job["time_limit"] + slack_s(job["time_limit"])
        out, ended = await_child(p, recv, time.perf_counter() + limit)
        if out is None and not ended:
            p.kill()
            p.join()
            return {"ok": False, "status": 422,
                    "error": f"the {job['kind']} job was stopped after {limit:.0f} s (its time limit of "
                             f"{job['time_limit']:g} s plus slack) without a result; the server goes on"}
        reap(p)
        if out is not None:
            return out
        if self._stopping:
            return {"ok": False, "status": 503, "error": "the server is stopping: the job was killed"}
        if p.exitcode == -signal.SIGALRM:
            from ..planners.bounded import overrun_reason
            return {"ok": False, "status": 422, "error": overrun_reason(job["planner"], job["time_limit"])}
        return {"ok": False, "status": 422, "error": f"the {job['kind']} job's worker process died "
                f"({exit_text(p.exitcode)}) before it reported; the server goes on"}


def _noop() -> None:
    pass
