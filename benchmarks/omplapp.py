"""OMPL.app's planar problems, imported (`planarmp import omplapp`) and solved by every planner
that plans their robot, hand-written and OMPL's, at each problem file's own time limit.

OMPL's planners run twice: on the compiled checker the hand planners use (the same-checker
comparison) and with `checker=fcl` (python-fcl on the imported polygons: OMPL.app's own way of
checking, through FCL).  One `planarmp bench` sweep per problem (a fresh process per trial,
every returned path re-verified).  Writes benchmarks/results/omplapp.md (success, median time,
median length per problem and planner; hand rrt-connect / ompl:RRTConnect time ratios) and a
figure per problem (benchmarks/results/omplapp/NAME.png: seed 0 of the first planner).
Usage:
    python benchmarks/omplapp.py DIR [--runs 20] [--jobs 2] [--out out/bench-omplapp] [--max-time S]
DIR holds OMPL.app's resources/2D (the .cfg, .dae and .path files).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import sys

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEMS = ["Maze_planar", "BugTrap_planar", "RandomPolygons_planar", "Barriers", "UniqueSolutionMaze", "Maze_kcar"]
HOLONOMIC = ["rrt-connect", "rrt", "kpiece", "prm", "ompl:RRTConnect", "ompl:RRT", "ompl:KPIECE1", "ompl:PRM",
             "ompl:RRTConnect[checker=fcl]", "ompl:KPIECE1[checker=fcl]"]
CARLIKE = ["hybrid-astar", "rrt", "prm", "ompl:RRTConnect", "ompl:RRT", "ompl:KPIECE1",
           "ompl:RRTConnect[checker=fcl]"]


def _median(vals):
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    return float(np.median(vals)) if vals else math.nan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="out/bench-omplapp")
    ap.add_argument("--max-time", type=float, default=math.inf, help="cap every problem's time limit (s)")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "omplapp.md"))
    args = ap.parse_args()
    sys.path.insert(0, os.path.dirname(HERE))
    from planarmp.scenario.omplapp import import_problem, read_cfg, read_path
    from planarmp.scenario.scene import parse_scenario
    from planarmp.validity.batch import BatchChecker
    os.makedirs(os.path.join(args.out, "scenes"), exist_ok=True)
    rows, notes, ratios = [], [], []
    for name in PROBLEMS:
        cfg_path = os.path.join(args.dir, f"{name}.cfg")
        cfg = read_cfg(cfg_path)
        toml, report = import_problem(cfg_path)
        scene_file = os.path.join(args.out, "scenes", f"{name}.toml")
        with open(scene_file, "w") as f:
            f.write(toml)
        sc = parse_scenario(toml, name)
        ref = os.path.join(args.dir, f"{name}.path")
        if os.path.exists(ref):
            Q = read_path(ref)
            free = int(BatchChecker(sc.robot, sc.scene).valid_mask(Q).sum())
            report += f"; reference path: {free} of {len(Q)} waypoints free"
        notes.append(f"- {name}: {report}")
        limit = min(cfg["time_limit"] or 20.0, args.max_time)
        planners = CARLIKE if sc.robot.kind == "carlike" else HOLONOMIC
        recs = sweep([scene_file], planners, args.runs, args.jobs, os.path.join(args.out, name), limit)
        cells: dict = {}
        for r in recs:
            cells.setdefault(_label(r), []).append(r)
        med_time = {}
        for planner in planners:
            rs = cells.get(planner, [])
            ok = [r for r in rs if r.get("success")]
            med_time[planner] = _median([r.get("time_s") for r in ok])
            rows.append((name, f"{limit:g}", planner, f"{len(ok)}/{len(rs)}", med_time[planner],
                         _median([r.get("path_length") for r in ok])))
        if sc.robot.kind != "carlike":
            ratios.append((name, med_time["rrt-connect"] / med_time["ompl:RRTConnect"],
                           med_time["rrt-connect"] / med_time["ompl:RRTConnect[checker=fcl]"]))
        _figure(sc, planners[0], limit, os.path.join(HERE, "results", "omplapp", f"{name}.png"))
        print(f"{name}: done", flush=True)
    import planarmp
    lines = ["# OMPL.app's planar problems", "",
             f"`python benchmarks/omplapp.py DIR --runs {args.runs} --jobs {args.jobs}"
             f"{f' --max-time {args.max_time:g}' if math.isfinite(args.max_time) else ''}` (DIR: OMPL.app's "
             f"resources/2D), {os.cpu_count()} cores of {_cpu()}, Python {platform.python_version()}, planarmp "
             f"{planarmp.__version__}. Each problem at its own file's time limit"
             f"{f' (capped at {args.max_time:g} s)' if math.isfinite(args.max_time) else ''}; "
             "a fresh process per trial; times exclude loading; every returned path re-verified densely. "
             "`[checker=fcl]`: the same OMPL planner checking with python-fcl on the imported polygons.", "",
             "Imported:", *notes, "",
             "| problem | limit [s] | planner | success | median time [s] | median length |",
             "|---|---:|---|---:|---:|---:|"]
    for name, limit, planner, succ, t, L in rows:
        lines.append(f"| {name} | {limit} | {planner} | {succ} | {t:.4f} | {L:.1f} |")
    lines += ["", "Hand `rrt-connect` median time over `ompl:RRTConnect`'s (same compiled checker) and over "
              "`ompl:RRTConnect[checker=fcl]`'s:", "", "| problem | vs compiled | vs fcl |", "|---|---:|---:|"]
    for name, a, b in ratios:
        lines.append(f"| {name} | {a:.2f} | {b:.3f} |")
    with open(args.results, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def _label(r: dict) -> str:
    """The planner as --planners names it: NAME, or NAME[key=value,...] for a configuration."""
    p = r.get("params") or {}
    return r["planner"] + (f"[{','.join(f'{k}={v}' for k, v in sorted(p.items()))}]" if p else "")


def _figure(sc, planner: str, limit: float, out: str) -> None:
    import planarmp
    from planarmp.viz import plot_result
    os.makedirs(os.path.dirname(out), exist_ok=True)
    res = planarmp.plan(sc, planner=planner, seed=0, time_limit=limit)
    if res.success:
        plot_result(sc, res, out)


if __name__ == "__main__":
    main()
