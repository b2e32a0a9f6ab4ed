"""Needle: exact controls, every planner on every seed goal, lattice optimality, clean failures."""
from __future__ import annotations

import math

import numpy as np
import pytest
from oracle import assert_path_valid, shapely_state_valid

from planarmp.planners import pipeline
from planarmp.planners.base import Problem
from planarmp.scenario.scene import Goal, load_scenario, parse_scenario
from planarmp.spaces.disc_bounds import cs_lengths, cs_to_point, shortest_to_disc

PLANNERS = ["needle-rrt", "needle-lattice", "ompl-control:RRT", "ompl-control:KPIECE1", "ompl-control:EST"]
GOALS = [("seed-needle-1", g) for g in range(3)] + [("seed-needle-2", g) for g in range(3)]


def integrate(start, controls, durations, r_uphi):
    """Independent exact unicycle integration (closed form, written separately from planarmp)."""
    x, y, th = start
    out = [(x, y, th)]
    for (_uphi, w), T in zip(controls, durations):
        v = r_uphi
        if w == 0:
            x, y = x + v * T * math.cos(th), y + v * T * math.sin(th)
        else:
            x, y = x + v / w * (math.sin(th + w * T) - math.sin(th)), y - v / w * (math.cos(th + w * T) - math.cos(th))
            th = th + w * T
        out.append((x, y, th))
    return np.array(out)


def dense_arc_states(start, controls, durations, v, ds=0.01):
    S = [np.asarray(start, float)]
    q = np.asarray(start, float)
    for (_, w), T in zip(controls, durations):
        n = max(2, int(math.ceil(T * (v + 1.9 * abs(w)) / ds)))
        for t in np.linspace(0, T, n)[1:]:
            S.append(integrate(q, [(1, w)], [t], v)[-1])
        q = integrate(q, [(1, w)], [T], v)[-1]
    return np.array(S)


@pytest.fixture(scope="module")
def results():
    out = {}
    for name, g in GOALS:
        sc = load_scenario(name)
        for p in PLANNERS:
            pb = Problem.from_scenario(sc, g)
            out[name, g, p] = (pb, pipeline.run(pb, p, seed=2, time_limit=20))
    return out


@pytest.mark.parametrize("name,g", GOALS)
@pytest.mark.parametrize("planner", PLANNERS)
def test_every_planner_reaches_every_seed_goal(results, name, g, planner):
    pb, res = results[name, g, planner]
    assert res.success, res.reason
    robot = pb.robot
    U, D = np.asarray(res.controls), np.asarray(res.durations)
    assert np.all(U[:, 0] == robot.speed)
    assert all(np.isclose(robot.turn_rates, w).any() for w in U[:, 1])
    X = integrate(pb.start, U, D, robot.v)
    dx = np.asarray(res.states) - X
    dx[:, 2] = (dx[:, 2] + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(dx).max() < 1e-6, "controls do not reproduce the states"
    assert math.isclose(res.path_length, robot.v * D.sum())
    # dense independent check along the exact arcs (shapely, 0.01 units of body travel)
    S = dense_arc_states(pb.start, U, D, robot.v)
    assert shapely_state_valid(robot, pb.scene, S).all()
    assert np.hypot(*(S[-1, :2] - pb.goal.position)) <= pb.goal.tolerance + 1e-9
    assert_path_valid(pb, res)


@pytest.mark.parametrize("name,g", GOALS)
def test_lattice_is_shortest_and_near_the_dubins_bound(results, name, g):
    pb, lat = results[name, g, "needle-lattice"]
    for other in PLANNERS:
        if other != "needle-lattice":
            assert lat.path_length <= results[name, g, other][1].path_length + 1e-9, other
    bound = shortest_to_disc(pb.start, pb.goal.position, pb.goal.tolerance, pb.robot.min_turn_radius)[0]
    assert bound <= lat.path_length + 1e-6  # a lower bound really is one
    assert lat.path_length <= 1.15 * bound


def test_cs_lengths_match_a_simulated_turn_then_straight():
    rng = np.random.default_rng(0)
    R = 1.5
    for _ in range(200):
        pose = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))
        P = rng.uniform(-10, 10, (1, 2))
        L, side, turn = cs_lengths(pose, P, R)
        if not np.isfinite(L[0]):
            continue
        # turn by `turn` on the side's circle, then drive straight; must land on P
        x, y, th = pose
        w = side[0] / R
        q = integrate((x, y, th), [(1, w)], [turn[0] / abs(w)], 1.0)[-1]
        straight = L[0] - R * turn[0]
        end = integrate(q, [(1, 0.0)], [straight], 1.0)[-1]
        assert np.allclose(end[:2], P[0], atol=1e-6)
        assert math.isclose(cs_to_point(*pose, *P[0], R), L[0], rel_tol=1e-9)
        # no sampled CS path with another turn angle reaches P more cheaply
        for phi in np.linspace(0, 2 * math.pi, 73):
            for s in (1, -1):
                q2 = integrate((x, y, th), [(1, s / R)], [phi * R], 1.0)[-1]
                d = P[0] - q2[:2]
                ahead = d @ np.array([math.cos(q2[2]), math.sin(q2[2])])
                if ahead > 0 and abs(math.cos(q2[2]) * d[1] - math.sin(q2[2]) * d[0]) < 1e-3:
                    assert R * phi + np.hypot(*d) >= L[0] - 1e-3


CORRIDOR = """
format = 1
name = "needle-dead-end"
[workspace]
bounds = [[0, 12], [0, 10]]
[[obstacle]]
name = "floor"
vertices = [[1, 0], [12, 0], [12, 4], [1, 4]]
[[obstacle]]
name = "ceiling"
vertices = [[1, 6], [12, 6], [12, 10], [1, 10]]
[robot]
type = "needle"
length = 1.6
width = 1.0
wheel_radius = 0.8
speed = 1.0
turn_rates_deg = [-30, 0, 30]
[start]
pose = [4, 5, 0]
[[goal]]
position = [0.5, 5]
tolerance = 0.3
"""


@pytest.mark.parametrize("planner,params", [("needle-lattice", {}), ("needle-rrt", {"max_iters": 300}),
                                            ("ompl-control:RRT", {})])
def test_goal_behind_the_start_with_no_room_to_turn_fails_cleanly(planner, params):
    sc = parse_scenario(CORRIDOR)
    res = pipeline.run(Problem.from_scenario(sc), planner, seed=1, time_limit=1.0, params=params)
    assert not res.success and res.reason
    assert len(res.states) == 0
    if planner == "needle-lattice":  # resolution-complete: it proves the dead end
        assert "exhausted every reachable cell" in res.reason


def test_lattice_reports_an_unreachable_goal_inside_an_obstacle():
    sc = load_scenario("seed-needle-1")
    pb = Problem(sc.scene, sc.robot, sc.start, Goal(position=np.array([15.0, 20.0]), tolerance=1.0))
    for planner in ("needle-lattice", "needle-rrt"):
        res = pipeline.run(pb, planner, seed=0, time_limit=60)
        assert not res.success and "inside obstacle 'obstacle 1'" in res.reason



def test_needle_rrt_is_deterministic_and_the_seed_budget_is_reported():
    pb = Problem.from_scenario(load_scenario("seed-needle-1"), 1)
    a = pipeline.run(pb, "needle-rrt", seed=5)
    b = pipeline.run(pb, "needle-rrt", seed=5)
    assert a.success and np.array_equal(a.states, b.states)
    short = pipeline.run(pb, "needle-rrt", seed=5, params={"max_iters": 20})
    assert not short.success and "max_iters=20" in short.reason


def test_ompl_control_short_budget_is_a_failure_not_an_approximation():
    pb = Problem.from_scenario(load_scenario("seed-needle-2"), 2)
    res = pipeline.run(pb, "ompl-control:RRT", seed=1, time_limit=1e-4)
    assert not res.success and "no exact solution" in res.reason


def test_ompl_control_space_rounds_to_the_discrete_rates_and_integrates_exactly():
    from planarmp.planners import ompl_binding as O
    from planarmp.validity.fcl_checker import FclChecker
    pb = Problem.from_scenario(load_scenario("seed-needle-1"))
    robot = pb.robot
    # the raw control range [-0.5, m - 0.5] splits into equal thirds, one per rate
    u = np.linspace(-0.5, 2.5, 30001)[1:-1]
    counts = np.bincount([O.rate_index(x, 3) for x in u], minlength=3)
    assert np.allclose(counts / counts.sum(), 1 / 3, atol=1e-3)
    ss, si, goal, _ = O.control_setup(pb, FclChecker(robot, pb.scene), 0.5, 1, 10, 0.4)
    ss.setup()
    s, r, c = si.allocState(), si.allocState(), si.allocControl()
    O.to_ompl(robot, s, [5.0, 5.0, 0.3])
    for raw, k in ((-0.4, 0), (1.1, 1), (2.2, 2)):
        c[0] = raw
        si.propagate(s, c, 4, r)  # 4 steps of 0.5 time units
        want = robot.propagate1((5.0, 5.0, 0.3), robot.turn_rates[k], 2.0)
        assert np.allclose(O.from_ompl(robot, r), want, atol=1e-12)
    O.to_ompl(robot, s, [35.5, 40.3, 2.0])  # tip within the goal tolerance, any heading
    assert goal.isSatisfied(s)
    O.to_ompl(robot, s, [36.5, 40.3, 2.0])
    assert not goal.isSatisfied(s)


def test_lattice_heuristic_is_a_lower_bound_for_asymmetric_turn_rates():
    """Rates [-30, 0, 20] deg/s: the tightest right turn is tighter than the tightest left one.
    A bound built from the right turn alone (the tightest rate's side) overestimates when the
    goal lies to the left; the bound turns both ways at the tightest radius and never does."""
    from planarmp.planners.needle_lattice import cost_to_go_bound
    from planarmp.spaces.disc_bounds import cs_to_point
    v = 1.0
    w_left, w_right = math.radians(20), math.radians(30)
    R_left, R_right = v / w_left, v / w_right
    rng = np.random.default_rng(3)
    over_old = 0
    for _ in range(3000):
        x, y, th = rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-math.pi, math.pi)
        gx, gy = rng.uniform(-20, 20, 2)
        # a feasible obstacle-free path: left turn at 20 deg/s or right at 30, then straight
        feasible = min(cs_to_point(x, y, th, gx, gy, R_left, (1.0,)), cs_to_point(x, y, th, gx, gy, R_right, (-1.0,)))
        if not math.isfinite(feasible):
            continue
        assert cost_to_go_bound((x, y, th), gx, gy, 0.0, R_right) <= feasible + 1e-9
        if math.hypot(gx - x, gy - y) > 2 * R_right:
            over_old += cs_to_point(x, y, th, gx, gy, R_right, (-1.0,)) > feasible + 1e-6
    assert over_old > 100  # the one-sided bound was wrong on many of these


def test_lattice_path_on_a_1e5_workspace_passes_verification():
    """Tolerances scale with the workspace: the course report's needle scene blown up 2000x (bounds 1e5)
    gives the same search, and its path is verified (an absolute 1e-12 goal slack rejected it)."""
    k = 2000.0
    sc0 = load_scenario("seed-needle-1")
    r = sc0.robot
    obstacles = "".join(f'[[obstacle]]\nvertices = {(np.asarray(P) * k).tolist()}\n' for P in sc0.scene.obstacles)
    goals = "".join(f"[[goal]]\nposition = {(np.asarray(g.position) * k).tolist()}\ntolerance = {g.tolerance * k}\n"
                    for g in sc0.goals)
    text = (f"format = 1\nname = 'scaled'\n[workspace]\nbounds = {(np.asarray(sc0.scene.bounds) * k).tolist()}\n"
            f"{obstacles}[robot]\ntype = 'needle'\nlength = {r.length * k}\nwidth = {r.width * k}\n"
            f"wheel_radius = {r.wheel_radius * k}\nspeed = {r.speed}\n"
            f"turn_rates_deg = {np.degrees(r.turn_rates).round(9).tolist()}\n"
            f"[start]\npose = [0, 0, 0]\n{goals}")
    sc = parse_scenario(text, "<scaled>")
    assert sc.scene.bounds[0][1] == 1e5 and sc.goals[0].tolerance == 2000.0
    for gi in range(len(sc.goals)):  # the third path ends 1.9e-11 past the disc: beyond a 1e-12 slack
        pb = Problem.from_scenario(sc, gi)
        res = pipeline.run(pb, "needle-lattice", seed=0, time_limit=60, params={"cell": 0.5 * k})
        assert_path_valid(pb, res)
