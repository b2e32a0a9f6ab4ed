"""One benchmark trial: what to run, how to run it in its own process, and its record."""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

#: record fields every trial has (the JSON line, the CSV row)
FIELDS = ("key", "scenario", "goal_index", "planner", "params", "run", "seed", "status", "success", "reason",
          "time_s", "path_length", "collision_checks", "motion_checks", "nodes", "switches", "cusps", "load_s",
          "wall_s", "host")


@dataclass(frozen=True)
class Trial:
    scenario: str            # shipped name or path
    goal_index: int
    planner: str
    run: int
    seed: int
    time_limit: float
    params: dict = field(default_factory=dict)
    #: seconds before the trial's process is killed; 0: the time limit plus slack
    kill_after: float = 0.0
    #: the scenario file's TOML text, sent along so that a worker needs no shared files ("" for a
    #: shipped scenario, which every installation has); not part of the key
    scenario_text: str = ""
    #: digest of everything else that decides the run's result: the scenario's content, the
    #: planner's resolved parameters (defaults and the scenario's own tables included) and the
    #: time limit (`fingerprint`); part of the key, so --resume never reuses a run made otherwise
    fingerprint: str = ""
    #: keep the returned path in the record (`path`), for viewers; not part of the key
    record_path: bool = False
    #: first run the planner once, untimed, in the trial's process (`WARM_SEED_OFFSET`); part of
    #: the key, since it changes what the timed run measures
    warm_run: bool = False
    #: the digest of planarmp's code that runs it (`code_version`; "" in records written without
    #: one); part of the key, so --resume runs a trial again after the code changed
    code: str = ""

    @property
    def key(self) -> str:
        p = json.dumps(self.params, sort_keys=True)
        return (f"{self.scenario}|goal{self.goal_index}|{self.planner}|{p}|run{self.run}|seed{self.seed}"
                f"|{self.fingerprint}" + (f"|code{self.code}" if self.code else "")
                + ("|warm" if self.warm_run else ""))

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "Trial":
        return cls(**json.loads(text))

    def hard_timeout(self) -> float:
        """Seconds after which the trial's process is killed: `kill_after`, or the planner's
        limit (twice with a warm run, which may use all of it too) plus slack for start-up and
        verification."""
        if self.kill_after > 0:
            return self.kill_after
        planning = self.time_limit * (2 if self.warm_run else 1)
        return planning + max(5.0, 0.5 * planning) + 15.0


#: the warm run's seed is the trial's plus this (mod 2^32)
WARM_SEED_OFFSET = 0x5EED


def fingerprint(scenario_text: str, resolved_params: dict, time_limit: float) -> str:
    """A short digest of what, beside the seed and the code, decides a run's result."""
    blob = json.dumps({"scenario": scenario_text, "params": resolved_params, "time_limit": float(time_limit)},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


_CODE_IN_KEY = re.compile(r"\|code[0-9a-z-]+")


def without_code(key: str) -> str:
    """A trial's key without its code version: the same trial, run by any code."""
    return _CODE_IN_KEY.sub("", key)


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A digest of planarmp's version and of every Python module of the package: a run made by
    other code is another run (a sweep resumed after an edit, a pull or an upgrade runs its
    trials again)."""
    from .. import __version__
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256(__version__.encode())
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def _record(t: Trial, **kw) -> dict:
    rec = {"key": t.key, "scenario": t.scenario, "goal_index": t.goal_index, "planner": t.planner,
           "params": t.params, "run": t.run, "seed": t.seed, "status": "failed", "success": False, "reason": "",
           "time_s": math.nan, "path_length": math.nan, "collision_checks": None, "motion_checks": None,
           "nodes": None, "switches": None, "cusps": None, "load_s": math.nan, "wall_s": math.nan,
           "host": socket.gethostname(), "code": t.code}
    rec.update(kw)
    if t.warm_run:
        rec["warm_run"] = True
    return rec


def execute(t: Trial) -> dict:
    """Run the trial in this process (the worker side) and return its record."""
    from ..planners import Problem, run
    from ..scenario.scene import load_scenario, parse_scenario
    sc = parse_scenario(t.scenario_text, t.scenario) if t.scenario_text else load_scenario(t.scenario)
    if t.warm_run:  # untimed and discarded: the process's one-time costs are paid here, not below
        try:
            run(Problem.from_scenario(sc, t.goal_index), t.planner, seed=(t.seed + WARM_SEED_OFFSET) % 2 ** 32,
                time_limit=t.time_limit, params=t.params, scenario_params=sc.planner_params)
        except Exception:  # the timed run reports what is wrong
            pass
    res = run(Problem.from_scenario(sc, t.goal_index), t.planner, seed=t.seed, time_limit=t.time_limit,
              params=t.params, scenario_params=sc.planner_params)
    s = res.stats
    rec = _record(t, status="exact" if res.success else "failed", success=bool(res.success),
                  reason=res.reason or "", time_s=float(res.time_s),
                  path_length=float(res.path_length) if res.success else math.nan,
                  collision_checks=s.get("collision_checks"), motion_checks=s.get("motion_checks"),
                  nodes=s.get("nodes"), switches=s.get("switches"), cusps=s.get("cusps"),
                  load_s=s.get("load_s", math.nan))
    if isinstance(s.get("progress"), list):
        rec["progress"] = [[float(a), float(b)] for a, b in s["progress"]]
    if t.record_path and res.success:
        rec["path"] = path_record(res)
    if t.warm_run:
        rec["warm_run"] = True
    return rec


def path_record(res) -> dict:
    """The returned path as plain lists: states, and where the robot has them the controls and
    durations (the needle) or the poses along the true motion (car-like cars)."""
    j = res.to_json()
    return {k: j[k] for k in ("states", "controls", "durations", "dense_states") if j.get(k) is not None}


def run_one(t: Trial) -> dict:
    """`execute`, with a planner's exception recorded as a failed run with its reason."""
    try:
        return execute(t)
    except Exception as exc:  # a planner error is a failed run with its reason, not a crash
        return _record(t, status="error", reason=f"{type(exc).__name__}: {exc}".splitlines()[0])


def exit_text(code: int | None) -> str:
    """How a process ended, from its exit code: 'signal SIGKILL' (negative codes) or 'status 3'."""
    if code is not None and code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"status {code}"


def _killed_by(code: int) -> str:
    """Reason for a worker that ended with the negative exit code of a signal."""
    return f"worker killed by {exit_text(code)}"


_PRELOAD = ["planarmp.bench.trial", "planarmp.planners.ompl_binding", "planarmp.bench.preload"]


#: set by the sweep on Ctrl-C: running trials are killed and return None, queued ones never start
STOP = threading.Event()
#: how often a waiting trial looks at STOP [s]
_POLL = 0.2


def _worker_loop(conn) -> None:
    """A trial worker forked from the server: pre-fault once, then run the trials it is sent,
    one at a time, until it is sent None or its pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the sweep decides what a Ctrl-C stops
    from ..planners.bounded import mark_disposable
    mark_disposable()  # a planner that overruns its limit ends this worker (SIGALRM), not the sweep
    from .prefault import prefault
    prefault()  # the fork's copy-on-write faults are paid here, before any clock starts
    while True:
        try:
            t = conn.recv()
        except EOFError:
            return
        if t is None:
            return
        conn.send(run_one(t))


def _noop() -> None:
    pass


def kernel_units(trials: list[Trial]) -> list[tuple[str, str]]:
    """The compiled kernel units the trials' planners use on their robots."""
    from ..planners.pipeline import kernel_units as units_of
    from ..planners.registry import get
    from ..scenario.scene import load_scenario, parse_scenario
    robots, out = {}, {}
    for t in trials:
        key = (t.scenario, t.scenario_text)
        if key not in robots:
            try:
                robots[key] = (parse_scenario(t.scenario_text, t.scenario) if t.scenario_text
                               else load_scenario(t.scenario)).robot
            except Exception:  # the trial itself reports a bad scenario
                robots[key] = None
        if robots[key] is not None:
            out.update(dict.fromkeys(units_of(get(t.planner), robots[key])))
    return list(out)


def start_server(units: list[tuple[str, str]] = ()) -> None:
    """Start the fork server and wait for its preload (planarmp, OMPL, the compiled kernels of
    `units`: tens of seconds when numba's cache is cold, as on a fresh install) before any
    trial's clock starts, so that no trial's hard timeout pays for it."""
    import multiprocessing as mp
    try:
        ctx = mp.get_context("forkserver")
    except ValueError:
        return
    os.environ["PLANARMP_WARM_UNITS"] = ",".join(f"{u}:{k}" for u, k in units)
    ctx.set_forkserver_preload(_PRELOAD)
    p = ctx.Process(target=_noop, daemon=True)
    p.start()
    p.join()


def await_child(p, recv, deadline: float, stop: threading.Event | None = None, close: bool = True):
    """Wait for child process p's report on the pipe end `recv` (closed on return unless not
    `close`) or for its end, whichever comes first, until `deadline` (a time.perf_counter time)
    or until `stop` is set.  Returns (the report or None, whether the process ended): a process
    that did neither is still running, and the caller decides whether to kill it."""
    from multiprocessing.connection import wait
    rec, ended, eof = None, False, False
    try:
        while rec is None and not ended and not (stop is not None and stop.is_set()):
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            ready = wait([p.sentinel] if eof else [recv, p.sentinel], timeout=min(left, _POLL))
            ended = p.sentinel in ready
            if not eof and (recv in ready or (ended and recv.poll(0))):
                try:
                    rec = recv.recv()
                except EOFError:  # died without a word: its sentinel follows
                    eof = True
    finally:
        if close:
            recv.close()
    return rec, ended


def reap(p) -> None:
    """Join a child that reported or ended; kill it if it lingers (reported but does not exit)."""
    p.join(5.0)
    if p.is_alive():
        p.kill()
        p.join()


#: each sweep thread's worker process and its pipe end (`run_forked`)
_local = threading.local()
_workers: list = []
_workers_lock = threading.Lock()


def _worker(ctx):
    """This thread's live worker (process, pipe end), forked from the server when it has none."""
    w = getattr(_local, "worker", None)
    if w is not None and w[0].is_alive():
        return w
    here, there = ctx.Pipe(duplex=True)
    p = ctx.Process(target=_worker_loop, args=(there,), daemon=True)
    p.start()
    there.close()
    _local.worker = w = (p, here)
    with _workers_lock:
        _workers.append(w)
    return w


def _drop_worker(kill: bool) -> None:
    w = p, conn = _local.worker
    _local.worker = None
    with _workers_lock:
        _workers.remove(w)
    if kill:
        p.kill()
        p.join()
    else:
        reap(p)
    conn.close()


def close_workers() -> None:
    """End every trial worker (after a sweep): each is told to stop, and killed if it lingers."""
    with _workers_lock:
        ws, _workers[:] = list(_workers), []
    for _p, conn in ws:
        try:
            conn.send(None)
        except (OSError, ValueError):
            pass
    for p, conn in ws:
        reap(p)
        conn.close()


def run_forked(t: Trial, fresh: bool = False) -> dict | None:
    """Run the trial in a worker process forked from a server that has planarmp, OMPL and the
    compiled kernels already loaded.  Each sweep thread keeps its worker for trial after trial
    (each run seeds its planner and OMPL's RNG itself, so a run's result does not depend on what
    the process ran before); a crash or a hard timeout ends the worker, the trial is recorded as
    such, and the next trial gets a fresh one.  `fresh`: a worker of its own for this trial.
    Same records as `run_isolated`; falls back to it where forkserver is unavailable."""
    import multiprocessing as mp
    if STOP.is_set():
        return None
    try:
        ctx = mp.get_context("forkserver")
    except ValueError:
        return run_isolated(t)
    ctx.set_forkserver_preload(_PRELOAD)
    t0 = time.perf_counter()
    p, conn = _worker(ctx)
    try:
        conn.send(t)
    except (OSError, ValueError):  # it died between trials: a fresh one takes the trial
        _drop_worker(kill=True)
        p, conn = _worker(ctx)
        conn.send(t)
    rec, ended = await_child(p, conn, t0 + t.hard_timeout(), STOP, close=False)
    wall = time.perf_counter() - t0
    if rec is None and not ended:
        _drop_worker(kill=True)
        if STOP.is_set():
            return None  # interrupted: not a finished trial
        return _record(t, status="timeout", reason=f"killed after the hard timeout of {t.hard_timeout():.0f} s",
                       wall_s=wall)
    if rec is not None:
        rec["wall_s"] = wall
        if fresh:
            conn.send(None)
            _drop_worker(kill=False)
        return rec
    _drop_worker(kill=False)
    code = p.exitcode
    if code == -signal.SIGALRM:
        return _overrun(t, wall)
    why = _killed_by(code) if code is not None and code < 0 else f"worker exited with status {code} before reporting"
    return _record(t, status="crash", reason=why, wall_s=wall)


def _overrun(t: Trial, wall: float) -> dict:
    """The record of a trial whose planner did not return within its time limit (its worker
    was ended by the alarm `planners.bounded` sets)."""
    from ..planners.bounded import overrun_reason
    return _record(t, status="timeout", reason=overrun_reason(t.planner, t.time_limit), wall_s=wall)


def run_isolated(t: Trial) -> dict | None:
    """Run the trial in a fresh Python interpreter with a hard timeout (also usable inside Dask
    workers, whose daemonic processes may not fork children).  A crash, a kill or a timeout
    becomes a failed record with its reason; it never raises."""
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "planarmp.bench.worker"]
    try:
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, start_new_session=True)
    except OSError as exc:
        return _record(t, status="crash", reason=f"could not start the worker: {exc}", wall_s=0.0)
    deadline, data = t0 + t.hard_timeout(), t.to_json()
    while True:
        try:
            out, err = proc.communicate(data, timeout=max(0.0, min(_POLL, deadline - time.perf_counter())))
            break
        except subprocess.TimeoutExpired:
            data = None
            if not STOP.is_set() and time.perf_counter() < deadline:
                continue
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.communicate()
            if STOP.is_set():
                return None
            return _record(t, status="timeout", reason=f"killed after the hard timeout of {t.hard_timeout():.0f} s",
                           wall_s=time.perf_counter() - t0)
    wall = time.perf_counter() - t0
    line = next((ln for ln in reversed(out.splitlines()) if ln.startswith("{")), None)
    if proc.returncode == 0 and line is not None:
        try:
            from .store import from_json
            rec = from_json(json.loads(line))
            rec["wall_s"] = wall
            return rec
        except json.JSONDecodeError:
            pass
    if proc.returncode == -signal.SIGALRM:
        return _overrun(t, wall)
    if proc.returncode < 0:
        why = _killed_by(proc.returncode)
    else:
        last = (err.strip().splitlines() or ["no output"])[-1]
        why = f"worker exited with status {proc.returncode}: {last[:300]}"
    return _record(t, status="crash", reason=why, wall_s=wall)
