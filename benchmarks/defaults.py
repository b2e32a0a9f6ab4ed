"""Every arm and car planner at its defaults on every shipped arm and car scenario and on the
new scenes under benchmarks/scenes/ (5-8 link arms through a window and among pillars, a car in
a cup, a car through two slots about twice its width): 20 seeds, 30 s each, one
`planarmp bench` run (a fresh process per trial, the same compiled checker on both sides).

Writes benchmarks/results/defaults.md: success, median and IQR of time, median length and
median collision checks per planner and scene, and the speed ratios of the hand planners to
OMPL's measured in the same run.  Usage:
    python benchmarks/defaults.py [--runs 20] [--jobs 2] [--out out/bench-defaults]
"""
from __future__ import annotations

import argparse
import glob
import math
import os
import platform

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
SHIPPED = {"arm": ["seed-arm", "seed-arm5"], "car": ["seed-car", "car-trap", "car-slot"]}
NEW = {"arm": sorted(glob.glob(os.path.join(HERE, "scenes", "arm*.toml"))),
       "car": sorted(glob.glob(os.path.join(HERE, "scenes", "car*.toml")))}
COMMON = ["prm", "rrt", "rrt-connect", "ompl:PRM", "ompl:RRT", "ompl:RRTConnect", "ompl:RRTstar", "ompl:BITstar",
          "ompl:PRMstar"]
PLANNERS = {"arm": COMMON, "car": ["potential"] + COMMON}
RATIOS = [("rrt-connect", "ompl:RRTConnect"), ("prm", "ompl:PRM"), ("rrt", "ompl:RRT")]


def sweep_kind(kind, runs, jobs, out, time_limit):
    return sweep(SHIPPED[kind] + NEW[kind], PLANNERS[kind], runs, jobs, out, time_limit)


def label(scenario: str) -> str:
    return os.path.splitext(os.path.basename(scenario))[0] + ("" if "/" not in scenario else " (new)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", default="out/bench-defaults")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "defaults.md"))
    ap.add_argument("--kinds", default="arm,car", help="robots to re-run; the others' rows are kept from --results")
    args = ap.parse_args()
    kinds = [k for k in ("arm", "car") if k in args.kinds.split(",")]
    recs = []
    for kind in kinds:
        recs += sweep_kind(kind, args.runs, args.jobs, os.path.join(args.out, kind), args.time_limit)
    rerun = {label(s) for k in kinds for s in SHIPPED[k] + NEW[k]}
    kept = kept_rows(args.results, rerun) if len(kinds) < 2 else {}
    lines = ["# Every planner at its defaults", "",
             f"`benchmarks/defaults.py`: {args.runs} seeds per cell, {args.time_limit:g} s limit, one `planarmp bench` "
             f"run per robot (`--jobs {args.jobs}`), machine {platform.machine()} with {os.cpu_count()} cores. "
             "Every OMPL planner uses the compiled checker (the hand planners' kernels). Times exclude kernel "
             "loading (`load_s`). Scenes marked (new) are under `benchmarks/scenes/`." +
             (f" Rows of {', '.join(kinds)} scenes re-run at commit {commit()}; the other rows are kept from the "
              "previous run of this file." if kept else ""), "",
             "| scene | planner | success | median time [s] | IQR time [s] | median length | median checks |",
             "|---|---|---|---|---|---|---|"]
    cells = {}
    for r in recs:
        cells.setdefault((label(r["scenario"]), r["planner"]), []).append(r)
    rows = dict(kept)  # (scene, planner) -> (successes, runs, median time, table row)
    for (sc, pl), rs in cells.items():
        # a run killed at the hard timeout has no planner time: count it at its wall time
        t = np.array([r["time_s"] if np.isfinite(r["time_s"]) else r["wall_s"] for r in rs], float)
        ok = [r for r in rs if r["success"]]
        med = lambda k: float(np.median([r[k] for r in ok])) if ok else math.nan
        rows[sc, pl] = (len(ok), len(rs), float(np.median(t)),
                        f"| {sc} | `{pl}` | {len(ok)}/{len(rs)} | {np.median(t):.4f} | "
                        f"{np.percentile(t, 25):.4f}-{np.percentile(t, 75):.4f} | {med('path_length'):.2f} | "
                        f"{med('collision_checks'):.0f} |")
    below = []
    for (sc, pl), (n_ok, n, _, row) in sorted(rows.items()):
        if n_ok / n < 0.95:
            below.append(f"{pl} on {sc}: {n_ok}/{n}")
        lines.append(row)
    lines += ["", "## Hand-written vs OMPL, same run (ratio of median times; target <= 0.5)", "",
              "| scene | " + " | ".join(f"{h} / {o}" for h, o in RATIOS) + " |", "|---|" + "---|" * len(RATIOS)]
    for sc in sorted({s for s, _ in rows}):
        row = []
        for h, o in RATIOS:
            a, b = rows.get((sc, h)), rows.get((sc, o))
            row.append(f"{a[2] / b[2]:.2f}" if a and b else "-")
        lines.append(f"| {sc} | " + " | ".join(row) + " |")
    lines += ["", "Cells below 95% success: " + ("; ".join(below) if below else "none") + "."]
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(text)
    print(text)


def kept_rows(path: str, rerun: set[str]) -> dict:
    """The rows of an existing results file for scenes not in `rerun`, keyed as `main` keys its
    own: (scene, planner) -> (successes, runs, median time, the row's text)."""
    out = {}
    if not os.path.exists(path):
        return out
    with open(path) as f:
        for line in f:
            cols = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cols) != 7 or not cols[1].startswith("`") or cols[0] in rerun:
                continue
            n_ok, n = (int(x) for x in cols[2].split("/"))
            out[cols[0], cols[1].strip("`")] = (n_ok, n, float(cols[3]), line.rstrip("\n"))
    return out


def commit() -> str:
    import subprocess
    r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True)
    return r.stdout.strip() or "unknown"


if __name__ == "__main__":
    main()
