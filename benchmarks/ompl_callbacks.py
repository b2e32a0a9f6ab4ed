"""What one OMPL callback costs: reading a state, a state-validity check, a certified motion check.

Every number is a call made by OMPL's C++ into planarmp's Python callbacks (not a Python-side
loop), with the compiled checker and with python-fcl, on the seed scenes.  Kernels are loaded
before anything is timed.  Targets (issue: OMPL at compiled speed): one validity callback
<= 5 us on the arm and the car, one certified motion check of a typical RRT edge <= 15 us.

    python benchmarks/ompl_callbacks.py [--out benchmarks/results/ompl-callbacks.md]
"""
from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from planarmp.jit.compiled import warm_up
from planarmp.planners import ompl_binding as O
from planarmp.planners.base import Problem
from planarmp.scenario.scene import load_scenario


def per_call(fn, n: int, repeats: int = 5) -> float:
    """Best of `repeats` mean seconds per call of fn() over n calls (us)."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best * 1e6


def state_reads(robot, space, si) -> dict[str, float]:
    st = si.allocState()
    O.to_ompl(robot, st, np.zeros(robot.dim) + 0.1)
    buf = O.StateBuffer(space, robot.dim)
    out = {"serialize into a numpy buffer": per_call(lambda: buf.load(st), 100_000)}
    if robot.kind == "arm":
        n = robot.dim
        out["s[i].value per joint, list"] = per_call(lambda: [st[i].value for i in range(n)], 100_000)
    else:
        out["getX/getY/getYaw"] = per_call(lambda: (st.getX(), st.getY(), st.getYaw()), 100_000)
    return out


def validity_through_ompl(pb: Problem, checker: str, A, B) -> tuple[float, int]:
    """OMPL's own DiscreteMotionValidator walks a long collision-free motion at a fine
    resolution, calling the validity callback once per state from C++: us per callback."""
    robot = pb.robot
    space = O.geometric_space(robot, pb.scene.bounds)
    ss = O.og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    chk = pb.single_checker(checker)
    ss.setStateValidityChecker(O.make_checker(robot, chk, space))
    si.setStateValidityCheckingResolution(2e-5)
    ok = pb.checker.motions_valid(A, B)
    i = int(np.argmax(np.where(ok, robot.distance(A, B), -1.0)))  # the longest free edge
    a, b = si.allocState(), si.allocState()
    O.to_ompl(robot, a, A[i])
    O.to_ompl(robot, b, B[i])
    ss.setStartAndGoalStates(a, b)
    ss.setup()
    best, calls = math.inf, 0
    for _ in range(3):
        n0 = chk.state_checks
        t0 = time.perf_counter()
        assert si.checkMotion(a, b)
        dt = time.perf_counter() - t0
        calls = chk.state_checks - n0
        best = min(best, dt / calls)
    return best * 1e6, calls


def typical_edges(pb: Problem, m: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """m RRT-like edges: from a valid state toward a uniform sample, cut at OMPL's default range
    (0.2 of the space's maximum extent), ending in a valid state."""
    robot = pb.robot
    chk = pb.checker
    space = O.geometric_space(robot, pb.scene.bounds)
    space.setup()
    rng_len = 0.2 * space.getMaximumExtent()
    A, B = [], []
    while len(A) < m:
        Q = robot.sample(rng, 4096, pb.scene.bounds)
        V = Q[chk.valid_mask(Q)]
        T = robot.sample(rng, len(V), pb.scene.bounds)
        d = robot.distance(V, T)
        f = np.minimum(1.0, rng_len / np.maximum(d, 1e-12))
        E = robot.interpolate(V, T, f)
        ok = chk.valid_mask(E)
        A.extend(V[ok]); B.extend(E[ok])
    return np.array(A[:m]), np.array(B[:m])


def motion_through_ompl(pb: Problem, checker: str, A, B) -> tuple[float, float]:
    """si.checkMotion on each edge (C++ calls the certified Python MotionValidator):
    (us per motion check, fraction of valid edges)."""
    robot = pb.robot
    ss, si, chk = O.geometric_setup(pb, checker=checker)
    ss.setPlanner(O.og.RRTConnect(si))
    ss.setup()
    S1, S2 = [], []
    for a, b in zip(A, B):
        s1, s2 = si.allocState(), si.allocState()
        O.to_ompl(robot, s1, a)
        O.to_ompl(robot, s2, b)
        S1.append(s1); S2.append(s2)
    best = math.inf
    ok = 0
    for _ in range(3):
        t0 = time.perf_counter()
        ok = sum(si.checkMotion(s1, s2) for s1, s2 in zip(S1, S2))
        best = min(best, (time.perf_counter() - t0) / len(S1))
    return best * 1e6, ok / len(S1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--edges", type=int, default=2000)
    ap.add_argument("--out", default="benchmarks/results/ompl-callbacks.md")
    args = ap.parse_args()
    warm_up()
    lines = ["# OMPL callbacks: compiled checker vs python-fcl", "",
             f"Machine: {platform.processor() or platform.machine()}, {platform.python_version()}; "
             "best of 3-5 repeats; every call made by OMPL's C++. Produced by `benchmarks/ompl_callbacks.py`.", ""]
    lines += ["## Reading one OMPL state from Python", "", "| scene | method | us per state |", "|---|---|---|"]
    for name in ("seed-arm", "seed-car"):
        sc = load_scenario(name)
        space = O.geometric_space(sc.robot, sc.scene.bounds)
        space.setup()
        si = O.ob.SpaceInformation(space)
        for k, v in state_reads(sc.robot, space, si).items():
            lines.append(f"| {name} | {k} | {v:.3f} |")
    lines += ["", "## One callback through OMPL", "",
              "| scene | check | compiled [us] | fcl [us] | fcl / compiled | target |", "|---|---|---|---|---|---|"]
    rng = np.random.default_rng(1)
    for name in ("seed-arm", "seed-arm5", "seed-car", "car-slot"):
        sc = load_scenario(name)
        pb = Problem.from_scenario(sc)
        A, B = typical_edges(pb, args.edges, rng)
        vc, nc = validity_through_ompl(pb, "compiled", A, B)
        vf, _ = validity_through_ompl(pb, "fcl", A, B)
        lines.append(f"| {name} | state validity ({nc} states along one free motion) | {vc:.2f} | {vf:.2f} | "
                     f"{vf / vc:.1f}x | <= 5 |")
        mc, frac = motion_through_ompl(pb, "compiled", A, B)
        mf, _ = motion_through_ompl(pb, "fcl", A[:200], B[:200])
        lines.append(f"| {name} | certified motion, {args.edges} RRT edges at OMPL's default range "
                     f"({100 * frac:.0f}% valid) | {mc:.2f} | {mf:.1f} | {mf / mc:.1f}x | <= 15 |")
        print(lines[-2], lines[-1], sep="\n", flush=True)
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
