"""runs.csv, the summary table and the plots of a sweep."""
from __future__ import annotations

import math
import os

import numpy as np

from .. import outputs
from .ompl_log import planner_label
from .trial import FIELDS


def write_csv(path: str, records: list[dict]) -> None:
    rows = []
    for r in sorted(records, key=lambda r: r["key"]):
        row = dict(r)
        row["params"] = ";".join(f"{k}={v}" for k, v in sorted((r.get("params") or {}).items()))
        rows.append(row)
    outputs.write_csv(path, FIELDS, rows, extrasaction="ignore")


def _groups(records):
    out: dict[tuple[str, str], list[dict]] = {}
    for r in records:
        out.setdefault((f"{r['scenario']}#{r['goal_index']}", planner_label(r)), []).append(r)
    return dict(sorted(out.items()))


def _q(vals, p):
    vals = [v for v in vals if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.percentile(vals, p)) if vals else math.nan


def _f(v: float, digits: int) -> str:
    return "-" if math.isnan(v) else f"{v:.{digits}f}"


def summary(records: list[dict]) -> str:
    """Markdown table: success rate, median and IQR of time, median length and checks."""
    rows = ["| scenario#goal | planner | runs | success | median time [s] | IQR time [s] | median length | "
            "median collision checks | failures |", "|---|---|---|---|---|---|---|---|---|"]
    for (exp, name), rs in _groups(records).items():
        ok = [r for r in rs if r["success"]]
        t = [r["time_s"] for r in rs]
        fails = {}
        for r in rs:
            if not r["success"]:
                fails[r["status"]] = fails.get(r["status"], 0) + 1
        rows.append(f"| {exp} | {name} | {len(rs)} | {len(ok) / len(rs):.0%} | {_f(_q(t, 50), 3)} | "
                    f"{_f(_q(t, 25), 3)}-{_f(_q(t, 75), 3)} | {_f(_q([r['path_length'] for r in ok], 50), 3)} | "
                    f"{_f(_q([r['collision_checks'] for r in rs], 50), 0)} | "
                    f"{', '.join(f'{k} {v}' for k, v in sorted(fails.items())) or '-'} |")
    return "\n".join(rows)


def plots(out_dir: str, records: list[dict]) -> list[str]:
    """Success-rate bars and time / path-length box plots per planner, one figure per scenario."""
    from matplotlib.figure import Figure  # no pyplot: a user's backend (a notebook's) stays as it is

    from ..viz import save
    os.makedirs(out_dir, exist_ok=True)
    files = []
    exps = sorted({f"{r['scenario']}#{r['goal_index']}" for r in records})
    for exp in exps:
        rs = [r for r in records if f"{r['scenario']}#{r['goal_index']}" == exp]
        names = sorted({planner_label(r) for r in rs})
        fig = Figure(figsize=(5 + 2.2 * len(names), 4.5))
        axes = fig.subplots(1, 3)
        succ = [np.mean([r["success"] for r in rs if planner_label(r) == n]) for n in names]
        axes[0].bar(range(len(names)), succ, color="tab:blue")
        axes[0].set_ylim(0, 1.05); axes[0].set_ylabel("success rate")
        for ax, key, lab in ((axes[1], "time_s", "time [s]"), (axes[2], "path_length", "path length")):
            data = [[r[key] for r in rs if planner_label(r) == n and r["success"] and r[key] is not None]
                    for n in names]
            ax.boxplot([d if d else [math.nan] for d in data], positions=range(len(names)), widths=0.6)
            ax.set_ylabel(lab)
            if key == "time_s" and any(d for d in data):
                ax.set_yscale("log")
        for ax in axes:
            ax.set_xticks(range(len(names)))
            ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        fig.suptitle(exp)
        fig.tight_layout()
        path = os.path.join(out_dir, exp.replace("#", "-goal").replace("/", "_") + ".png")
        save(fig, path)
        files.append(path)
    return files
