"""Where a query's time goes, per scene: ns per validity test (batched and single-state), ns per
certified motion, and in-process warm query medians of the hand and OMPL RRT-Connect on the same
checker (200 seeds; one-time loading excluded on both sides; OMPL's solve in place, as in a bench
worker).  The figures a vectorised motion check has to beat.

    python benchmarks/microseconds.py [--seeds 200] [--scenes seed-arm,...,kinematic-chain-10]
                                      (kinematic-chain-N for any N is accepted)

Writes benchmarks/results/microseconds.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = ["seed-arm", "seed-arm5", "seed-car", "car-slot", "car-trap", "kinematic-chain-10"]


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _scenario(name: str):
    from planarmp.scenario.kinematic_chain import scenario_toml
    from planarmp.scenario.scene import load_scenario, parse_scenario
    if name.startswith("kinematic-chain-") and name != "kinematic-chain-10":
        return parse_scenario(scenario_toml(int(name.rsplit("-", 1)[1])), name)
    return load_scenario(name)


def per_check(sc, n: int = 100_000) -> dict:
    from planarmp.planners import Problem
    from planarmp.planners.base import extension_step
    from planarmp.validity.batch import BatchChecker
    rng = np.random.default_rng(0)
    robot = sc.robot
    Q = robot.sample(rng, n, sc.scene.bounds)
    chk = BatchChecker(robot, sc.scene)
    chk.valid_mask(Q[:100])
    t0 = time.perf_counter()
    chk.valid_mask(Q)
    batch_ns = (time.perf_counter() - t0) / n * 1e9
    single = Problem.from_scenario(sc).single_checker()
    m = 20_000
    single.is_valid(Q[0])
    t0 = time.perf_counter()
    for q in Q[:m]:
        single.is_valid(q)
    single_ns = (time.perf_counter() - t0) / m * 1e9
    step = extension_step(Problem.from_scenario(sc), 0.0)
    A = Q[:m]
    B = robot.interpolate(A, robot.sample(rng, m, sc.scene.bounds), np.minimum(1.0, step / np.maximum(
        robot.distance(A, robot.sample(rng, m, sc.scene.bounds)), 1e-12)))
    ok = chk.valid_mask(A) & chk.valid_mask(B)
    A, B = A[ok], B[ok]
    chk.motions_valid(A[:10], B[:10])
    t0 = time.perf_counter()
    chk.motions_valid(A, B)
    motion_ns = (time.perf_counter() - t0) / max(1, len(A)) * 1e9
    return {"batch_ns": batch_ns, "single_ns": single_ns, "motion_ns": motion_ns}


def queries(sc, planner: str, seeds: int) -> dict:
    from planarmp.planners import Problem, run
    from planarmp.planners.bounded import mark_disposable
    mark_disposable()  # OMPL's solve in this process, as a bench worker runs it
    run(Problem.from_scenario(sc), planner, seed=10_000, time_limit=30, scenario_params=sc.planner_params)
    ts, checks, ok = [], [], 0
    for s in range(seeds):
        r = run(Problem.from_scenario(sc), planner, seed=s, time_limit=30, scenario_params=sc.planner_params)
        ok += r.success
        ts.append(r.time_s)
        checks.append(r.stats.get("collision_checks", 0))
    return {"median_ms": statistics.median(ts) * 1e3, "checks": statistics.median(checks), "solved": ok,
            "us_per_check": statistics.median(t / max(c, 1) for t, c in zip(ts, checks)) * 1e6}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--out", default=os.path.join(HERE, "results", "microseconds.md"))
    args = ap.parse_args()
    rows = []
    for name in args.scenes.split(","):
        sc = _scenario(name)
        c = per_check(sc)
        h, o = queries(sc, "rrt-connect", args.seeds), queries(sc, "ompl:RRTConnect", args.seeds)
        rows.append((name, c, h, o))
        print(f"{name}: batch {c['batch_ns']:.0f} ns/state, single {c['single_ns']:.0f} ns, motion "
              f"{c['motion_ns']:.0f} ns; rrt-connect {h['median_ms']:.3f} ms ({h['solved']}/{args.seeds}), "
              f"ompl {o['median_ms']:.3f} ms ({o['solved']}/{args.seeds})", flush=True)
    with open(args.out, "w") as f:
        f.write("# Microseconds: where a query's time goes\n\n")
        f.write(f"`python benchmarks/microseconds.py --seeds {args.seeds}` on {_cpu()} ({os.cpu_count()} cores), "
                f"Python {platform.python_version()}. Validity: ns per state (100,000 random states, batched; "
                f"20,000 single-state calls from Python); motion: ns per certified motion of the default "
                f"extension step between free states (batched); queries: in process, warm, median over "
                f"{args.seeds} seeds, both planners on the same compiled checker, OMPL's solve in place.\n\n")
        f.write("| scene | ns / state (batch) | ns / state (single) | ns / certified motion | rrt-connect [ms] | "
                "ompl:RRTConnect [ms] | hand / OMPL | checks (hand, OMPL) | us / check (hand, OMPL) | solved |\n")
        f.write("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
        for name, c, h, o in rows:
            f.write(f"| {name} | {c['batch_ns']:.0f} | {c['single_ns']:.0f} | {c['motion_ns']:.0f} | "
                    f"{h['median_ms']:.3f} | {o['median_ms']:.3f} | {h['median_ms'] / o['median_ms']:.2f} | "
                    f"{h['checks']:.0f}, {o['checks']:.0f} | {h['us_per_check']:.2f}, {o['us_per_check']:.2f} | "
                    f"{h['solved']}, {o['solved']} |\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
