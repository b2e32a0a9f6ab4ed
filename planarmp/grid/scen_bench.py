"""`planarmp grid bench --scen X.map.scen`: every problem of a MovingAI scenario with each chosen
algorithm, each cost checked against the scenario's optimal length, timed per query.

The jump point searches get the map prepared once (`JumpPointMap`: bit sets, and for jps+ its
jump tables), as a static map queried many times would be; the preparation is reported on its
own.  Per bucket: median time per query, median expansions, and each algorithm's speed-up over
A*-octile (its total time in the bucket over A*-octile's).
"""
from __future__ import annotations

import math
import os
import time
import warnings
from collections import defaultdict

import numpy as np

from .. import outputs
from ..errors import GridError
from .algorithms import JUMP
from .movingai import read_map, read_scen, scen_map_path

FIELDS = ("problem", "bucket", "algorithm", "cost", "optimal", "ok", "time_s", "expansions")
REL_TOL = 1e-4


def run_scen_bench(scen: str, map_path: str | None, algorithms: list[str], out_dir: str | None,
                   quiet: bool = False, log=print) -> dict:
    """Run the scenario; returns {"rows", "buckets", "prep_s", "mismatches"}; writes CSV, a table
    and plots into out_dir when given."""
    from .jump_map import JumpPointMap
    from .search import GridSearcher, warmup
    problems = read_scen(scen)
    if not problems:
        raise GridError(f"{scen}: no problems")
    mpath = scen_map_path(scen, map_path)
    B = read_map(mpath)
    H, W = B.shape
    for i, p in enumerate(problems):
        if (p.width, p.height) != (W, H):
            raise GridError(f"{scen}: problem {i} is for a {p.width} x {p.height} map, {mpath} is {W} x {H}")
        for what, (x, y) in (("start", p.start), ("goal", p.goal)):
            if not (0 <= x < W and 0 <= y < H) or B[y, x]:
                raise GridError(f"{scen}: problem {i}: the {what} ({x}, {y}) is outside the map or blocked")
    warmup()
    gs = GridSearcher(B.shape)
    prep, maps = {}, {}
    for alg in algorithms:
        if alg in JUMP:
            jm = JumpPointMap.prepare(B, jump_tables=alg == "jps+")
            prep[alg], maps[alg] = jm.prep_s, jm
    bar = None
    if not quiet:
        from tqdm import tqdm
        bar = tqdm(total=len(problems) * len(algorithms), desc="grid scen", unit="query", leave=False)
    rows, mismatches = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Manhattan with diagonals: its sub-optimal costs show below
        for i, p in enumerate(problems):
            s, g = (p.start[1], p.start[0]), (p.goal[1], p.goal[0])
            for alg in algorithms:
                t0 = time.perf_counter()
                res = gs.search(maps.get(alg, B), s, g, alg, 8)
                dt = time.perf_counter() - t0
                ok = res.success and abs(res.cost - p.optimal) <= REL_TOL * max(1.0, p.optimal)
                if not ok:
                    mismatches.append(f"problem {i} ({p.start} -> {p.goal}) {alg}: cost "
                                      f"{res.cost if res.success else 'none'}, optimal {p.optimal}")
                rows.append({"problem": i, "bucket": p.bucket, "algorithm": alg,
                             "cost": res.cost if res.success else math.nan, "optimal": p.optimal, "ok": ok,
                             "time_s": dt, "expansions": res.expansions})
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    buckets = summarise(rows, algorithms)
    out = {"rows": rows, "buckets": buckets, "prep_s": prep, "mismatches": mismatches}
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        outputs.write_csv(os.path.join(out_dir, "queries.csv"), FIELDS, rows)
        outputs.write_text(os.path.join(out_dir, "summary.md"), table(out, algorithms, os.path.basename(scen)))
        _plot(os.path.join(out_dir, "time-per-bucket.png"), buckets, algorithms, os.path.basename(scen))
    return out


def summarise(rows: list[dict], algorithms: list[str]) -> dict:
    """{bucket: {algorithm: {"time_s", "expansions", "speedup", "n"}}} (medians; speed-up over astar-octile)."""
    by = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[r["bucket"]][r["algorithm"]].append(r)
    out = {}
    for b in sorted(by):
        ref = sum(r["time_s"] for r in by[b].get("astar-octile", [])) or math.nan
        out[b] = {a: {"time_s": float(np.median([r["time_s"] for r in rs])),
                      "expansions": float(np.median([r["expansions"] for r in rs])),
                      "speedup": ref / sum(r["time_s"] for r in rs), "n": len(rs)}
                  for a, rs in by[b].items()}
    return out


def table(out: dict, algorithms: list[str], title: str) -> str:
    lines = [f"# {title}", "", "Median time per query [ms] (speed-up over astar-octile) per bucket:", "",
             "| bucket | problems | " + " | ".join(algorithms) + " |", "|---|---|" + "---|" * len(algorithms)]
    for b, cells in out["buckets"].items():
        n = next(iter(cells.values()))["n"]
        lines.append(f"| {b} | {n} | " + " | ".join(
            f"{cells[a]['time_s'] * 1e3:.3f} ({cells[a]['speedup']:.1f}x)" if a in cells else "-" for a in algorithms)
            + " |")
    if out["prep_s"]:
        lines += ["", "Map preparation (once per map): " +
                  ", ".join(f"{a} {s * 1e3:.1f} ms" for a, s in out["prep_s"].items())]
    ok = sum(r["ok"] for r in out["rows"])
    lines += ["", f"{ok} of {len(out['rows'])} queries at the scenario's optimal length (1e-4 relative)."]
    return "\n".join(lines) + "\n"


def _plot(path: str, buckets: dict, algorithms: list[str], title: str) -> None:
    import matplotlib.pyplot as plt

    from ..viz import save
    fig, ax = plt.subplots(figsize=(7, 4))
    for a in algorithms:
        bs = [b for b in buckets if a in buckets[b]]
        ax.plot(bs, [buckets[b][a]["time_s"] * 1e3 for b in bs], "o-", ms=3, label=a)
    ax.set_yscale("log")
    ax.set_xlabel("bucket (optimal length / 4)")
    ax.set_ylabel("median time per query [ms]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    save(fig, path)
