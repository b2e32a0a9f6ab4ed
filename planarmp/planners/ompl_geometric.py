"""OMPL's geometric planners behind the planarmp contract (arm and car).

Every OMPL planner here checks states with the compiled single-state checker (the same kernels
as the hand-written planners; `checker=fcl` for python-fcl) and motions with a certified motion
validator (conservative advancement), so OMPL cannot return a path that clips a corner.
Approximate solutions are failures.
"""
from __future__ import annotations

import functools
import math
import time

import numpy as np

from .._lazy import lazy_module
from .base import CHECKER_PARAM, Param, Problem, Result, extension_step
from .objectives import PARAMS as OBJECTIVE_PARAMS
from .objectives import Objective
from .ompl_errors import failures_as_results
from .prm import MAX_CANDIDATE_EDGES, NEIGHBORS, SAMPLES, directed, roadmap_neighbors, shortest_path
from .registry import register as _register

#: the OMPL adapters, imported when a plan first needs them
O = lazy_module("planarmp.planners.ompl_binding")
#: OMPL's callbacks call the single-state checker; the binding loads before the timer ("ompl")
register = functools.partial(_register, kernels=("state-checker", "ompl"), deterministic=False)

GEOMETRIC = ("arm", "car", "carlike")


def _finish(problem, name, ss, si, status, chk, planner, reproducible, extra=None) -> Result:
    stats = {"reproducible_seed": reproducible}
    stats.update(extra or {})
    try:
        graph = O.planner_data(problem.robot, si, planner)
        stats["nodes"] = int(graph.pop("count"))
        stats["edges"] = int(len(graph["edges"]))
    except Exception:  # some planners expose no planner data
        graph = None
    if not O.exact_solution(status):
        return Result.failure(name, f"no exact solution ({status}) within the time limit", stats=stats, graph=graph)
    Q = O.path_array(problem.robot, ss.getSolutionPath())
    Q[0] = problem.start
    if problem.robot.distance(Q[-1], problem.goal.state) > 0:
        if problem.robot.distance(Q[-1], problem.goal.state) > 1e-6:
            if not chk.motion_valid(Q[-1], problem.goal.state):
                return Result.failure(name, "reached the goal tolerance but the join to the exact goal collides",
                                      stats=stats, graph=graph)
            Q = np.vstack([Q, problem.goal.state])
        else:
            Q[-1] = problem.goal.state
    if "objective" in stats:
        obj = stats.pop("objective")
        stats["objective"], stats["cost"] = obj.name, obj.path_cost(problem, Q)
    if "progress" in stats:
        stats["progress"] = _closing(stats["progress"], stats.get("cost", float(problem.robot.path_length(Q))))
    return Result(planner=name, success=True, states=Q, stats=stats, graph=graph)


def _closing(progress: list, cost: float) -> list:
    """OMPL's reported best costs, ending on the returned path's own cost (planarmp's metric)."""
    out = [(t, c) for t, c in progress if c >= cost]
    t_end = progress[-1][0] if progress else 0.0
    if not out or out[-1][1] != cost:
        out.append((t_end, cost))
    return out


def _simple(name, make, *, objective=False, uses_range=True, tolerance=False, projected=False, configure=None):
    """The solve of an OMPL geometric planner built by `make(si)`: `objective`, path length
    (first solution, then `max_time`); `uses_range`, planarmp's step as OMPL's range;
    `tolerance`, a goal tolerance; `projected`, a plane projection for the arm (the KPIECE
    family); `configure(planner, params)`, the planner's own settings."""
    @failures_as_results(name)
    def solve(problem: Problem, *, time_limit: float, seed: int, checker: str, **p) -> Result:
        reproducible = O.seed_ompl(seed)
        thr = 1e-9
        if tolerance:
            thr = math.radians(p["goal_tolerance_deg"]) if problem.robot.metric_in_radians else p["goal_tolerance"]
        ss, si, chk = O.geometric_setup(problem, goal_threshold=max(thr, 1e-9), checker=checker)
        if projected:
            O.register_plane_projection(si.getStateSpace(), problem.robot, problem.scene)
        planner = make(si)
        if configure is not None:
            configure(planner, p)
        if uses_range:
            rng = extension_step(problem, p.get("step", 0.0), p.get("step_deg", 0.0), unset=0.0)
            if rng > 0:
                planner.setRange(rng)
        if "goal_bias" in p and configure is None:
            planner.setGoalBias(p["goal_bias"])
        extra = {}
        if objective:
            obj = Objective.of(problem, p.get("objective", "length"), p.get("clearance_weight", 0.0))
            ss.setOptimizationObjective(O.objective(si, problem, obj))
            extra["objective"] = obj
        ss.setPlanner(planner)
        if objective:
            progress = []
            status, first = O.solve_then_optimise(ss, planner, O.search_budget(time_limit), p["max_time"], progress)
            extra["first_solution_s"] = first
            extra["progress"] = progress
        else:
            ptc = O.ob.plannerOrTerminationCondition(O.ptc_time(O.search_budget(time_limit)),
                                                     O.ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
            status = ss.solve(ptc)
        return _finish(problem, name, ss, si, status, chk, planner, reproducible, extra)
    return solve


_RANGE = (CHECKER_PARAM,
          Param("step_deg", float, 0.0,
                "arm: extension range in degrees of the joint-space L1 metric (0: OMPL default)", lo=0, hi=1e6),
          Param("step", float, 0.0, "extension range in the robot's metric; overrides step_deg (0: unused)",
                lo=0, hi=1e9))

register("ompl:RRTConnect", GEOMETRIC, _RANGE, "OMPL RRTConnect (bidirectional RRT)",
         refuses={"dubins": "its goal tree grows backward along curves that a forward-only car cannot drive "
                            "in reverse (Dubins curves are not symmetric); use ompl:RRT, ompl:PRM or hybrid-astar"})(
    _simple("ompl:RRTConnect", lambda si: O.og.RRTConnect(si)))
register("ompl:RRT", GEOMETRIC, _RANGE + (
    Param("goal_bias", float, 0.05, "probability of sampling the goal", lo=0, hi=1),
    Param("goal_tolerance_deg", float, 0.0, "arm: stop within this L1 joint distance (deg), then join the exact goal",
          lo=0, hi=1e6),
    Param("goal_tolerance", float, 0.0, "car: stop within this metric distance, then join the exact goal",
          lo=0, hi=1e9)),
    "OMPL RRT", families=("rrt",))(_simple("ompl:RRT", lambda si: O.og.RRT(si), tolerance=True))
register("ompl:RRTstar", GEOMETRIC, _RANGE + (
    Param("max_time", float, 1.0, "seconds of optimisation after the first solution (found within the time limit)",
          lo=0, hi=1e6), *OBJECTIVE_PARAMS),
    "OMPL RRT* (asymptotically optimal; path length objective)")(
    _simple("ompl:RRTstar", lambda si: O.og.RRTstar(si), objective=True))
register("ompl:BITstar", GEOMETRIC, (CHECKER_PARAM, Param("max_time", float, 1.0,
                                                         "seconds of optimisation after the first solution",
                                                         lo=0, hi=1e6), *OBJECTIVE_PARAMS),
         "OMPL BIT* (batch informed trees; path length objective)")(
    _simple("ompl:BITstar", lambda si: O.og.BITstar(si), objective=True, uses_range=False))
register("ompl:PRMstar", GEOMETRIC,
         (CHECKER_PARAM, Param("max_time", float, 1.0, "seconds of roadmap growth after the first solution",
                               lo=0, hi=1e6), *OBJECTIVE_PARAMS),
         "OMPL PRM* (k grows with the roadmap; multi-threaded query, not reproducible)",
         refuses={"dubins": "its roadmap is undirected, and a forward-only car cannot drive a Dubins curve "
                            "backwards; use ompl:PRM (whose query planarmp makes directed), prm or hybrid-astar"})(
    _simple("ompl:PRMstar", lambda si: O.og.PRMstar(si), objective=True, uses_range=False))


@register("ompl:PRM", GEOMETRIC, (
    CHECKER_PARAM,
    SAMPLES,
    NEIGHBORS,
    Param("grow", bool, True, "when the roadmap does not connect start and goal, grow it to twice the "
                              "milestones and query again, until it does or the time limit is reached")),
    "OMPL PRM: exactly `samples` milestones grown single-threaded (growRoadmap), then a "
    "deterministic query: start and goal joined to their k nearest milestones, shortest path",
    families=("prm",), kernels=("state-checker", "ompl", "roadmap"))
@failures_as_results("ompl:PRM")
def _ompl_prm(problem: Problem, *, time_limit: float, seed: int, samples: int, neighbors: int,
              checker: str, grow: bool) -> Result:
    neighbors = roadmap_neighbors("ompl:PRM", problem.robot, samples, neighbors)
    reproducible = O.seed_ompl(seed)
    t0 = time.perf_counter()
    ss, si, chk = O.geometric_setup(problem, checker=checker)
    prm = O.og.PRM(si)
    prm.setMaxNearestNeighbors(int(neighbors))
    ss.setPlanner(prm)
    ss.setup()  # required before growRoadmap
    deadline = t0 + time_limit
    target, rounds = samples, 0
    while True:
        rounds += 1
        prm.growRoadmapPtc(O.ptc_fn(lambda: prm.milestoneCount() >= target or time.perf_counter() > deadline))
        graph = O.planner_data(problem.robot, si, prm, full=True)  # its query reads the whole roadmap
        stats = {"nodes": int(graph.pop("count")), "edges": int(len(graph["edges"])),
                 "reproducible_seed": reproducible, "rounds": rounds}
        if prm.milestoneCount() < target:
            return Result.failure("ompl:PRM", f"time limit reached after {prm.milestoneCount()} of {target} milestones",
                                  stats=stats, graph=graph)
        path = _query(problem, graph, neighbors, chk)
        if path is not None:
            return Result(planner="ompl:PRM", success=True, states=path, stats=stats, graph=graph)
        if not grow or time.perf_counter() > deadline or 2 * target * neighbors > MAX_CANDIDATE_EDGES:
            return Result.failure("ompl:PRM", f"the roadmap does not connect start and goal (N={target})",
                                  stats=stats, graph=graph)
        target *= 2


def _query(problem, graph, k, chk):
    """Join start and goal to their k nearest milestones with certified motions; Dijkstra.
    For a car-like car each direction of a roadmap edge is its own curve: the search runs on
    the directed graph, path edges are certified in the direction driven, a failed one is
    dropped and the search repeats (lazily, as Lazy PRM does)."""
    robot = problem.robot
    V, E = graph["vertices"], graph["edges"]
    n = len(V)
    s, g = n, n + 1
    start, goal = problem.start, problem.goal.state
    if not directed(robot):
        W = robot.distance(V[E[:, 0]], V[E[:, 1]]) if len(E) else np.zeros(0)
        I, J, Wl = [E[:, 0]], [E[:, 1]], [W]
    else:
        E2 = np.vstack([E, E[:, ::-1]]) if len(E) else np.zeros((0, 2), int)
        W = robot.distance(V[E2[:, 0]], V[E2[:, 1]]) if len(E2) else np.zeros(0)
        I, J, Wl = [E2[:, 0]], [E2[:, 1]], [W]
    for idx, q in ((s, start), (g, goal)):
        Q = np.repeat(q[None], len(V), 0)
        d = robot.distance(Q, V) if idx == s else robot.distance(V, Q)
        for j in np.argsort(d, kind="stable")[:k]:
            if (chk.motion_valid(q, V[j]) if idx == s else chk.motion_valid(V[j], q)):
                I.append(np.array([idx if idx == s else j])); J.append(np.array([j if idx == s else idx]))
                Wl.append(np.array([d[j]]))
    if chk.motion_valid(start, goal):
        I.append(np.array([s])); J.append(np.array([g]))
        Wl.append(np.array([robot.distance(start, goal)]))
    VV = np.vstack([V, start, goal])
    I, J, W = np.concatenate(I), np.concatenate(J), np.concatenate(Wl)
    if not directed(robot):
        return shortest_path(VV, I, J, W, s, g)
    alive = np.ones(len(I), bool)
    index = {(int(a), int(b)): e for e, (a, b) in enumerate(zip(I, J))}
    checked: set = set()
    for _ in range(10_000):
        path_idx = shortest_path(np.arange(len(VV))[:, None].astype(float), I[alive], J[alive], W[alive], s, g,
                                 directed=True)
        if path_idx is None:
            return None
        chain = path_idx[:, 0].astype(int)
        bad = None
        for a, b in zip(chain[:-1], chain[1:]):
            if (a, b) in checked or a >= n or b >= n:
                continue  # start and goal edges were certified in their direction above
            if chk.motion_valid(VV[a], VV[b]):
                checked.add((a, b))
            else:
                bad = (a, b)
                break
        if bad is None:
            return VV[chain]
        alive[index[bad]] = False
    return None
