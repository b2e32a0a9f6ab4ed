"""AORRTC for car-like cars: cost-bounded searches along Dubins / Reeds-Shepp curves.

The searches of `aorrtc` (Wilson, Thomason, Kingston, Gammell, RA-L 2025) with curves for
motions: a tree from the start grows the way the car drives, a tree from the goal against it,
distances and costs are shortest-curve lengths, a step is a stretch of the shortest curve toward
the target, and every edge is a certified curve (the single-state checker's `motion_valid`).
Targets come from the informed set of the best cost (`informed`, with R |heading change| and
the straight distance as the curve length's lower bounds), each with a cost bound drawn as
`aox_kernels` draws it; the neighbour is the node nearest in (state, cost-to-come) within the
bound (`curve_aox_kernels.aug_nearest`), a new node resamples its parent below its cost, and
reaches for the other tree in steps.  A connection is a path cheaper than the best, which is then
shortcut with shortest curves.

The first path is hybrid-astar's (planarmp's fastest car-like planner, and the one that parks
TPCAP's cases), so the searches start from a good bound.  Objective: path length (curve length).
"""
from __future__ import annotations

import time

import numpy as np

from ..jit.compiled import on_warm_up
from ..spaces.base import TWO_PI
from .aox_kernels import RESAMPLES
from .base import Problem, Result
from .curve_aox_kernels import CurveGeo, CurveTree, curve_aox_chunk
from .informed import Converged, informed_sampler

#: iterations per call of the compiled search (targets drawn for each at once)
CHUNK = 256
#: initial node capacity of a tree (doubled when full, up to the node budget)
INITIAL = 1024


def _tree(root: np.ndarray, forward: bool, cap: int, old: CurveTree | None = None) -> CurveTree:
    T = CurveTree(np.empty((cap, 3)), np.empty(cap), np.full(cap, -1, np.int64), np.empty(cap), forward)
    if old is None:
        T.Q[0], T.g[0] = root, 0.0
    else:
        n = len(old.g)
        T.Q[:n], T.g[:n], T.parent[:n] = old.Q, old.g, old.parent
    return T


def _chain(T: CurveTree, i: int) -> list[int]:
    out = [int(i)]
    while T.parent[out[-1]] >= 0:
        out.append(int(T.parent[out[-1]]))
    return out


def curve_geometry(problem: Problem) -> CurveGeo:
    """The car, the scene and scratch arrays as the compiled search takes them, on a checker of
    the problem's own (its counts are the planner's)."""
    return CurveGeo(*problem.single_checker().curve_args(), np.empty(5, np.int64), np.empty(5))


def sampler(problem: Problem, cost: float):
    """Uniform states of the informed set of `cost` (`informed`), its box and its pre-test set by
    the curve length's lower bounds: the straight distance and R times the heading change."""
    robot = problem.robot
    R = robot.turning_radius
    return informed_sampler(robot, problem.start, problem.goal.state, cost, problem.scene.bounds,
                            weights=np.array([1.0, 1.0, R]), lower=lambda A, B: _lower_bounds(A, B, R))


def search(problem: Problem, geo: CurveGeo, c_max: float, h: float, rng: np.random.Generator, sample,
           deadline: float, max_nodes: int) -> tuple[np.ndarray | None, int]:
    """One cost-bounded search below c_max (`curve_aox_kernels.curve_aox_chunk`): (a path cheaper
    than c_max, or None at the deadline or the node budget; nodes grown)."""
    start, goal = np.asarray(problem.start, float), np.asarray(problem.goal.state, float)
    cap = min(INITIAL, max_nodes)
    A, B = _tree(start, True, cap), _tree(goal, False, cap)
    nA = nB = 1
    it = 0
    while nA + nB < max_nodes and time.perf_counter() < deadline:
        if nA >= len(A.g):
            A = _tree(start, True, min(2 * len(A.g), max_nodes), A)
        if nB >= len(B.g):
            B = _tree(goal, False, min(2 * len(B.g), max_nodes), B)
        targets = sample(rng, CHUNK)
        u, ures = rng.random(CHUNK), rng.random((CHUNK, RESAMPLES))
        nA, nB, i, j, done = curve_aox_chunk(A, nA, B, nB, targets, u, ures, it, c_max, h, max_nodes, geo)
        it += done
        if i >= 0:
            front, back = A.Q[_chain(A, i)[::-1]], B.Q[_chain(B, j)]
            return np.vstack([front, back[1:]]), nA + nB
    return None, nA + nB


def curve_aorrtc(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step: float, max_time: float,
                 stop_cost: float, searches: int) -> Result:
    """AORRTC for a car-like car (see the module's docstring); `step`: curve length of one
    extension."""
    from .registry import get
    from .shortcut import shortcut
    robot, start, goal = problem.robot, problem.start, problem.goal.state
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    spec = get("hybrid-astar")
    # its length-first settings: this search lowers the path's cost, not its drive time
    settings = {p.name: p.default for p in spec.params} | {"for_time": False, "switch_cost": 1.0, "steer_cost": 0.1}
    first = spec.solve(problem, time_limit=time_limit, seed=seed, **settings)
    if not first.success:
        return Result.failure("aorrtc", f"no first path (hybrid-astar: {first.reason})", stats=dict(first.stats))
    first_s = time.perf_counter() - t0
    deadline = min(deadline, t0 + first_s + max_time)
    best = np.asarray(first.states, float)
    best_cost = robot.path_length(best)
    progress, done, nodes = [(first_s, best_cost)], 1, 0
    lowest = float(robot.distance(start, goal))
    geo = curve_geometry(problem)
    while time.perf_counter() < deadline and not (searches and done >= searches) and \
            not (stop_cost > 0 and best_cost <= stop_cost) and best_cost > lowest * (1 + 1e-9):
        try:
            sample = sampler(problem, best_cost)
        except Converged:
            break
        try:
            path, grown = search(problem, geo, best_cost, step, rng, sample, deadline, max_nodes)
        except Converged:
            break
        done += 1
        nodes += grown
        if path is None:
            continue
        Q = shortcut(problem, path, rng)
        cost = robot.path_length(Q)
        if cost < best_cost:
            best, best_cost = Q, cost
            progress.append((time.perf_counter() - t0, cost))
    stats = {"nodes": nodes, "searches": done, "progress": progress, "first_solution_s": first_s,
             "objective": "length", "cost": best_cost}
    return Result(planner="aorrtc", success=True, states=best, stats=stats)


def _lower_bounds(A: np.ndarray, B: np.ndarray, R: float) -> np.ndarray:
    """`curve_aox_kernels.lower_bound` of pose pairs, vectorised (broadcasting)."""
    e = np.hypot(B[..., 0] - A[..., 0], B[..., 1] - A[..., 1])
    return np.maximum(e, R * np.abs((B[..., 2] - A[..., 2] + np.pi) % TWO_PI - np.pi))


@on_warm_up("curve-aox", ("carlike",))
def _warm_up(kind: str) -> None:
    """Compile the search on a shipped parking scene, a few iterations (one compiled loop serves
    both steerings)."""
    from ..scenario.scene import load_scenario
    from .base import Problem as _Problem
    problem = _Problem.from_scenario(load_scenario("parking-parallel"))
    cost = 3.0 * float(problem.robot.distance(problem.start, problem.goal.state)) + 1.0
    search(problem, curve_geometry(problem), cost, 1.0, np.random.default_rng(0), sampler(problem, cost),
           time.perf_counter() + 30.0, 64)
