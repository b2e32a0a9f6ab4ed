"""hybrid-astar: A* over (x, y, heading) for car-like cars (Dolgov et al.'s Hybrid A*).

Motion primitives: arcs of length `step` at full lock left, straight and full lock right,
forward, and for a Reeds-Shepp car also in reverse.  Nodes are exact poses (never snapped);
two poses in the same cell (`cell` units of position, `heading_bins` of heading) are duplicates
and only the first is expanded, which makes the search resolution-complete.  Cost: arc length,
times `reverse_cost` in reverse, plus `switch_cost` per change of driving direction (a cusp) and
`steer_cost` per change of steering.  Heuristic: the larger of the obstacle-free curve length to
the goal (Dubins or Reeds-Shepp, kinematics without obstacles) and the pose point's 2D distance
to the goal around obstacles on a grid (obstacles without kinematics: cells nearer an obstacle
than half the car's width are walls).  The curve length is a lower bound; the grid distance is
one up to its 8-connected grid's excess over straight lines (at most 8.2%): scaling it down by
that much to make it strictly admissible made the slalom search 4.7x slower for the same path,
so it is used as it is (Hybrid A* is near-optimal at its resolution either way).  Analytic
expansion: from an expanded node in rough view of the goal (its grid distance within 10% of the
straight one) the shortest curve to the exact goal pose is tried (certified like every motion);
when it is free it ends the path; the curve is also tried from every node within two turning
radii and a car length of the goal.  Every primitive is certified by the compiled cover
(clearance over the body's travel bound), so nothing is clipped.

The path found is then polished (`smooth`): shortcut (random pairs of its states, then a greedy
pass from the start, joined by their shortest curve where it is free, which never lengthens it:
the shortest curve is the shortest of all feasible ones between two poses), resampled half a car
length apart, and its poses moved at random where that shortens the two curves meeting there
(certified), then shortcut again, until a round gains less than 0.5% (at most four).  The lattice
fixes where a manoeuvre's cusps and turns may lie; moving them is what brings a path to within a
few per cent of the shortest any planner finds (TPCAP case 1: 11.4 m shortcut, 9.9 m polished).
A car with drive limits (`for_time`) also gets the lattice path shortcut for its estimated drive
time (`trajectory.estimate`), and the path whose trajectory drives faster is returned, with that
trajectory.

When a search exhausts its lattice without reaching the goal (a resolution too coarse for a
tight slot), the search is repeated finer, until the time limit: cells and primitives 1.5x
shorter, 1.5x the heading bins, and half-lock arcs beside full lock and straight.  The result's
`stats["resolution"]` is the one that succeeded.
"""
from __future__ import annotations

import heapq
import math
import time

import numpy as np

from ..errors import PlannerError
from .base import Param, Problem, Result, lattice_search_failure, tree_graph
from .registry import register


def _key(q, cell: float, nbins: int) -> tuple[int, int, int]:
    return (int(math.floor(q[0] / cell)), int(math.floor(q[1] / cell)),
            int(math.floor((q[2] + math.pi) / (2 * math.pi) * nbins)) % nbins)


@register("hybrid-astar", ("carlike",), (
    Param("cell", float, 0.0, "duplicate-pruning cell of the first resolution (units; 0: the car's width / 4.5)",
          lo=0, hi=1e9),
    Param("heading_bins", int, 72, "duplicate-pruning heading bins over 360 degrees (at least one per full-lock "
                                   "primitive's turn)", lo=4, hi=3600),
    Param("step", float, 0.0, "arc length of one motion primitive (units; 0: 1.5 cells x sqrt 2)", lo=0, hi=1e9),
    Param("reverse_cost", float, 1.0, "cost per unit driven in reverse, relative to forward (1: the path length; "
                                      "> 1 prefers driving forward)", lo=1, hi=1e6),
    Param("switch_cost", float, -1.0, "cost of a change of driving direction (a cusp; units of length; negative: "
                                      "from the car: with drive limits the distance at full speed that a stop, a "
                                      "start and a lock-to-lock turn of the wheels take, v^2/a + 2 v steer_max/"
                                      "steer_rate; else 1)", lo=-1, hi=1e9),
    Param("steer_cost", float, -1.0, "cost of a change of steering (units of length; negative: from the car: with "
                                     "drive limits v steer_max/steer_rate, the distance at full speed of a turn "
                                     "from straight to full lock; else 0.1)", lo=-1, hi=1e9),
    Param("weight", float, 1.0, "heuristic weight (1: the heuristic is a lower bound; > 1 faster)", lo=1, hi=100),
    Param("shot_every", int, 1, "try the analytic curve to the goal every this many expansions", lo=1, hi=1_000_000),
    Param("max_expansions", int, 2_000_000, "expansions before giving up", lo=1, hi=100_000_000),
    Param("smooth", bool, True, "polish the lattice path: shortcut with shortest curves, then move its poses "
                                "where that shortens it (certified; seeded by `seed`)"),
    Param("for_time", bool, True, "a car with drive limits: also shortcut the lattice path for drive time "
                                  "(fewer cusps and steering reversals) and keep whichever path drives faster"),
), "hand-written Hybrid A*: full-lock and straight arcs (reverse too for Reeds-Shepp), cusp and steering costs, "
   "max(curve, 2D grid) heuristic, analytic curve shots to the goal",
   families=(), kernels=("state-checker", "navigation"))
def hybrid_astar(problem: Problem, *, time_limit: float, seed: int, cell: float, heading_bins: int, step: float,
                 reverse_cost: float, switch_cost: float, steer_cost: float, weight: float, shot_every: int,
                 max_expansions: int, smooth: bool, for_time: bool) -> Result:
    robot = problem.robot
    chk = problem.single_checker()
    switch_cost, steer_cost = _maneuver_costs(robot, switch_cost, steer_cost)
    # defaults from the car: cells of width / 4.5 (0.4 for a 1.8-wide car), primitives 1.5 cell
    # diagonals long, and at least as many heading bins as a full-lock primitive turns per turn
    cell0 = cell if cell > 0 else robot.width / 4.5
    step0 = step if step > 0 else 1.5 * math.sqrt(2) * cell0
    for what, v in (("cell", cell0), ("step", step0)):
        if v < 1e-6 * problem.scene.size:
            raise PlannerError(f"hybrid-astar: {what} {v:g} is below 1e-6 of the workspace's size "
                               f"({problem.scene.size:g}): a lattice that fine cannot be searched")
    bins0 = max(heading_bins, min(3600, int(math.ceil(2 * math.pi * robot.turning_radius / step0))))
    deadline = time.perf_counter() + time_limit
    # the grid heuristic keeps the first resolution's cell at every level: its job is the way
    # around obstacles, which a finer lattice does not change (and a grid of the finest cells
    # took most of a tight slot's search to build)
    from ..fields.navigation import NavigationGrid
    nav = Heuristic(NavigationGrid(problem.scene, cell0, 0.45 * robot.width, penalty=1e6))
    stats: dict = {"expansions": 0, "nodes": 0, "attempts": 0}
    level, res, exhausted_levels = 0, None, 0
    while True:
        # each refinement: cells and steps / 1.5, heading bins x 1.5, and half-lock steering added
        f = 1.5 ** level
        resolution = {"cell": cell0 / f, "step": step0 / f, "heading_bins": int(round(bins0 * f)),
                      "steering": 3 if level == 0 else 5}
        # a Reeds-Shepp car's path is as good driven backwards: at each resolution a second search
        # runs from the goal, interleaved with the first.  The first to find a path ends both; one
        # that exhausts its lattice proves the resolution too coarse (a tight parking slot is
        # exhausted from its own side in a few hundred expansions) and both move on, finer
        sides = [(problem, False)] + ([(_swapped(problem), True)] if robot.reverses else [])
        running = [(_search(pb, chk, nav, resolution, deadline, reverse_cost, switch_cost, steer_cost, weight,
                            shot_every, max_expansions - stats["expansions"], backward), backward)
                   for pb, backward in sides]
        stats["attempts"] += len(running)
        res, exhausted = None, False
        while running and res is None:
            for gen, backward in list(running):
                try:
                    next(gen)
                    continue
                except StopIteration as stop:
                    r, ex = stop.value
                running.remove((gen, backward))
                stats["expansions"] += r.stats["expansions"]
                stats["nodes"] += r.stats["nodes"]
                if r.success:
                    if backward:
                        r.states = _reversed(robot, r.states)
                        r.stats["searched_from"] = "goal"
                    res = r
                elif ex or not running:
                    res, exhausted = r, ex
                if res is not None:
                    break
        for gen, _ in running:
            gen.close()
        if exhausted:
            exhausted_levels += 1
        if res.success or not exhausted or time.perf_counter() > deadline or level >= 12:
            break
        level += 1
    res.stats.update(stats)
    res.stats["resolution"] = resolution
    if res.success and smooth:
        from .shortcut import polish
        raw = res.states
        res.states = polish(problem, raw, np.random.default_rng(seed), scale=robot.length / 2, deadline=deadline)
        if for_time and robot.limits is not None and time.perf_counter() < deadline:
            res.states, res.trajectory = _fastest_drive(problem, raw, res.states, seed, deadline)
    if not res.success and exhausted_levels:
        fine = (f"cell {resolution['cell']:.3g}, step {resolution['step']:.3g}, "
                f"{resolution['heading_bins']} heading bins")
        if exhausted:
            res.reason += f" (every one of {exhausted_levels} resolutions, the finest: {fine})"
        else:
            res.reason = (f"the goal is unreachable at {exhausted_levels} resolutions (each lattice exhausted); "
                          f"the time limit came during the next, finer one ({fine}, {res.reason})")
    return res


def _maneuver_costs(robot, switch_cost: float, steer_cost: float) -> tuple[float, float]:
    """The cusp and steering-change costs, negative ones from the car: with drive limits, the
    distance at full speed that the time they cost would cover (a cusp: stopping and starting,
    v/a, and turning the wheels lock to lock; a steering change: straight to full lock), so the
    lattice weighs them as a trajectory does; without limits 1 and 0.1."""
    lim = robot.limits
    if lim is not None:
        v, turn = lim.speed, lim.max_steer(robot.turning_radius) / lim.steer_rate
        auto = (v * v / lim.accel + 2.0 * v * turn, v * turn)
    else:
        auto = (1.0, 0.1)
    return (switch_cost if switch_cost >= 0 else auto[0]), (steer_cost if steer_cost >= 0 else auto[1])


def _fastest_drive(problem: Problem, raw: np.ndarray, polished: np.ndarray, seed: int, deadline: float):
    """Of the polished path and the lattice path shortcut for drive time (`time_shortcut`), the
    one whose trajectory is shorter in time, with that trajectory: the shortest path is often not
    the fastest to drive (a cusp costs a stop, a start and a turn of the wheels).  The second
    candidate is left out once `deadline` has passed."""
    from ..trajectory import trajectory
    from .shortcut import time_shortcut
    best_Q, best = polished, trajectory(problem.robot, problem.scene, polished)
    if time.perf_counter() > deadline:
        return best_Q, best
    timed = time_shortcut(problem, raw, np.random.default_rng(seed), rounds=30, deadline=deadline)
    if len(timed) != len(polished) or not np.array_equal(timed, polished):
        other = trajectory(problem.robot, problem.scene, timed)
        if other.duration < best.duration:
            best_Q, best = timed, other
    return best_Q, best


def _swapped(problem: Problem) -> Problem:
    """The same query from the goal to the start (for a car that drives both ways)."""
    from ..scenario.scene import Goal
    return Problem(problem.scene, problem.robot, problem.goal.state, Goal(state=problem.start), problem.name,
                   problem.goal_index, checker=problem.checker)


def _reversed(robot, Q: np.ndarray) -> np.ndarray:
    """The path through states Q driven from its end to its start, as states joined by shortest
    curves: each curve's reverse is sampled at its segment ends (so every cusp) and halved until
    every piece is its own shortest curve (a reversed shortest curve may tie with another word)."""
    out = [Q[-1]]
    for a, b in zip(Q[::-1][:-1], Q[::-1][1:]):  # the curve b -> a, driven a -> b
        c = robot.curve(b, a)
        if not c.segments:  # the same pose, up to rounding
            out.append(b)
            continue
        ends = np.cumsum([0.0] + [abs(v) for _, v in c.segments])
        ends[-1] = c.length
        for s0, s1 in zip(ends[::-1][:-1], ends[::-1][1:]):  # segments from the last, each driven back
            n = 1
            while True:
                pts = [c.pose_at(s0 + (s1 - s0) * m / n) for m in range(n + 1)]
                pts[0] = out[-1]
                if s1 == 0.0:
                    pts[-1] = b
                if n >= 64 or all(abs(robot.distance1(p, r) - abs(s1 - s0) / n) <= 1e-6 * (1.0 + abs(s1 - s0))
                                  for p, r in zip(pts[:-1], pts[1:])):
                    break
                n *= 2
            out.extend(pts[1:])
    return np.array(out)


class Heuristic:
    """A navigation grid and its distance fields, one per goal point (built once a plan)."""

    def __init__(self, grid):
        self.grid = grid
        self._fields: dict = {}

    def field(self, point) -> np.ndarray:
        key = (float(point[0]), float(point[1]))
        if key not in self._fields:
            self._fields[key] = self.grid.field(key)
        return self._fields[key]


def _search(problem: Problem, chk, heuristic: Heuristic, resolution: dict, deadline: float, reverse_cost: float,
            switch_cost: float, steer_cost: float, weight: float, shot_every: int, max_expansions: int,
            backward: bool = False):
    """One Hybrid A* search at one resolution, as a generator that pauses every 32 expansions
    (so that two searches interleave); it returns (result, was the lattice exhausted?).
    `backward`: the search runs from the goal, so the path will be driven the other way: its
    forward primitives are the car's reverse motions and carry `reverse_cost`."""
    reverse = 1.0 if backward else -1.0  # the primitive direction that the car drives in reverse
    robot = problem.robot
    R = robot.turning_radius
    cell, step, heading_bins = resolution["cell"], resolution["step"], resolution["heading_bins"]
    goal = np.asarray(problem.goal.state, float)

    from ..fields.navigation import distance_and_gradient
    nav = heuristic.grid
    F = heuristic.field(goal[:2])
    gx, gy = float(goal[0]), float(goal[1])
    #: a node this near the goal tries the analytic curve whether or not the goal is in plain view
    near = 2.0 * R + robot.length

    def h(q) -> tuple[float, bool]:
        """(heuristic, try the shot?): the shot is tried near the goal, or when the grid
        distance around obstacles is close to the straight one (the goal in rough view)."""
        curve = robot.distance1(q, goal)
        grid = distance_and_gradient(F, nav.ox, nav.oy, nav.h, gx, gy, nav.blend, q[0], q[1])[0]
        straight = math.hypot(q[0] - gx, q[1] - gy)
        shoot = straight <= near or grid <= 1.1 * straight + 2 * cell
        return weight * max(curve, grid if grid < 1e5 else curve), shoot

    directions = (1.0, -1.0) if robot.reverses else (1.0,)
    locks = (-1.0, 0.0, 1.0) if resolution["steering"] == 3 else (-1.0, -0.5, 0.0, 0.5, 1.0)
    prims = [(k / R, d) for d in directions for k in locks]  # (curvature, direction)

    states = [tuple(float(v) for v in problem.start)]
    parent, prim, gcost, clear = [-1], [-1], [0.0], [chk.clearance(problem.start)]
    closed: set = set()
    h0, v0 = h(problem.start)
    view = [v0]
    heap = [(h0, 0.0, 0)]
    out = np.empty(3)
    expansions, found, shot_len = 0, -1, 0.0
    while heap:
        _, g, i = heapq.heappop(heap)
        q = states[i]
        k = _key(q, cell, heading_bins)
        if k in closed:
            continue
        closed.add(k)
        expansions += 1
        if expansions & 31 == 0:
            if time.perf_counter() > deadline:
                break
            yield
        if expansions > max_expansions:
            break
        if view[i] and (expansions % shot_every == 0 or expansions == 1):
            if chk.motion_valid(q, goal):
                found, shot_len = i, robot.distance1(q, goal)
                break
        for j, (kappa, d) in enumerate(prims):
            c1 = chk.car_arc(q, kappa, step, d, clear[i], out)
            if c1 < 0:
                continue
            child = (float(out[0]), float(out[1]), float(out[2]))
            if _key(child, cell, heading_bins) in closed:
                continue
            cost = step * (reverse_cost if d == reverse else 1.0)
            if prim[i] >= 0:
                pk, pd = prims[prim[i]]
                cost += (switch_cost if pd != d else 0.0) + (steer_cost if pk != kappa else 0.0)
            gc = g + cost
            hc, vc = h(child)
            states.append(child); parent.append(i); prim.append(j); gcost.append(gc); clear.append(c1); view.append(vc)
            heapq.heappush(heap, (gc + hc, gc, len(states) - 1))
    stats = {"expansions": expansions, "nodes": len(states), "cell": cell, "step": step}
    graph = tree_graph(states, parent)
    if found < 0:
        exhausted = not heap and expansions <= max_expansions and time.perf_counter() <= deadline
        return lattice_search_failure("hybrid-astar", heap, expansions, max_expansions, deadline, stats, graph), \
            exhausted
    chain = [found]
    while parent[chain[-1]] >= 0:
        chain.append(parent[chain[-1]])
    chain.reverse()
    path = [np.array(states[chain[0]])]
    for a, b in zip(chain[:-1], chain[1:]):
        path.extend(_as_shortest_curves(robot, np.array(states[a]), np.array(states[b]), prims[prim[b]], step))
    if robot.distance(path[-1], goal) > 0:
        path.append(goal)
    Q = np.array(path)
    stats["shot_length"] = shot_len
    return Result(planner="hybrid-astar", success=True, states=Q, stats=stats, graph=graph), False


def _as_shortest_curves(robot, a, b, primitive, step) -> list[np.ndarray]:
    """The states after a (exclusive) through b such that the shortest curve between each
    consecutive pair is the primitive arc itself (a result's states are joined by shortest
    curves): the arc is halved until its pieces are their own shortest curves."""
    kappa, d = primitive
    n = 1
    while n <= 64:
        pts = [a] + [_arc_pose(a, kappa, d, step * m / n) for m in range(1, n)] + [b]
        if all(abs(robot.distance(p, r) - step / n) <= 1e-6 * step for p, r in zip(pts[:-1], pts[1:])):
            return pts[1:]
        n *= 2
    return pts[1:]  # the certified verification decides; a mismatch would show there


def _arc_pose(q, kappa, d, s) -> np.ndarray:
    x, y, th = q
    w = d * kappa
    if abs(w) < 1e-15:
        return np.array([x + d * s * math.cos(th), y + d * s * math.sin(th), th])
    th1 = th + w * s
    return np.array([x + d / w * (math.sin(th1) - math.sin(th)), y - d / w * (math.cos(th1) - math.cos(th)),
                     (th1 + math.pi) % (2 * math.pi) - math.pi])
