"""OMPL's benchmark log format, for hand-written and OMPL planners alike, and the SQLite db
that `ompl.tools.readBenchmarkLog` builds from it (the file Planner Arena opens).

One log per experiment (scenario and goal); every planner configuration is one planner block
with its runs.  Status values use OMPL's enum (Exact solution, Timeout, Crash, ...)."""
from __future__ import annotations

import contextlib
import datetime
import io
import math
import os
import platform
import socket

STATUS = ["Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
          "Approximate solution", "Exact solution", "Crash", "Unknown status"]
_CODE = {"exact": 6, "failed": 4, "timeout": 4, "crash": 7, "error": 0}

RUN_PROPS = [("time", "REAL", lambda r: r["time_s"]),
             ("solved", "BOOLEAN", lambda r: int(bool(r["success"]))),
             ("approximate solution", "BOOLEAN", lambda r: 0),
             ("correct solution", "BOOLEAN", lambda r: int(bool(r["success"]))),
             ("status", "ENUM", lambda r: _CODE.get(r["status"], 0)),
             ("solution length", "REAL", lambda r: r["path_length"] if r["success"] else math.nan),
             ("graph states", "INTEGER", lambda r: r.get("nodes")),
             ("collision checks", "INTEGER", lambda r: r.get("collision_checks")),
             ("motion checks", "INTEGER", lambda r: r.get("motion_checks")),
             ("control switches", "INTEGER", lambda r: r.get("switches")),
             ("seed", "INTEGER", lambda r: r["seed"]),
             ("wall time", "REAL", lambda r: r.get("wall_s"))]


def planner_label(rec: dict) -> str:
    """Planner configuration name: the planner, with its overridden parameters if any."""
    p = rec.get("params") or {}
    return rec["planner"] if not p else rec["planner"] + "[" + ",".join(f"{k}={p[k]}" for k in sorted(p)) + "]"


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return str(v)


def write_log(path: str, experiment: str, records: list[dict], time_limit: float, setup: str,
              progress: bool = False) -> None:
    """Write one experiment's log (records of one scenario and goal); `progress`: with each
    run's best cost over time (`bench.progress`)."""
    by_planner: dict[str, list[dict]] = {}
    for r in sorted(records, key=lambda r: (planner_label(r), r["run"])):
        by_planner.setdefault(planner_label(r), []).append(r)
    runs = max((len(v) for v in by_planner.values()), default=0)
    total = sum((r.get("wall_s") or 0.0) for r in records if isinstance(r.get("wall_s"), (int, float))
                and not math.isnan(r.get("wall_s")))
    L = ["planarmp version 0.1.0", f"Experiment {experiment.replace(' ', '_')}", "0 experiment properties",
         f"Running on {socket.gethostname() or 'unknown'}",
         f"Starting at {datetime.datetime.now().strftime('%Y-%m-%d %H:%M:%S')}",
         "<<<|", setup.rstrip(), "|>>>", "<<<|", f"{platform.platform()} {platform.processor()}".strip(), "|>>>",
         "0 is the random seed", f"{time_limit:g} seconds per run", "0 MB per run", f"{runs} runs per planner",
         f"{total:.6f} seconds spent to collect the data", "1 enum type", "status|" + "|".join(STATUS),
         f"{len(by_planner)} planners"]
    for name, rs in by_planner.items():
        params = rs[0].get("params") or {}
        L.append(name)
        L.append(f"{len(params)} common properties")
        L += [f"{k} = {params[k]}" for k in sorted(params)]
        L.append(f"{len(RUN_PROPS)} properties for each run")
        L += [f"{n} {t}" for n, t, _ in RUN_PROPS]
        L.append(f"{len(rs)} runs")
        L += ["".join(_fmt(f(r)) + "; " for _, _, f in RUN_PROPS) for r in rs]
        if progress:
            from .progress import log_lines
            L += log_lines(rs, time_limit)
        L.append(".")
    _atomic_write(path, "\n".join(L) + "\n")


def build_db(db_path: str, logs: list[str]) -> None:
    """results.db from the logs with OMPL's own parser (written to a temporary file first)."""
    from ompl.tools import readBenchmarkLog
    tmp = db_path + ".tmp"
    if os.path.exists(tmp):
        os.remove(tmp)
    with contextlib.redirect_stdout(io.StringIO()):
        readBenchmarkLog(tmp, logs, False)
    os.replace(tmp, db_path)


def _atomic_write(path: str, text: str) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
