"""Benchmarks from Python: `planarmp.bench(...)` runs a `planarmp bench` sweep and returns its
runs as a pandas DataFrame; `planarmp.load_bench(dir)` reads a sweep's directory."""
from __future__ import annotations

import os
import re
import tempfile
from typing import Any, Iterable

from ..errors import PlannerError


def _pandas():
    try:
        import pandas
    except ImportError:
        raise PlannerError("planarmp.bench and planarmp.load_bench return a pandas DataFrame: "
                           "pip install 'planarmp[pandas]'") from None
    return pandas


def load_bench(directory: str):
    """A sweep's runs (`runs.jsonl`) as a DataFrame, one row a run: scenario, goal_index,
    planner, params, run, seed, status, success, reason, time_s [s], path_length,
    collision_checks, motion_checks, nodes, cusps, ... (the record's fields)."""
    pd = _pandas()
    from .store import RunStore
    from .trial import FIELDS
    path = os.path.join(str(directory), "runs.jsonl")
    if not os.path.exists(path):
        raise PlannerError(f"{directory}: no runs.jsonl (not a `planarmp bench` directory)")
    records = RunStore(path).load()
    cols = [f for f in FIELDS if f != "key"]
    return pd.DataFrame([{k: r.get(k) for k in cols} for r in records], columns=cols)


def bench(scenarios, planners: Iterable[str] | str, *, runs: int = 20, time_limit: float = 10.0, jobs: int = 1,
          seed: int = 0, params: dict[str, dict[str, Any]] | None = None, out: str | None = None,
          goal: int | None = None, warm_run: bool = False, fresh_process: bool = False):
    """Run every planner on every scenario (shipped names, TOML paths or `Scenario` objects)
    `runs` times with seeds seed.. seed + runs - 1, as `planarmp bench` does (each trial in a
    worker process, one-time loading outside the timers), and return the runs as a DataFrame
    (`load_bench`).  `params`: {planner: {parameter: value}}; `out`: also keep the usual
    directory there (else a temporary one).  Raises PlannerError (one line) for a bad request;
    on Ctrl-C the finished runs stay in `out` and KeyboardInterrupt is raised."""
    _pandas()
    from ..cli.main import build_parser
    from ..scenario.scene import Scenario
    if isinstance(scenarios, (str, Scenario)):
        scenarios = [scenarios]
    planners = [planners] if isinstance(planners, str) else list(planners)
    with tempfile.TemporaryDirectory(prefix="planarmp-bench-") as tmp:
        names, shown = [], {}
        for sc in scenarios:
            if isinstance(sc, Scenario):
                safe = re.sub(r"[^A-Za-z0-9_.-]", "_", sc.name) or "scenario"
                path = os.path.join(tmp, f"{safe}.toml")
                with open(path, "w", encoding="utf-8") as f:
                    f.write(sc.to_toml())
                names.append(path)
                shown[path] = sc.name
            else:
                names.append(str(sc))
        where = out if out is not None else os.path.join(tmp, "out")
        argv = ["bench", *names, "--planners", ",".join(planners), "--runs", str(runs), "--seed", str(seed),
                "--time-limit", str(time_limit), "--jobs", str(jobs), "--out", where, "--quiet"]
        if out is not None and os.path.exists(os.path.join(out, "runs.jsonl")):
            argv.append("--resume")
        for planner, values in (params or {}).items():
            for k, v in values.items():
                argv += ["--param", f"{planner}.{k}={v}"]
        if goal is not None:
            argv += ["--goal", str(goal)]
        argv += ["--warm-run"] * warm_run + ["--fresh-process"] * fresh_process
        args = build_parser().parse_args(argv)
        status = args.fn(args)
        if status == 130:
            raise KeyboardInterrupt
        df = load_bench(where)
        df["scenario"] = df["scenario"].replace(shown)  # a Scenario object's runs under its name
        return df
