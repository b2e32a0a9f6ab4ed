"""Grid search speed: planarmp's numba A*/Dijkstra against the same algorithm in C -O3 and a
tuned pure-Python heapq version, on the same grids, medians of interleaved repeats.

Grids: density:0.3 mazes (30% blocked, a random-walk start-goal path kept free), 8-connected,
at 640^2 and 2560^2.  Checks that all three return the same optimal cost (and numba and C the
same expansions).  Targets: numba within 1.25x of C, and >= 10x faster than pure Python.
Writes benchmarks/results/grid-speed.md (--results).
Usage: python benchmarks/grid.py [--sizes 640,2560] [--repeats 5] [--python-repeats 3]
"""
import argparse
import ctypes
import heapq
import math
import os
import platform
import shutil
import subprocess
import tempfile
import time

import numpy as np

from planarmp.grid._order import OPEN, cell_records
from planarmp.grid.mazes import make_maze
from planarmp.grid.search import GridSearcher, warmup

HERE = os.path.dirname(os.path.abspath(__file__))
ALGS = [("dijkstra", 0), ("astar-euclidean", 2), ("astar-octile", 3)]


def build_c():
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise SystemExit("benchmarks/grid.py needs a C compiler (gcc or cc)")
    d = tempfile.mkdtemp()
    lib = os.path.join(d, "libastar.so")
    subprocess.run([cc, "-O3", "-march=native", "-ffp-contract=off", "-shared", "-fPIC", "-o", lib,
                    os.path.join(HERE, "grid_ref", "astar.c"), "-lm"], check=True)
    so = ctypes.CDLL(lib)
    P = ctypes.c_void_p
    so.astar.restype = ctypes.c_int64
    so.astar.argtypes = [P, ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.c_int, ctypes.c_int,
                         P, ctypes.c_int64, P, P, P]
    return so


class CSearcher:
    def __init__(self, so, shape):
        N = shape[0] * shape[1]
        self.so, self.shape, self.cur = so, shape, 0
        self.cells = cell_records(N)  # the same 16-byte records as planarmp's search (C struct cell)
        self.open = np.empty(N, OPEN)  # the same open-list slots as planarmp's (C struct slot)
        self.pos = np.empty(N, np.int64); self.cost = np.zeros(1)

    def search(self, flat_u8, s, g, kind):
        self.cur += 1
        H, W = self.shape
        p = lambda a: a.ctypes.data
        exp = self.so.astar(p(flat_u8), H, W, s, g, kind, 1, p(self.cells), self.cur, p(self.open), p(self.pos),
                            p(self.cost))
        return float(self.cost[0]), int(exp)


def python_search(blocked_rows, H, W, s, g, kind):
    """Tuned pure Python: flat lists, heapq with lazy deletion, keys (f, h, index)."""
    hp, push, pop = [], heapq.heappush, heapq.heappop
    INF = math.inf
    gcost = [INF] * (H * W)
    closed = bytearray(H * W)
    gr, gc = divmod(g, W)
    sq2 = math.sqrt(2.0)

    def hfun(v):
        r, c = divmod(v, W)
        dr, dc = abs(r - gr), abs(c - gc)
        if kind == 2:
            return math.sqrt(dr * dr + dc * dc)
        if kind == 3:
            return max(dr, dc) + (sq2 - 1.0) * min(dr, dc)
        return 0.0
    moves = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
             (-1, -1, sq2), (-1, 1, sq2), (1, -1, sq2), (1, 1, sq2)]
    B = blocked_rows
    gcost[s] = 0.0
    h0 = hfun(s)
    push(hp, (h0, h0, s))
    exp = 0
    while hp:
        f, h, u = pop(hp)
        if closed[u]:
            continue
        closed[u] = 1
        exp += 1
        if u == g:
            return gcost[g], exp
        ur, uc = divmod(u, W)
        gu = gcost[u]
        for dr, dc, w in moves:
            vr, vc = ur + dr, uc + dc
            if vr < 0 or vr >= H or vc < 0 or vc >= W or B[vr][vc]:
                continue
            if dr and dc and (B[ur][vc] or B[vr][uc]):
                continue
            v = vr * W + vc
            ng = gu + w
            if ng < gcost[v]:
                gcost[v] = ng
                hv = hfun(v)
                push(hp, (ng + hv, hv, v))
    return INF, exp


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="640,2560")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--python-repeats", type=int, default=3)
    ap.add_argument("--results", default=os.path.join(HERE, "results", "grid-speed.md"))
    args = ap.parse_args()
    so = build_c()
    warmup()
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores; density:0.3 mazes, 8-connected; "
             f"medians of {args.repeats} interleaved repeats (pure Python: {args.python_repeats})", "",
             "| size | algorithm | cost | expansions | numba [ms] | C -O3 [ms] | numba / C | pure Python [ms] | Python / numba |",
             "|---|---|---|---|---|---|---|---|---|"]
    for n in (int(v) for v in args.sizes.split(",")):
        B = make_maze(n, "density:0.3", seed=0)
        flat8 = np.ascontiguousarray(B.ravel().astype(np.uint8))
        rows = B.tolist()
        s, g = (n - 1) * n + 0, 0 * n + (n - 1)
        nb, cs = GridSearcher(B.shape), CSearcher(so, B.shape)
        for alg, kind in ALGS:
            tn, tc, tp = [], [], []
            for rep in range(args.repeats):  # interleaved: numba, C, numba, C, ...
                r = nb.search(B, (n - 1, 0), (0, n - 1), alg, 8)
                tn.append(r.time_s)
                t0 = time.perf_counter(); cc, ce = cs.search(flat8, s, g, kind); tc.append(time.perf_counter() - t0)
                if rep < args.python_repeats:
                    t0 = time.perf_counter(); pc, pe = python_search(rows, n, n, s, g, kind); tp.append(time.perf_counter() - t0)
                assert abs(r.cost - cc) < 1e-9 and r.expansions == ce, (alg, r.cost, cc, r.expansions, ce)
                assert abs(r.cost - pc) < 1e-6, (alg, r.cost, pc)
            mn, mc, mp = (float(np.median(t)) * 1e3 for t in (tn, tc, tp))
            lines.append(f"| {n}^2 | {alg} | {r.cost:.2f} | {r.expansions} | {mn:.1f} | {mc:.1f} | {mn / mc:.2f}x | "
                         f"{mp:.0f} | {mp / mn:.1f}x |")
            print(lines[-1], flush=True)
    text = "\n".join(lines)
    print("\n" + text)
    os.makedirs(os.path.dirname(os.path.abspath(args.results)), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
