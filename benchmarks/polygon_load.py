"""Loading a scenario with one large obstacle polygon: the simplicity check, the exact convex
split and everything else `load_scenario` does (start and goal checks included), in process,
after a warm-up load (imports excluded), median of --repeats loads.

Two outlines of n vertices: "ring", a star-shaped polygon with random radii at even angles (its
edges' bounding boxes overlap heavily, the hard case for box-based candidate searches), and
"comb", a rectilinear comb (a floor plan's or a traced parking lot's kind of outline).
Writes benchmarks/results/polygon-load.md.  Targets: 10,000 vertices < 1 s, 100,000 < 10 s.
Usage: python benchmarks/polygon_load.py [--sizes 1000,10000,100000] [--repeats 3]
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time

import numpy as np

from planarmp.scenario.scene import load_scenario

HERE = os.path.dirname(os.path.abspath(__file__))


def ring(n: int) -> np.ndarray:
    rng = np.random.default_rng(n)
    th = np.arange(n) * 2 * np.pi / n
    r = 1 + 0.5 * rng.random(n)
    return np.c_[r * np.cos(th), r * np.sin(th)] * 40 + 50


def comb(n: int) -> np.ndarray:
    """A comb of k = n / 4 teeth standing on a base (4k vertices), counter-clockwise."""
    k = max(1, n // 4)
    w = 80.0 / (2 * k - 1)
    out = [(10.0, 30.0), (10.0 + (2 * k - 1) * w, 30.0)]
    for i in reversed(range(k)):  # the top, right to left: each tooth, then the gap left of it
        x0 = 10.0 + 2 * i * w
        out += [(x0 + w, 90.0), (x0, 90.0)]
        if i:
            out += [(x0, 40.0), (x0 - w, 40.0)]
    return np.array(out)


def scenario_text(P: np.ndarray) -> str:
    verts = ", ".join(f"[{x:.9g}, {y:.9g}]" for x, y in P)
    return (f'format = 1\nname = "big-polygon"\n[workspace]\nbounds = [[0, 100], [0, 100]]\n'
            f'[[obstacle]]\nvertices = [{verts}]\n[robot]\ntype = "car"\nlength = 1.0\nwidth = 0.5\n'
            f'[start]\npose = [2, 2, 0]\n[[goal]]\npose = [98, 98, 0]\n')


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "polygon-load.md"))
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        def path_for(P, name):
            p = os.path.join(tmp, f"{name}.toml")
            with open(p, "w") as f:
                f.write(scenario_text(P))
            return p
        load_scenario(path_for(comb(50), "warm"))  # imports (shapely, the checker's kernels) outside the timings
        for n in map(int, args.sizes.split(",")):
            for kind, make in (("ring", ring), ("comb", comb)):
                P = make(n)
                path = path_for(P, f"{kind}{n}")
                times = []
                for _ in range(args.repeats):
                    t0 = time.perf_counter()
                    sc = load_scenario(path)
                    times.append(time.perf_counter() - t0)
                rows.append((kind, len(P), len(sc.scene.obstacles), statistics.median(times), max(times)))
                print(f"{kind:5s} {len(P):7d} vertices: {len(sc.scene.obstacles):6d} convex parts, "
                      f"load {rows[-1][3]:.3f} s (max {rows[-1][4]:.3f})", flush=True)
    cpu = platform.processor() or platform.machine()
    with open(args.out, "w") as f:
        f.write("# Loading a scenario with one large obstacle polygon\n\n")
        f.write(f"`python benchmarks/polygon_load.py --sizes {args.sizes} --repeats {args.repeats}` "
                f"({os.cpu_count()}-core {cpu}, Python {platform.python_version()}): `load_scenario` of a car "
                f"scenario whose one obstacle has n vertices (simplicity check, exact convex split, start and "
                f"goal checks), median of {args.repeats} loads after a warm-up load.\n\n")
        f.write("| outline | vertices | convex parts | load [s] (median) | slowest [s] |\n|---|---:|---:|---:|---:|\n")
        for kind, n, parts, med, worst in rows:
            f.write(f"| {kind} | {n:,} | {parts:,} | {med:.3f} | {worst:.3f} |\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
