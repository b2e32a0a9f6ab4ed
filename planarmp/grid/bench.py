"""Grid benchmark: sizes x maze seeds x algorithms, median-of-repeats timing, CSV and plots."""
from __future__ import annotations

import os
import warnings

import numpy as np

from .. import outputs
from .mazes import make_maze
from .search import GridSearcher

COLUMNS = ["size", "kind", "connectivity", "maze_seed", "algorithm", "success", "cost", "steps", "path_length",
           "expansions", "time_s", "score"]


def run_bench(sizes, kind, connectivity, seeds, repeats, algorithms, out_dir, quiet=False):
    from tqdm import tqdm
    os.makedirs(out_dir, exist_ok=True)
    rows = []
    total = len(sizes) * seeds
    with tqdm(total=total, disable=quiet, desc="grid bench", unit="maze") as bar, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for n in sizes:
            searcher = GridSearcher((n, n))
            for s in range(seeds):
                B = make_maze(n, kind, seed=s)
                times = {a: [] for a in algorithms}
                res = {}
                for _ in range(max(1, repeats)):  # interleaved repeats: every algorithm once per round
                    for a in algorithms:
                        r = searcher.search(B, (n - 1, 0), (0, n - 1), a, connectivity)
                        times[a].append(r.time_s)
                        res[a] = r
                for a in algorithms:
                    r = res[a]
                    t = float(np.median(times[a]))
                    rows.append({"size": n, "kind": kind, "connectivity": connectivity, "maze_seed": s, "algorithm": a,
                                 "success": r.success, "cost": r.cost, "steps": r.steps, "path_length": r.path_length,
                                 "expansions": r.expansions, "time_s": t,
                                 "score": t * r.steps * r.path_length / (n * n)})
                bar.update(1)
    outputs.write_csv(os.path.join(out_dir, "grid.csv"), COLUMNS, rows)
    plot_bench(rows, algorithms, out_dir, f"{kind}, {connectivity}-connected")
    return rows


def plot_bench(rows, algorithms, out_dir, label):
    import matplotlib.pyplot as plt

    from ..viz import save
    metrics = [("steps", "steps (moves)", False), ("path_length", "path length (cells)", False),
               ("time_s", "search time [s]", True), ("score", "overall score = time x steps x length / N^2", True),
               ("expansions", "nodes expanded", True)]
    sizes = sorted({r["size"] for r in rows})
    for key, ylabel, logy in metrics:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for a in algorithms:
            med, q1, q3 = [], [], []
            for n in sizes:
                v = np.array([r[key] for r in rows if r["size"] == n and r["algorithm"] == a and r["success"]], float)
                med.append(np.median(v)); q1.append(np.percentile(v, 25)); q3.append(np.percentile(v, 75))
            ax.plot(sizes, med, "o-", label=a)
            ax.fill_between(sizes, q1, q3, alpha=0.2)
        ax.set_xscale("log", base=2)
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel("grid size N (N x N cells)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{ylabel.split(' =')[0]} vs grid size ({label}); median, IQR band", fontsize=9)
        ax.legend()
        save(fig, os.path.join(out_dir, f"{key}.png"))
