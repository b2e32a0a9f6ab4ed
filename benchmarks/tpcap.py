"""The TPCAP parking cases (Trajectory Planning Competition for Automated Parking): every
car-like planner on every case, TPCAP's own car (rear-axle poses), one `planarmp bench` sweep.

    python benchmarks/tpcap.py DIR_WITH_CaseN.csv [--runs 10] [--time-limit 30] [--jobs 2]
                               [--planners hybrid-astar,prm,ompl:RRTConnect,...]

The cases are not shipped (their licence is not planarmp's): give the directory of `CaseN.csv`
files.  Each is imported with `planarmp import tpcap`.  Writes benchmarks/results/tpcap.md
(success, median time, median length, median cusps per case and planner, and hybrid-astar's
length against the shortest path any planner found on the case), a figure per case in
benchmarks/results/tpcap/ (hybrid-astar's path: forward and reverse in two colours, cusps marked)
and one overview sheet, docs/figures/tpcap-overview.png.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import re
import sys

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PLANNERS = ["hybrid-astar", "prm", "rrt", "ompl:RRTConnect", "ompl:RRT", "ompl:PRM"]


def _median(rs, key):
    vals = [r[key] for r in rs if r.get(key) is not None and r.get("success")]
    return float(np.median(vals)) if vals else math.nan


def _draw(ax, sc, path):
    """The case, and the path with forward (blue) and reverse (orange) driving, cusps marked."""
    from planarmp.viz import draw_scene
    draw_scene(ax, sc.scene)
    robot = sc.robot
    for q, c in ((sc.start, "tab:green"), (sc.goals[0].state, "tab:red")):
        B = robot.body(np.asarray(q)[None])[0]
        ax.fill(B[:, 0], B[:, 1], fc="none", ec=c, lw=1.2)
    if path is None:
        ax.set_title(f"{sc.name}: no path", fontsize=8)
        return
    D = np.asarray(path["dense_states"])
    d = D[1:, :2] - D[:-1, :2]
    along = d[:, 0] * np.cos(D[:-1, 2]) + d[:, 1] * np.sin(D[:-1, 2])
    sign = np.sign(along)
    for k in range(len(d)):
        ax.plot(D[k:k + 2, 0], D[k:k + 2, 1], color="tab:blue" if sign[k] >= 0 else "tab:orange", lw=1.4)
    moving = sign[np.abs(along) > 1e-9]
    idx = np.flatnonzero(np.abs(along) > 1e-9)
    cusp = idx[1:][moving[1:] != moving[:-1]]
    ax.plot(D[cusp, 0], D[cusp, 1], "kx", ms=5)
    ax.set_title(f"{sc.name}: {len(cusp)} cusps", fontsize=8)


def _recorded(out: str) -> list[dict]:
    """The runs on record in a sweep's --out directory (both of its sweeps)."""
    import json
    recs = []
    for part in ("bench-lattice", "bench-sampling"):
        path = os.path.join(out, part, "runs.jsonl")
        if os.path.exists(path):
            with open(path) as f:
                recs += [json.loads(line) for line in f if line.strip()]
    return recs


#: hybrid-astar's settings for the path table: shortest paths (its defaults, with TPCAP's drive
#: limits, weigh cusps by their time and choose between paths by their trajectories)
LENGTH_FIRST = ["--param", "hybrid-astar.for_time=false", "--param", "hybrid-astar.switch_cost=1",
                "--param", "hybrid-astar.steer_cost=0.1"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", help="a directory of TPCAP CaseN.csv files")
    ap.add_argument("--runs", type=int, default=10, help="seeds per case for hybrid-astar (deterministic: one "
                                                         "search, timed again per seed)")
    ap.add_argument("--sampling-runs", type=int, default=10, help="seeds per case for the sampling planners")
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--out", default="out/bench-tpcap")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "tpcap.md"))
    ap.add_argument("--also", action="append", default=[], metavar="OUT",
                    help="another sweep's --out over the same cases: its runs join the table, and its planners "
                         "are not run again (repeatable)")
    ap.add_argument("--also-jobs", default="1", help="the --jobs of the --also sweeps (for the table's note)")
    ap.add_argument("--table-only", action="store_true", help="run nothing: the table from the runs on record")
    ap.add_argument("--trajectory", action="store_true",
                    help="trajectories instead (benchmarks/tpcap_trajectory.py): --runs seeds in this process, "
                         "--planners default hybrid-astar")
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from planarmp.scenario.scene import load_scenario
    from planarmp.scenario.tpcap import import_case
    files = sorted((f for f in os.listdir(args.cases) if re.fullmatch(r"Case\d+\.csv", f)),
                   key=lambda f: int(re.findall(r"\d+", f)[0]))
    if not files:
        sys.exit(f"{args.cases}: no CaseN.csv files")
    scen_dir = os.path.join(args.out, "scenarios")
    os.makedirs(scen_dir, exist_ok=True)
    if args.trajectory:
        import tpcap_trajectory

        from planarmp.scenario.scene import parse_scenario
        scenarios = {}
        for f in files:
            name = f[:-4]
            toml, _ = import_case(os.path.join(args.cases, f))
            scenarios[name] = parse_scenario(toml, name)
        planners = args.planners.split(",") if args.planners != ",".join(PLANNERS) else ["hybrid-astar"]
        tpcap_trajectory.run(scenarios, planners, args.runs, args.time_limit,
                             os.path.join(HERE, "results", "tpcap-trajectory.md"),
                             os.path.join(HERE, "results", "tpcap-trajectory"))
        return 0
    scenarios = []
    for f in files:
        toml, report = import_case(os.path.join(args.cases, f))
        path = os.path.join(scen_dir, f.replace(".csv", ".toml"))
        with open(path, "w") as fh:
            fh.write(toml)
        scenarios.append(path)
        print(f"{f}: {report}", flush=True)
    planners = args.planners.split(",")
    recs = []
    for out in args.also:
        recs += _recorded(out)
    elsewhere = {r["planner"] for r in recs}
    lattice = [p for p in planners if p == "hybrid-astar" and p not in elsewhere]
    sampling = [p for p in planners if p != "hybrid-astar" and p not in elsewhere]
    if args.table_only:  # a planner swept again elsewhere: those runs, not --out's older ones
        recs += [r for r in _recorded(args.out) if r["planner"] not in elsewhere]
    else:
        if lattice:
            recs += sweep(scenarios, lattice, args.runs, args.jobs, os.path.join(args.out, "bench-lattice"),
                          args.time_limit, extra=["--paths", "on", *LENGTH_FIRST])
        if sampling:
            recs += sweep(scenarios, sampling, args.sampling_runs, args.jobs,
                          os.path.join(args.out, "bench-sampling"), args.time_limit, extra=["--paths", "on"])
    recs = [r for r in recs if r["planner"] in planners]
    # the last record of each (case, planner, run): an --out reused with other settings or another
    # planarmp keeps its older runs under other keys, which must not mix into this table
    last = {(r["scenario"], r["planner"], r["run"]): r for r in recs}
    cells: dict = {}
    for r in last.values():
        cells.setdefault((os.path.basename(r["scenario"]).replace(".toml", ""), r["planner"]), []).append(r)
    cases = [os.path.basename(s).replace(".toml", "") for s in scenarios]
    also = sorted({r["planner"] for r in recs} & elsewhere)
    lines = ["# TPCAP parking cases", "",
             f"Reproduce: `python benchmarks/tpcap.py DIR --runs {args.runs} --sampling-runs {args.sampling_runs} "
             f"--time-limit {args.time_limit:g} "
             f"--jobs {args.jobs} --planners {args.planners}` (DIR: the 20 `CaseN.csv` of the public TPCAP set)" +
             (f"; {', '.join(also)} ran in sweeps of their own with the same settings, `--planners NAME --out OUT "
              f"--jobs {args.also_jobs}`, joined with `--also OUT`" if also else "") + ". "
             f"Machine: {platform.machine()}, {os.cpu_count()} cores. TPCAP's car (length 4.689, width 1.942, "
             "rear-axle pose point, turning radius 2.8 / tan 0.75), Reeds-Shepp; every planner on the compiled "
             "checker, every returned path re-verified along its curves; times exclude kernel loading. "
             f"hybrid-astar with its length-first settings (`{' '.join(LENGTH_FIRST[1::2])}`; its defaults plan "
             "for drive time with TPCAP's limits: benchmarks/results/tpcap-trajectory.md).", ""]
    best = {case: min((r["path_length"] for p in planners for r in cells.get((case, p), []) if r["success"]),
                      default=math.nan) for case in cases}
    lines += ["| planner | runs parked | cases parked in every run / in any | median time [s] | "
              "median length / the case's shortest | median cusps |", "|---|---|---|---:|---:|---:|"]
    for p in planners:
        rs = [r for case in cases for r in cells.get((case, p), [])]
        ok = [r for r in rs if r["success"]]
        every = sum(1 for c in cases if cells.get((c, p)) and all(r["success"] for r in cells[(c, p)]))
        anyc = sum(1 for c in cases if any(r["success"] for r in cells.get((c, p), [])))
        ratio = [r["path_length"] / best[os.path.basename(r["scenario"]).replace(".toml", "")] for r in ok]
        lines.append(f"| {p} | {len(ok)}/{len(rs)} | {every} / {anyc} | {_median(ok, 'time_s'):.2f} | "
                     f"{float(np.median(ratio)) if ratio else math.nan:.2f} | {_median(ok, 'cusps'):.0f} |")
    summary = {p: [0, 0] for p in planners}
    sheet_paths = {}
    for group in range(0, len(planners), 6):  # per-case tables, six planners each
        cols = planners[group:group + 6]
        lines += ["", "| case | " + " | ".join(cols) + " | shortest | hybrid-astar / shortest |",
                  "|---|" + "---|" * (len(cols) + 2)]
        for case in cases:
            row = [case]
            for p in cols:
                rs = cells.get((case, p), [])
                ok = sum(r["success"] for r in rs)
                summary[p][0] += ok == len(rs) and len(rs) > 0
                summary[p][1] += ok > 0
                row.append(f"{ok}/{len(rs)}, {_median(rs, 'time_s'):.2f} s, {_median(rs, 'path_length'):.1f} m, "
                           f"{_median(rs, 'cusps'):.0f} cusps" if ok else f"0/{len(rs)}")
            ha = _median(cells.get((case, "hybrid-astar"), []), "path_length")
            row += [f"{best[case]:.2f}",
                    f"{ha / best[case]:.3f}" if math.isfinite(ha) and math.isfinite(best[case]) else "-"]
            lines.append("| " + " | ".join(row) + " |")
    for case in cases:
        good = [r for r in cells.get((case, "hybrid-astar"), []) if r["success"] and "path" in r]
        sheet_paths[case] = min(good, key=lambda r: r["path_length"])["path"] if good else None
    lines += ["", f"Cases parked (of {len(cases)}), in every run and in at least one run: " +
              "; ".join(f"{p} {a} and {b}" for p, (a, b) in summary.items()) + "."]
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if "hybrid-astar" not in planners:  # the figures draw hybrid-astar's paths
        return 0
    fig_dir = os.path.join(HERE, "results", "tpcap")
    os.makedirs(fig_dir, exist_ok=True)
    n = len(cases)
    cols = 5
    sheet, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(3 * cols, 3 * ((n + cols - 1) // cols)))
    for ax in np.ravel(axes)[n:]:
        ax.axis("off")
    for case, ax, scen in zip(cases, np.ravel(axes), scenarios):
        sc = load_scenario(scen)
        _draw(ax, sc, sheet_paths[case])
        ax.set_xticks([])
        ax.set_yticks([])
        fig, one = plt.subplots(figsize=(6, 6))
        _draw(one, sc, sheet_paths[case])
        fig.savefig(os.path.join(fig_dir, f"{case}.png"), dpi=90, bbox_inches="tight")
        plt.close(fig)
    sheet.tight_layout()
    sheet.savefig(os.path.join(ROOT, "docs", "figures", "tpcap-overview.png"), dpi=80)
    return 0


if __name__ == "__main__":
    sys.exit(main())
