"""The arm's two motion certificates against each other: the bisection cover (an exact distance per
state, `validity/kernels.py`, what every planner uses) and the refining rake (boolean tests of
many states at once, `validity/rake_kernels.py`), on motions of the default extension step
between free states; every motion the rake certifies is re-checked densely by numpy geometry.

    python benchmarks/rake.py [--motions 10000] [--scenes seed-arm,seed-arm5,kinematic-chain-10]

Writes benchmarks/results/rake.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _motions(sc, n: int, rng):
    from planarmp.planners import Problem
    from planarmp.planners.base import extension_step
    from planarmp.validity import BatchChecker
    robot, chk = sc.robot, BatchChecker(sc.robot, sc.scene)
    h = extension_step(Problem.from_scenario(sc), 0.0)
    A, B = [], []
    while sum(map(len, A)) < n:
        a = robot.sample(rng, 200_000, sc.scene.bounds)
        t = robot.sample(rng, len(a), sc.scene.bounds)
        b = robot.interpolate(a, t, np.minimum(1.0, h / np.maximum(robot.distance(a, t), 1e-12)))
        ok = chk.valid_mask(a) & chk.valid_mask(b)
        A.append(a[ok])
        B.append(b[ok])
    return np.ascontiguousarray(np.vstack(A)[:n]), np.ascontiguousarray(np.vstack(B)[:n]), chk


def _best_of(f, reps: int = 5) -> float:
    f()
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def measure(sc, n: int, seed: int = 0) -> dict:
    from planarmp.validity.kernels import MAX_EVALS
    from planarmp.validity.rake_kernels import arm_rake_motions
    from planarmp.validity.reference import ReferenceChecker
    A, B, chk = _motions(sc, n, np.random.default_rng(seed))
    r, ob = sc.robot, chk.obstacles
    out, cnt = np.empty(len(A), bool), np.zeros(2, np.int64)
    lever = np.ascontiguousarray(r.lever_parts, float)

    def rake():
        cnt[:] = 0
        arm_rake_motions(A, B, r.base, r.lengths, r.self_collision, chk._bounds, chk._G, ob.K, ob.lo, ob.hi, lever,
                         chk.eps, MAX_EVALS, out, cnt)

    t_rake = _best_of(rake)
    rake_states = int(cnt[0])
    chk.state_checks = 0
    cover = chk.motions_valid(A, B)
    cover_states = chk.state_checks
    t_cover = _best_of(lambda: chk.motions_valid(A, B))
    ref = ReferenceChecker(r, sc.scene)
    step = 2e-3 * sc.scene.size
    bad = 0
    for e in np.flatnonzero(out):
        k = max(2, int(np.ceil(r.sweep_bound(A[e][None], B[e][None])[0] / step)) + 1)
        bad += not ref.valid_mask(r.interpolate(A[e][None], B[e][None], np.linspace(0, 1, k))).all()
    return {"motions": len(A), "free": float(cover.mean()), "agree": float(np.mean(out == cover)),
            "cover_ns": t_cover / len(A) * 1e9, "cover_states": cover_states / len(A),
            "rake_ns": t_rake / len(A) * 1e9, "rake_states": rake_states / len(A),
            "rake_state_ns": t_rake / max(rake_states, 1) * 1e9, "certified": int(out.sum()), "colliding": bad}


def main() -> None:
    from microseconds import _cpu, _scenario
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--motions", type=int, default=10_000, help="motions in all, shared out over the scenes")
    ap.add_argument("--scenes", default="seed-arm,seed-arm5,kinematic-chain-10")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "rake.md"))
    args = ap.parse_args()
    names = args.scenes.split(",")
    rows = []
    for name in names:
        m = measure(_scenario(name), -(-args.motions // len(names)))
        rows.append((name, m))
        print(name, {k: round(v, 3) if isinstance(v, float) else v for k, v in m.items()}, flush=True)
    with open(args.out, "w") as f:
        f.write("# The arm's motion certificates: bisection cover against refining rake\n\n")
        f.write(f"`python benchmarks/rake.py --motions {args.motions}` on {_cpu()} ({os.cpu_count()} cores), Python "
                f"{platform.python_version()}. Motions of the default extension step between free states, "
                "batched (one compiled call for all), best of 5 timings; states: clearance evaluations (cover) or "
                "rake states (rake) per motion; every rake-certified motion re-checked densely (2e-3 of the "
                "workspace) with numpy geometry.\n\n")
        f.write("| scene | motions | free | cover [ns / motion] | cover states | rake [ns / motion] | rake states | "
                "rake [ns / state] | same verdict | rake-certified, colliding |\n")
        f.write("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
        for name, m in rows:
            f.write(f"| {name} | {m['motions']} | {m['free']:.2f} | {m['cover_ns']:.0f} | {m['cover_states']:.1f} | "
                    f"{m['rake_ns']:.0f} | {m['rake_states']:.1f} | {m['rake_state_ns']:.0f} | {m['agree']:.4f} | "
                    f"{m['certified']}, {m['colliding']} |\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
