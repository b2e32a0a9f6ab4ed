"""needle-lattice: A* over the discrete turn rates, for near-shortest feasible needle paths.

Motion primitives: every allowed turn rate held for `step` time units.  Nodes are exact tip
states (never snapped); two states in the same cell (`cell` units of position, heading rounded
to `heading_bin_deg`) are duplicates and only the first is expanded, which makes the search
resolution-complete.  Cost is arc length; the heuristic is the straight distance to the goal
disc, or where it exists the obstacle-free forward Dubins (turn, then straight) distance into
the disc.  From every expanded node the search also tries that Dubins "shot" (Hybrid-A*'s
analytic expansion): if both of its arcs are free, a goal node with the exact cost is queued,
which ends paths with one clean turn and a straight run instead of a zig-zag.  Arcs are certified
by conservative advancement: one clearance evaluation
at the parent covers every child arc shorter than that clearance.  The last arc is cut where
it first enters the goal disc, so the path ends on the goal boundary rather than past it.
"""
from __future__ import annotations

import heapq
import math
import time

import numpy as np

from ..spaces.disc_bounds import cs_to_point, shortest_to_disc
from .base import Param, Problem, Result, lattice_search_failure, tree_graph
from .needle_common import ArcChecker, control_result, goal_disc_blocked
from .registry import register


def cost_to_go_bound(q, gx, gy, tol: float, R: float) -> float:
    """A lower bound on the length of any forward path from q into the goal disc (centre gx, gy,
    radius tol) for a needle whose tightest turn has radius R: the straight distance, and
    beyond 2R + tol the shortest turn-then-straight (CS) length to the centre, minus tol.  The
    bound turns both ways at R, the tightest turn of either side, so it holds for every turn
    rate set, symmetric or not (a vehicle that can do more has shorter paths).  Minus tol is
    sound because the free-heading CS length is 1-Lipschitz in the target outside the turning
    circles, where all of the disc lies when e > 2R + tol."""
    e = math.hypot(q[0] - gx, q[1] - gy)
    if math.isfinite(R) and e > tol + 2 * R:
        e = max(e, cs_to_point(q[0], q[1], q[2], gx, gy, R, (1.0, -1.0)))
    return max(0.0, e - tol)


@register("needle-lattice", ("needle",), (
    Param("step", float, 1.0, "duration of one motion primitive (time units)", lo=0, lo_open=True, hi=1e6),
    Param("cell", float, 0.5, "duplicate-pruning cell size (workspace units)", lo=0, lo_open=True, hi=1e9),
    Param("heading_bin_deg", float, 5.0, "duplicate-pruning heading bin (degrees)", lo=0, lo_open=True, hi=360),
    Param("weight", float, 1.5, "heuristic weight (1: optimal on the lattice; > 1 faster, bounded suboptimal)",
          lo=1, hi=1000),
    Param("switch_cost", float, 0.1, "cost added per change of turn rate (workspace units): prefers fewer "
                                     "switches among equal-length paths", lo=0, hi=1e9),
    Param("max_expansions", int, 2_000_000, "expansions before giving up", lo=1, hi=100_000_000),
), "A* over a lattice of the discrete turn rates (near-shortest, resolution-complete)", kernels=("state-checker",))
def needle_lattice(problem: Problem, *, time_limit: float, seed: int, step: float, cell: float,
                   heading_bin_deg: float, weight: float, switch_cost: float, max_expansions: int) -> Result:
    robot, goal = problem.robot, problem.goal
    blocked = goal_disc_blocked(problem)
    if blocked:
        return Result.failure('needle-lattice', blocked)
    arcs = ArcChecker(problem.single_checker())
    rates = [float(w) for w in robot.turn_rates]
    v = robot.v
    gx, gy, tol = float(goal.position[0]), float(goal.position[1]), float(goal.tolerance)
    hbin = math.radians(heading_bin_deg)
    nbins = max(1, round(2 * math.pi / hbin))

    def key(q):
        return int(math.floor(q[0] / cell)), int(math.floor(q[1] / cell)), int(round(q[2] / hbin)) % nbins

    wmax = float(np.abs(robot.turn_rates).max())
    # the Dubins shot drives the turns it has: full lock each way that exists, and straight
    sides = tuple(s for s in (1.0, -1.0) if wmax > 0 and np.any(np.isclose(robot.turn_rates, s * wmax))
                  and np.any(np.isclose(robot.turn_rates, 0.0)))
    R = v / wmax if wmax > 0 else math.inf  # the tightest turn, either side

    def shot(q):
        """(length, segments) of the obstacle-free Dubins CS path into the goal disc, or None."""
        if not sides:
            return None
        L, side, turn, straight = shortest_to_disc(q, (gx, gy), tol, R, sides=sides)
        if not math.isfinite(L):
            return None
        return L, [(side * wmax, turn / wmax), (0.0, straight / v)]

    def h(q):
        return weight * cost_to_go_bound(q, gx, gy, tol, R)

    states = [tuple(float(c) for c in problem.start)]
    parent, via, dur, gcost = [-1], [-1], [0.0], [0.0]
    closed: set = set()
    shots: dict[int, list] = {}
    heap = [(h(states[0]), 0.0, 0, False)]
    deadline = time.perf_counter() + time_limit
    expansions = 0
    found = -1
    while heap:
        f, neg_g, i, is_goal = heapq.heappop(heap)
        g = -neg_g
        if is_goal:
            found = i
            break
        q = states[i]
        k = key(q)
        if k in closed:
            continue
        closed.add(k)
        expansions += 1
        if expansions > max_expansions or (expansions & 255 == 0 and time.perf_counter() > deadline):
            break
        c0 = arcs.clearance(q)
        cs = shot(q)
        if cs is not None and _segments_valid(arcs, robot, q, cs[1], c0):
            segs = [(rates.index(_nearest(rates, w)), t) for w, t in cs[1] if t > 1e-12]
            states.append(robot.propagate1(robot.propagate1(q, cs[1][0][0], cs[1][0][1]), 0.0, cs[1][1][1]))
            parent.append(i); via.append(-2); dur.append(0.0); gcost.append(g + cs[0])
            shots[len(states) - 1] = segs
            heapq.heappush(heap, (g + cs[0], -(g + cs[0]), len(states) - 1, True))
        for r, w in enumerate(rates):
            if not arcs.arc_valid(q, w, step, c0=c0):
                continue
            t_in = _entry_time(robot, q, w, step, gx, gy, tol)
            t = step if t_in is None else t_in
            child = robot.propagate1(q, w, t)
            if t_in is None and key(child) in closed:
                continue
            states.append(child); parent.append(i); via.append(r); dur.append(t)
            gc = g + v * t + (switch_cost if 0 <= via[i] != r else 0.0)
            gcost.append(gc)
            j = len(states) - 1
            if t_in is None:
                heapq.heappush(heap, (gc + h(child), -gc, j, False))
            else:
                heapq.heappush(heap, (gc, -gc, j, True))
    stats = {"expansions": expansions, "nodes": len(states)}
    graph = tree_graph(states, parent)
    if found < 0:
        return lattice_search_failure("needle-lattice", heap, expansions, max_expansions, deadline, stats, graph)
    idx, D, i = [], [], found
    for r, t in reversed(shots.get(found, [])):
        idx.append(r); D.append(t)
    if found in shots:
        i = parent[found]
        stats["dubins_shot"] = True
    while parent[i] >= 0:
        idx.append(via[i]); D.append(dur[i]); i = parent[i]
    return control_result("needle-lattice", problem, idx[::-1], D[::-1], stats, graph)


def _nearest(rates, w):
    return min(rates, key=lambda r: abs(r - w))


def _segments_valid(arcs: ArcChecker, robot, q, segments, c0) -> bool:
    for w, t in segments:
        if t <= 1e-12:
            continue
        if not arcs.arc_valid(q, w, t, c0=c0):
            return False
        q = robot.propagate1(q, w, t)
        c0 = None
    return True


def _entry_time(robot, q, w: float, T: float, gx: float, gy: float, tol: float, samples: int = 16) -> float | None:
    """First time in (0, T] at which the tip is inside the goal disc along the arc, or None.

    Coarse samples find the first inside sample, bisection refines the crossing (to 1e-9 of T);
    the refined time is always one where the tip is inside."""
    if math.hypot(q[0] - gx, q[1] - gy) - robot.v * T > tol:
        return None
    inside = lambda t: math.hypot(*(np.subtract(robot.propagate1(q, w, t)[:2], (gx, gy)))) <= tol
    prev = 0.0
    for j in range(1, samples + 1):
        t = T * j / samples
        if inside(t):
            lo, hi = prev, t
            while hi - lo > 1e-9 * T:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if inside(mid) else (mid, hi)
            return hi
        prev = t
    return None
