"""The speed reference of the arm benchmark: plain OMPL from Python, as strong as it gets
without planarmp's machinery.  A planarmp planner plugin (PLANARMP_PLUGINS=arm_reference).

`reference:og.PRM`: og.PRM grown to exactly `samples` milestones with `neighbors` neighbours,
then OMPL's own query, driven by a pure-Python per-state checker (math only, AABB rejection)
and OMPL's discrete motion validator at a resolution at which no arm point moves more than
`resolution` (a fraction of the workspace size, 2% by default) between two checked states.
That is a resolution check, not a certified one: it can clip corners (which planarmp's `run`
then reports as a failed verification)."""
from __future__ import annotations

import math
import time

from ompl import base as ob
from ompl import geometric as og

from planarmp.planners import ompl_binding as O
from planarmp.planners.base import Param, Result
from planarmp.planners.registry import register


def _python_checker(robot, scene):
    base = (float(robot.base[0]), float(robot.base[1]))
    L = [float(v) for v in robot.lengths]
    (x0, x1), (y0, y1) = scene.bounds
    polys = []
    for P in scene.obstacles:
        pts = [(float(a), float(b)) for a, b in P]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        polys.append((pts, min(xs), max(xs), min(ys), max(ys)))

    def cross(ax, ay, bx, by, cx, cy):
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)

    def seg_hits(ax, ay, bx, by, pts):
        n = len(pts)
        inside = True  # a inside the CCW polygon?
        for i in range(n):
            px, py = pts[i]
            qx, qy = pts[(i + 1) % n]
            if cross(px, py, qx, qy, ax, ay) < 0:
                inside = False
            d1, d2 = cross(px, py, qx, qy, ax, ay), cross(px, py, qx, qy, bx, by)
            d3, d4 = cross(ax, ay, bx, by, px, py), cross(ax, ay, bx, by, qx, qy)
            if d1 * d2 <= 0 and d3 * d4 <= 0:
                return True
        return inside

    def valid(s) -> bool:
        x, y, a = base[0], base[1], 0.0
        for i, Li in enumerate(L):
            a += s[i].value
            nx, ny = x + Li * math.cos(a), y + Li * math.sin(a)
            if not (x0 <= nx <= x1 and y0 <= ny <= y1):
                return False
            lx, hx, ly, hy = min(x, nx), max(x, nx), min(y, ny), max(y, ny)
            for pts, px0, px1, py0, py1 in polys:
                if hx < px0 or lx > px1 or hy < py0 or ly > py1:
                    continue
                if seg_hits(x, y, nx, ny, pts):
                    return False
            x, y = nx, ny
        return True
    return valid


@register("reference:og.PRM", ("arm",), (
    Param("samples", int, 1000, "exact number of roadmap milestones"),
    Param("neighbors", int, 15, "nearest neighbours per milestone"),
    Param("resolution", float, 0.02, "largest arm-point travel between checked states (fraction of the workspace)"),
), "benchmark reference: og.PRM with a pure-Python checker and OMPL's discrete motion validator")
def reference_prm(problem, *, time_limit: float, seed: int, samples: int, neighbors: int, resolution: float) -> Result:
    O.seed_ompl(seed)
    robot = problem.robot
    space = O.geometric_space(robot, problem.scene.bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    calls = [0]
    check = _python_checker(robot, problem.scene)

    def counted(s):
        calls[0] += 1
        return check(s)
    ss.setStateValidityChecker(counted)
    step = resolution * problem.scene.size / float(sum(robot.lengths))  # L1 joint step
    si.setStateValidityCheckingResolution(step / (robot.dim * math.pi))  # fraction of the max extent
    s, g = si.allocState(), si.allocState()
    O.to_ompl(robot, s, problem.start)
    O.to_ompl(robot, g, problem.goal.state)
    ss.setStartAndGoalStates(s, g, 1e-9)
    prm = og.PRM(si)
    prm.setMaxNearestNeighbors(neighbors)
    ss.setPlanner(prm)
    ss.setup()
    deadline = time.perf_counter() + time_limit
    prm.growRoadmapPtc(ob.PlannerTerminationCondition(
        lambda: prm.milestoneCount() >= samples or time.perf_counter() > deadline))
    stats = {"nodes": prm.milestoneCount()}
    if prm.milestoneCount() < samples:
        stats["collision_checks"] = calls[0]
        return Result.failure("reference:og.PRM", "time limit while growing the roadmap", stats=stats)
    left = max(0.1, deadline - time.perf_counter())
    status = ss.solve(ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(left), ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition())))
    stats["collision_checks"] = calls[0]
    if not O.exact_solution(status):
        return Result.failure("reference:og.PRM", f"no exact solution ({status})", stats=stats)
    Q = O.path_array(robot, ss.getSolutionPath())
    Q[0], Q[-1] = problem.start, problem.goal.state
    return Result(planner="reference:og.PRM", success=True, states=Q, stats=stats)
