"""Jump Point Search against A* (octile) and Dijkstra on 8-connected grids without corner
cutting: the kind seed of maze (2N random obstacles beside a random-walk path), density 0.1
and 0.3, perfect and braided mazes, at 640^2 and 2560^2; start (n-1, 0), goal (0, n-1); median
of 7 interleaved repeats (every algorithm once per round), after a warm-up search.  Every cost
is checked equal across the three.

Writes benchmarks/results/jps.md and docs/figures/jps.png.  Targets: JPS >= 5x faster than
A*-octile on the kind seed and on density 0.1 at 2560^2, faster on density 0.3, and never
more than 1.2x slower on perfect mazes.
Usage: python benchmarks/jps.py [--sizes 640,2560] [--repeats 7]
"""
from __future__ import annotations

import argparse
import os
import platform

import numpy as np

from planarmp.grid.jump_map import JumpPointMap
from planarmp.grid.mazes import make_maze
from planarmp.grid.search import GridSearcher, warmup

HERE = os.path.dirname(os.path.abspath(__file__))
KINDS = ["seed", "density:0.1", "density:0.3", "perfect", "braided"]
ALGS = ["jps", "astar-octile", "dijkstra"]
PREPARED = "jps (prepared map)"  # the map's bit sets prepared once, outside the query's time
PLUS = "jps+ (prepared map)"  # jps+ on a map with jump tables prepared once (their cost: its prep column)
EXTRA = [PREPARED, PLUS]
TARGET = {"seed": ("faster by", 5.0), "density:0.1": ("faster by", 5.0), "density:0.3": ("faster by", 1.0),
          "perfect": ("at most slower by", 1.2)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="640,2560")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--results", default=os.path.join(HERE, "results", "jps.md"))
    ap.add_argument("--figure", default=os.path.join(HERE, "..", "docs", "figures", "jps.png"))
    args = ap.parse_args()
    warmup()
    rows = []
    for n in (int(v) for v in args.sizes.split(",")):
        gs = GridSearcher((n, n))
        for kind in KINDS:
            B = make_maze(n, kind, seed=0)
            s, g = (n - 1, 0), (0, n - 1)
            times = {a: [] for a in ALGS + EXTRA}
            preps = {a: [] for a in ALGS + EXTRA}
            res = {}
            gs.search(B, s, g, "jps", 8)
            plus = JumpPointMap.prepare(B, jump_tables=True)  # ~0.5 s and 105 MB at 2560^2: once per maze
            for _ in range(args.repeats):
                jm = JumpPointMap.prepare(B)
                for a in ALGS + EXTRA:
                    m = {PREPARED: jm, PLUS: plus}.get(a, B)
                    r = gs.search(m, s, g, {PREPARED: "jps", PLUS: "jps+"}.get(a, a), 8)
                    times[a].append(r.time_s)
                    preps[a].append(m.prep_s if a in EXTRA else r.prep_s)
                    res[a] = r
            del plus
            costs = {a: res[a].cost for a in ALGS + EXTRA}
            assert max(costs.values()) - min(costs.values()) < 1e-6 * max(1.0, costs["dijkstra"]), costs
            assert res[PLUS].expansions == res["jps"].expansions  # the same search
            for a in ALGS + EXTRA:
                prep = None if preps[a][0] is None else float(np.median(preps[a]))
                rows.append({"n": n, "kind": kind, "alg": a, "time": float(np.median(times[a])), "prep": prep,
                             "expansions": res[a].expansions, "scanned": res[a].scanned, "cost": res[a].cost})
            print(n, kind, {a: f"{np.median(times[a]) * 1e3:.2f} ms" for a in ALGS + EXTRA}, flush=True)
    lines = ["# Jump Point Search vs A* (octile) vs Dijkstra", "",
             f"`benchmarks/jps.py`: 8-connected, no corner cutting, start (n-1, 0), goal (0, n-1), maze seed 0, "
             f"median of {args.repeats} interleaved repeats, machine {platform.machine()}. Every cost equal across "
             "the three (checked). `expansions` for JPS are jump points; `cells scanned` are the cells its jumps "
             "visited. `prep [ms]`: the bit sets' preparation, part of `jps`'s time (each search prepares "
             f"its own); `{PREPARED}` is the same search given a `JumpPointMap` prepared beforehand (once per "
             f"static map), its time the query's alone and its prep column the map's one-time cost. `{PLUS}` is "
             "JPS+: the same search (the same expansions, checked) with every jump read from jump tables "
             "prepared once per map (prep column: their one-time cost, bit sets included); its `cells scanned` "
             "column counts table reads.", "",
             "| size | maze | algorithm | time [ms] | prep [ms] | expansions | cells scanned | cost | "
             "A*-octile / this |",
             "|---|---|---|---|---|---|---|---|---|"]
    by = {(r["n"], r["kind"], r["alg"]): r for r in rows}
    verdicts = []
    for r in rows:
        ref = by[(r["n"], r["kind"], "astar-octile")]["time"]
        prep = "-" if r["prep"] is None else f"{r['prep'] * 1e3:.2f}"
        lines.append(f"| {r['n']} | {r['kind']} | `{r['alg']}` | {r['time'] * 1e3:.2f} | {prep} | {r['expansions']} | "
                     f"{r['scanned'] if r['scanned'] is not None else '-'} | {r['cost']:.1f} | {ref / r['time']:.2f} |")
        if r["alg"] == "jps" and r["kind"] in TARGET:
            how, x = TARGET[r["kind"]]
            speed = ref / r["time"]
            speed_map = ref / by[(r["n"], r["kind"], PREPARED)]["time"]
            speed_plus = ref / by[(r["n"], r["kind"], PLUS)]["time"]
            big = r["n"] == max(int(v) for v in args.sizes.split(","))
            if how == "faster by" and (big or r["kind"] == "density:0.3"):
                ok = speed >= x if x > 1 else speed > 1
                ok_plus = speed_plus >= x if x > 1 else speed_plus > 1
                verdicts.append(f"| {r['n']} | {r['kind']} | {'>= %gx faster' % x if x > 1 else 'faster'} | "
                                f"{speed:.2f}x | {'met' if ok else 'NOT met'} | {speed_map:.2f}x | "
                                f"{speed_plus:.2f}x: {'met' if ok_plus else 'NOT met'} |")
            elif how == "at most slower by":
                verdicts.append(f"| {r['n']} | {r['kind']} | at most {x}x slower | {speed:.2f}x | "
                                f"{'met' if speed >= 1 / x else 'NOT met'} | {speed_map:.2f}x | "
                                f"{speed_plus:.2f}x: {'met' if speed_plus >= 1 / x else 'NOT met'} |")
    lines += ["", "## Targets", "", "The verdict is on `jps` as a one-off query (its preparation included); the last "
              "two columns are queries on a prepared map (a static map searched many times): `jps`'s, and JPS+'s "
              "with its verdict (its tables' one-time cost is in the table above).", "",
              "| size | maze | target | JPS speed-up over A*-octile | verdict | on a prepared map | JPS+ on a "
              "prepared map |",
              "|---|---|---|---|---|---|---|", *verdicts]
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(text)
    print(text)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sizes = sorted({r["n"] for r in rows})
    fig, axes = plt.subplots(1, len(sizes), figsize=(6 * len(sizes), 4.5), squeeze=False)
    for ax, n in zip(axes[0], sizes):
        x = np.arange(len(KINDS))
        for k, a in enumerate(ALGS + EXTRA):
            ax.bar(x + (k - 2) * 0.16, [by[(n, kd, a)]["time"] * 1e3 for kd in KINDS], 0.16, label=a)
        ax.set_xticks(x)
        ax.set_xticklabels(KINDS, fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("time [ms] (log)")
        ax.set_title(f"{n} x {n}, 8-connected")
        ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.figure), exist_ok=True)
    fig.savefig(args.figure, dpi=110)


if __name__ == "__main__":
    main()
