"""OMPL's kinematic-chain benchmark (demos/KinematicChainBenchmark.cpp) in planarmp: hand-written
and OMPL planners on the same compiled checker, one `planarmp bench` sweep per chain length.

    python benchmarks/kinematic_chain.py [--links 5,10,15,20] [--runs 20] [--time-limit 60]
                                         [--jobs 2] [--planners rrt-connect,ompl:KPIECE1,...|all]

The scenarios are what `planarmp scenarios --make kinematic-chain --links N` writes (the demo's
horn, links 1/N, self-collision on, its start and goal).  Default planners: planarmp's tree and
roadmap planners and the demo's own set as far as the wheel has it (KPIECE1, RRT, PRM; EST, STRIDE
are not in the ompl 2.0.1 wheel) plus RRTConnect and the KPIECE family; `--planners all` runs
every arm planner registered.  A planner solving fewer than --drop-below of its runs at one N
is not run at the larger ones (it is marked "not run").  Writes benchmarks/results/kinematic-chain.md (success, median time,
median length, median collision checks per N and planner; each hand tree planner against the fastest
OMPL planner that solves in at least 95% of runs) and docs/figures/kinematic-chain.gif (the chain
of the largest N along a hand rrt-connect path).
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
ROOT = os.path.dirname(HERE)
PLANNERS = ["rrt-connect", "kpiece", "rrt", "prm", "ompl:RRTConnect", "ompl:KPIECE1", "ompl:BKPIECE1", "ompl:LBKPIECE1",
            "ompl:RRT", "ompl:PRM"]


def _median(rs, key):
    vals = [r[key] for r in rs if r.get("success") and r.get(key) is not None]
    return float(np.median(vals)) if vals else math.nan


def _versus(cells: dict, planners: list[str], n: int, hand_name: str) -> str:
    """One line: a hand planner's success and median time at N against the fastest OMPL planner
    that solves at least 95% of its runs there."""
    hand = cells.get((n, hand_name), [])
    if not hand:
        return f"- N = {n}: hand {hand_name} not run."
    rate = sum(r["success"] for r in hand) / len(hand)
    t_hand = _median(hand, "time_s")
    omplers = [(p, _median(cells[(n, p)], "time_s")) for p in planners if p.startswith("ompl")
               and (n, p) in cells and sum(r["success"] for r in cells[(n, p)]) >= 0.95 * len(cells[(n, p)])]
    omplers = [(p, t) for p, t in omplers if math.isfinite(t)]
    head = f"- N = {n}: hand {hand_name} solves {rate:.0%} of runs, median {t_hand:.3g} s"
    if not omplers:
        return head + "; no OMPL planner solves >= 95% of runs."
    p, t = min(omplers, key=lambda x: x[1])
    return (head + f"; the fastest OMPL planner solving >= 95% is {p} at {t:.3g} s: the hand planner is "
            f"{t / t_hand:.1f}x as fast.")


def _animate(scenario: str, path: dict, out: str) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    from planarmp.scenario.scene import load_scenario
    from planarmp.viz import draw_robot, draw_scene
    sc = load_scenario(scenario)
    Q = np.asarray(path["states"], float)
    # about 60 frames, evenly along the path's joint-space length
    D = _dense(sc.robot, Q, 60)
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    writer = PillowWriter(fps=15)
    with writer.saving(fig, out, dpi=70):
        for q in D:
            ax.clear()
            draw_scene(ax, sc.scene)
            ax.set_xlim(-1.1, 1.1)
            ax.set_ylim(-1.1, 1.1)
            draw_robot(ax, sc.robot, sc.goals[0].state, color="tab:red", alpha=0.3, lw=1.0)
            draw_robot(ax, sc.robot, q, color="k", lw=1.5)
            ax.set_title(f"{sc.name}: hand rrt-connect", fontsize=9)
            writer.grab_frame()
    plt.close(fig)


def _dense(robot, Q, frames):
    seg = robot.distance(Q[:-1], Q[1:])
    s = np.concatenate([[0.0], np.cumsum(seg)])
    out = []
    for t in np.linspace(0.0, s[-1], frames):
        k = min(int(np.searchsorted(s, t, side="right")) - 1, len(seg) - 1)
        f = 0.0 if seg[k] == 0 else (t - s[k]) / seg[k]
        out.append(robot.interpolate(Q[k], Q[k + 1], f))
    return np.array(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--links", default="5,10,15,20")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--planners", default=",".join(PLANNERS), help="comma-separated, or 'all' (every arm planner)")
    ap.add_argument("--drop-below", type=float, default=0.25,
                    help="a planner solving fewer than this share of runs at one N is not run at larger N")
    ap.add_argument("--out", default="out/bench-kinematic-chain")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "kinematic-chain.md"))
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")

    from planarmp.planners import planners as registry
    from planarmp.scenario.kinematic_chain import scenario_toml
    if args.planners == "all":
        planners = [n for n, s in registry().items() if "arm" in s.robots and not n.startswith("test:")]
    else:
        planners = args.planners.split(",")
    links = [int(v) for v in args.links.split(",")]
    os.makedirs(os.path.join(args.out, "scenarios"), exist_ok=True)
    cells: dict = {}
    scen_of = {}
    dropped: dict = {}  # planner -> (N, successes, runs) where it fell below --drop-below
    for n in sorted(links):
        path = os.path.join(args.out, "scenarios", f"kinematic-chain-{n}.toml")
        with open(path, "w") as f:
            f.write(scenario_toml(n))
        scen_of[n] = path
        alive = [p for p in planners if p not in dropped]
        if not alive:
            break
        recs = sweep([path], alive, args.runs, args.jobs, os.path.join(args.out, f"bench-{n}"), args.time_limit,
                     extra=["--paths", "on"])
        for r in recs:
            cells.setdefault((n, r["planner"]), []).append(r)
        for p in alive:
            rs = cells.get((n, p), [])
            ok = sum(r["success"] for r in rs)
            if rs and ok < args.drop_below * len(rs) and n < max(links):
                dropped[p] = (n, ok, len(rs))
        print(f"kinematic-chain-{n}: {len(recs)} runs", flush=True)
    lines = ["# OMPL's kinematic-chain benchmark", "",
             f"Reproduce: `python benchmarks/kinematic_chain.py --links {args.links} --runs {args.runs} "
             f"--time-limit {args.time_limit:g} --jobs {args.jobs} --planners {args.planners}`. "
             f"Machine: {platform.machine()}, {os.cpu_count()} cores. The scenarios are "
             "`planarmp scenarios --make kinematic-chain --links N` (the demo's horn, links 1/N, self-collision "
             "on); every planner checks with planarmp's compiled checker (certified motions), every returned path is "
             "re-verified, times exclude kernel loading. Each cell: successes / runs, median time of the successful "
             "runs, median path length (joint space, L1 over wrapped joint differences), median collision checks.",
             "", "| planner | " + " | ".join(f"N = {n}" for n in links) + " |", "|---|" + "---|" * len(links)]
    for p in planners:
        row = [p]
        for n in links:
            rs = cells.get((n, p), [])
            ok = sum(r["success"] for r in rs)
            if not rs and p in dropped:
                row.append("not run")
                continue
            row.append(f"{ok}/{len(rs)}, {_median(rs, 'time_s'):.3g} s, {_median(rs, 'path_length'):.2f}, "
                       f"{_median(rs, 'collision_checks'):.3g} checks" if ok else f"0/{len(rs)}")
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    if dropped:
        lines += ["Not run at larger N (below --drop-below " + f"{args.drop_below:g} of runs solved): " +
                  "; ".join(f"{p} ({ok}/{k} at N = {n})" for p, (n, ok, k) in dropped.items()) + ".", ""]
    for hand_name in ("rrt-connect", "kpiece"):
        for n in links:
            lines.append(_versus(cells, planners, n, hand_name))
        lines.append("")
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    big = max(links)
    good = [r for r in cells.get((big, "rrt-connect"), []) if r["success"] and "path" in r]
    if good:
        _animate(scen_of[big], min(good, key=lambda r: r["path_length"])["path"],
                 os.path.join(ROOT, "docs", "figures", "kinematic-chain.gif"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
