"""Kernels built for the portable target (x86-64-v2, what planarmp compiles for and a wheel
ships) against kernels built for this exact CPU: the same hand-written planners, seeds and
scenes, each target in a kernel cache of its own, timed after a warm run.

    python benchmarks/cpu_target.py [--runs 20] [--out benchmarks/results/cpu-target.md]

Writes a table of median planning times per target and whether every run found the same path
(same length, same collision checks) under both.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASES = [("seed-arm", "prm,rrt,rrt-connect"), ("seed-car", "prm,rrt-connect"), ("kinematic-chain-10", "rrt-connect,kpiece"),
         ("parking-parallel", "hybrid-astar,prm"), ("seed-needle-1", "needle-lattice,needle-rrt")]


def host_target() -> dict[str, str]:
    """NUMBA_CPU_NAME / NUMBA_CPU_FEATURES naming this machine's own CPU (a user's choice, which
    planarmp keeps)."""
    code = ("import llvmlite.binding as b; b.initialize_native_target(); "
            "print(b.get_host_cpu_name()); print(b.get_host_cpu_features().flatten())")
    name, features = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                    check=True).stdout.split("\n")[:2]
    return {"NUMBA_CPU_NAME": name, "NUMBA_CPU_FEATURES": features}


def sweep(env: dict, out: Path, runs: int) -> dict:
    recs = {}
    for scenario, planners in CASES:
        d = out / scenario
        subprocess.run([sys.executable, "-m", "planarmp.cli", "bench", scenario, "--planners", planners,
                        "--runs", str(runs), "--jobs", "1", "--warm-run", "--quiet", "--out", str(d)],
                       env=env, check=True, stdout=subprocess.DEVNULL)
        for line in (d / "runs.jsonl").read_text().splitlines():
            r = json.loads(line)
            recs[(scenario, r["planner"], r["goal_index"], r["run"])] = r
    return recs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "cpu-target.md"))
    args = ap.parse_args()
    base = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_CPU", "PLANARMP_CACHE"))}
    host = host_target()
    with tempfile.TemporaryDirectory(prefix="planarmp-cpu-target-") as tmp:
        results = {}
        for label, extra in (("x86-64-v2", {}), (host["NUMBA_CPU_NAME"], host)):
            print(f"{label}: compiling and timing ...", flush=True)
            env = {**base, **extra, "PLANARMP_CACHE_DIR": str(Path(tmp) / label), "MPLBACKEND": "Agg"}
            results[label] = sweep(env, Path(tmp) / f"bench-{label}", args.runs)
    (pa, ra), (ph, rh) = results.items()
    lines = [f"# Portable kernels against this CPU's own ({platform.machine()}, {os.cpu_count()} cores)", "",
             f"Reproduce: `python benchmarks/cpu_target.py --runs {args.runs}`. Each target compiles into a kernel "
             f"cache of its own; `planarmp bench --warm-run --jobs 1`, the same seeds under both.", "",
             f"| scenario | planner | runs | median time, {pa} [s] | median time, {ph} [s] | {pa} / {ph} | "
             "same paths |", "|---|---|---:|---:|---:|---:|---|"]
    cells = sorted({k[:2] for k in ra})
    for scenario, planner in cells:
        keys = [k for k in ra if k[:2] == (scenario, planner)]
        ta = [ra[k]["time_s"] for k in keys if ra[k]["success"]]
        th = [rh[k]["time_s"] for k in keys if k in rh and rh[k]["success"]]
        same = all(k in rh and ra[k]["success"] == rh[k]["success"] and (not ra[k]["success"] or (
            ra[k]["path_length"] == rh[k]["path_length"] and ra[k]["collision_checks"] == rh[k]["collision_checks"]))
            for k in keys)
        ma, mh = statistics.median(ta) if ta else float("nan"), statistics.median(th) if th else float("nan")
        lines.append(f"| {scenario} | {planner} | {len(keys)} | {ma:.4f} | {mh:.4f} | {ma / mh:.2f} | "
                     f"{'yes' if same else 'no'} |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
