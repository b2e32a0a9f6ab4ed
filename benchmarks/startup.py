"""Start-up as a new user meets it: build the wheel, install it into a fresh venv, then time
the first (cold: empty kernel cache) and later (warm) commands, wall clock, in new processes.

    python benchmarks/startup.py [--out benchmarks/results/startup.md] [--repeats 5] [--suite]

The wheel is built as `pip wheel` builds it, so it carries its compiled kernels (setup.py); the
"cold, compiles" rows use a second wheel built without them (`PLANARMP_SHIP_KERNELS=0`: what a
machine without a portable target, or a source checkout, pays on a first run).
`--suite` also times `make test` on a fresh clone of this repository (install included).
Each cold row starts from an empty kernel cache of its own; warm rows reuse one cache and report
the median of `--repeats` runs.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

COLD = [["plan", "seed-car", "--planner", "rrt-connect"],
        ["plan", "seed-arm", "--planner", "prm"],
        ["plan", "seed-needle-1", "--planner", "needle-lattice"]]
WARM = [["plan", "seed-arm", "--planner", "rrt-connect"],
        ["plan", "seed-car", "--planner", "rrt-connect"],
        ["--help"], ["planners"], ["scenarios"]]
#: reference points: importing numpy, importing numba, and one trivial kernel loaded through numba's
#: own cache, which first prepares numba's whole compile context (its typing and lowering registries,
#: which import scipy.linalg to find a BLAS); planarmp's loader skips that preparation (jit/compiled.py)
FLOOR_KERNEL = """from numba import njit

@njit(cache=True)
def one(x):
    return x + 1.0
"""
FLOORS = [("python -c 'import numpy'", "import numpy"), ("python -c 'import numba'", "import numba"),
          ("python: one cached numba kernel, called", "import floor_kernel; floor_kernel.one(1.0)")]
BENCH = ["bench", "seed-car", "--planners", "rrt-connect", "--runs", "100", "--jobs", "2", "--quiet"]


def timed(cmd: list[str], env: dict, cwd: Path) -> float:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return dt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "startup.md"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--suite", action="store_true", help="also time `make test` on a fresh clone")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="planarmp-startup-"))
    rows = []
    try:
        env = {k: v for k, v in os.environ.items() if not k.startswith(("PLANARMP_", "NUMBA_"))}
        env["MPLBACKEND"] = "Agg"
        run_dir = work / "run"
        run_dir.mkdir()
        exes = {}
        for flavour, ship in (("wheel", "1"), ("source", "0")):
            print(f"building a wheel ({'with' if ship == '1' else 'without'} kernels) and a fresh venv ...", flush=True)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(work / flavour), str(ROOT)],
                           check=True, env={**env, "PLANARMP_SHIP_KERNELS": ship}, stdout=subprocess.DEVNULL)
            if flavour == "wheel":
                rows.append(("build the wheel (pip wheel: compiles every kernel, portable target)", "once",
                             time.perf_counter() - t0))
            subprocess.run([sys.executable, "-m", "venv", str(work / f"venv-{flavour}")], check=True)
            t0 = time.perf_counter()
            subprocess.run([str(work / f"venv-{flavour}" / "bin" / "pip"), "install", "-q",
                            *map(str, (work / flavour).glob("planarmp-*.whl"))], check=True)
            if flavour == "wheel":
                rows.append(("install the wheel and its dependencies (pip)", "once", time.perf_counter() - t0))
            exes[flavour] = str(work / f"venv-{flavour}" / "bin" / "planarmp")
        exe = exes["wheel"]
        for flavour, kind in (("wheel", "cold"), ("source", "cold, compiles")):
            for cmd in COLD:
                cold_env = {**env, "PLANARMP_CACHE_DIR": str(work / f"cache-{len(rows)}")}
                rows.append((f"planarmp {' '.join(cmd)}", kind, timed([exes[flavour], *cmd], cold_env, run_dir)))
                print(f"  {rows[-1][2]:7.2f} s  {kind:15s}  {rows[-1][0]}", flush=True)
        warm_env = {**env, "PLANARMP_CACHE_DIR": str(work / "cache-warm")}
        subprocess.run([exe, "warmup", "--all"], env=warm_env, cwd=run_dir, check=True, capture_output=True)
        for cmd in WARM:
            ts = [timed([exe, *cmd], warm_env, run_dir) for _ in range(args.repeats)]
            rows.append((f"planarmp {' '.join(cmd)}", "warm", statistics.median(ts)))
            print(f"  {rows[-1][2]:7.2f} s  warm  {rows[-1][0]}", flush=True)
        py = str(Path(exe).parent / "python")
        (run_dir / "floor_kernel.py").write_text(FLOOR_KERNEL)
        subprocess.run([py, "-c", FLOORS[-1][1]], env=warm_env, cwd=run_dir, check=True)  # its cache, untimed
        for name, code in FLOORS:
            ts = [timed([py, "-c", code], warm_env, run_dir) for _ in range(args.repeats)]
            rows.append((name, "warm", statistics.median(ts)))
            print(f"  {rows[-1][2]:7.2f} s  warm  {rows[-1][0]}", flush=True)
        ts = []
        for i in range(max(1, args.repeats // 2)):
            ts.append(timed([exe, *BENCH, "--out", str(work / f"bench-{i}")], warm_env, run_dir))
        rows.append((f"planarmp {' '.join(BENCH)} --out DIR", "warm", statistics.median(ts)))
        print(f"  {rows[-1][2]:7.2f} s  warm  {rows[-1][0]}", flush=True)
        if args.suite:  # an empty kernel cache: a fresh machine compiles every kernel once
            clone = work / "clone"
            subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
            t0 = time.perf_counter()
            subprocess.run(["make", "test"], cwd=clone, env={**env, "PLANARMP_CACHE_DIR": str(work / "cache-suite")},
                           check=True)
            rows.append(("make test on a fresh clone (install included)", "cold", time.perf_counter() - t0))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    lines = [f"# Start-up ({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()})", "",
             "Reproduce: `python benchmarks/startup.py" + (" --suite" if args.suite else "") + "`", "",
             "| command | cache | wall [s] |", "|---|---|---:|"]
    lines += [f"| `{name}` | {kind} | {s:.2f} |" for name, kind, s in rows]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
