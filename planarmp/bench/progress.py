"""Cost over time: each run's best cost as a step function of time, sampled into OMPL's log
(its progress properties, which `readBenchmarkLog` puts in the `progress` table that Planner
Arena plots), summarised per planner (cost at fixed times, time to within 5% of the best), and
drawn (median cost against time).

A run's progress is what its planner recorded (`stats["progress"]`: an optimising planner's
improvements); any other solved run has one step, its path at its time; an unsolved run has none
(its cost is infinite throughout, and counted so in medians)."""
from __future__ import annotations

import math
import os

import numpy as np

#: the times at which the summary reads every run's best cost [s] (those within the time limit)
TIMES = (0.1, 0.3, 1.0, 3.0, 10.0)
#: samples per run in the log
SAMPLES = 100


def steps(rec: dict) -> list[tuple[float, float]]:
    """(time, best cost) at each improvement of a run."""
    p = rec.get("progress")
    if isinstance(p, list) and p:
        return [(float(t), float(c)) for t, c in p]
    if rec.get("success"):
        return [(float(rec["time_s"]), float(rec["path_length"]))]
    return []


def cost_at(rec: dict, t: float) -> float:
    """A run's best cost at time t (inf before its first path)."""
    best = math.inf
    for ti, c in steps(rec):
        if ti <= t:
            best = min(best, c)
    return best


def sample_times(time_limit: float) -> np.ndarray:
    return np.linspace(time_limit / SAMPLES, time_limit, SAMPLES)


def log_lines(runs: list[dict], time_limit: float) -> list[str]:
    """The progress section of one planner's block in OMPL's log."""
    out = ["2 progress properties for each run", "time REAL", "best cost REAL", f"{len(runs)} runs"]
    ts = sample_times(time_limit)
    for r in runs:
        out.append("".join(f"{float(t)!r},{'inf' if math.isinf(c := cost_at(r, t)) else repr(float(c))},;"
                           for t in ts))
    return out


def _median_iqr(vals: list[float]) -> str:
    if not vals:
        return "-"
    q = np.percentile(np.asarray(vals, float), [25, 50, 75], method="nearest")  # inf stays inf
    f = (lambda v: "inf" if math.isinf(v) else f"{v:.3f}")
    return f"{f(q[1])} ({f(q[0])}-{f(q[2])})"


def summary(groups: dict, time_limit: float) -> str:
    """Markdown: per scenario#goal and planner, the best cost at TIMES (median, IQR; unsolved
    runs count as inf) and the median time to reach 1.05x the best cost any run found."""
    times = [t for t in TIMES if t <= time_limit + 1e-9]
    head = ("| scenario#goal | planner | runs | " + " | ".join(f"cost at {t:g} s" for t in times)
            + " | time to 1.05x best [s] | reached |")
    rows = [head, "|" + "---|" * (5 + len(times))]
    best_of = {}
    for (exp, _), rs in groups.items():
        cs = [c for r in rs for _, c in steps(r)]
        best_of[exp] = min(cs + [best_of.get(exp, math.inf)]) if cs else best_of.get(exp, math.inf)
    for (exp, name), rs in groups.items():
        target = 1.05 * best_of[exp]
        reach = []
        for r in rs:
            hit = [t for t, c in steps(r) if c <= target]
            reach.append(min(hit) if hit else math.inf)
        cells = [_median_iqr([cost_at(r, t) for r in rs]) for t in times]
        done = sum(math.isfinite(x) for x in reach)
        rows.append(f"| {exp} | {name} | {len(rs)} | " + " | ".join(cells) +
                    f" | {_median_iqr(reach)} | {done}/{len(rs)} |")
    return "\n".join(rows)


def plot(out_dir: str, groups: dict, time_limit: float) -> list[str]:
    """Median best cost against time per planner, one figure per scenario#goal."""
    from matplotlib.figure import Figure  # no pyplot: a user's backend (a notebook's) stays as it is
    os.makedirs(out_dir, exist_ok=True)
    ts = sample_times(time_limit)
    written = []
    for exp in sorted({e for e, _ in groups}):
        fig = Figure(figsize=(6, 4))
        ax = fig.subplots()
        for (e, name), rs in groups.items():
            if e != exp:
                continue
            med = np.percentile(np.array([[cost_at(r, t) for t in ts] for r in rs]), 50, axis=0, method="nearest")
            ax.step(ts, np.where(np.isfinite(med), med, np.nan), where="post", label=name)
        ax.set_xscale("log")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("median best cost (unsolved: none)")
        ax.set_title(f"{exp}: cost over time", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        path = os.path.join(out_dir, f"progress-{exp.replace('#', '-goal').replace('/', '_')}.png")
        fig.tight_layout()
        fig.savefig(path, dpi=90)
        written.append(path)
    return written
