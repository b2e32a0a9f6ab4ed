"""Car: the potential's gradient, the control-point Jacobians, valid paths, escapes, clean failures."""
from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import REPO
from oracle import assert_path_valid

from planarmp.fields.potential import CarPotential, FieldParams
from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario, parse_scenario
from planarmp.validity import BatchChecker


def _valid_poses(sc, n, rng):
    chk = BatchChecker(sc.robot, sc.scene)
    Q = np.c_[rng.uniform(0, 10, (4 * n, 2)), rng.uniform(-math.pi, math.pi, 4 * n)]
    return Q[chk.valid_mask(Q)][:n]


@pytest.mark.parametrize("scenario", ["seed-car", "car-trap", "car-slot"])
def test_gradient_matches_finite_differences(scenario):
    sc = load_scenario(scenario)
    field = CarPotential(sc.robot, sc.scene, sc.goals[0].state)
    attract_only = CarPotential(sc.robot, sc.scene, sc.goals[0].state, FieldParams(eta=0.0))
    rng = np.random.default_rng(0)
    near = checked = 0
    for q in _valid_poses(sc, 400, rng):
        U, g = field.value_and_gradient(q)
        fd = np.zeros(3)
        fd2 = np.zeros(3)
        for k, h in ((0, 1e-6), (1, 1e-5)):
            for i in range(3):
                e = np.zeros(3); e[i] = h
                d = (field.value(q + e) - field.value(q - e)) / (2 * h)
                (fd if k == 0 else fd2)[i] = d
        if not np.allclose(fd, fd2, rtol=1e-4, atol=1e-6):
            continue  # a closest-feature switch lies within h: the potential has a kink here
        checked += 1
        near += U > attract_only.value(q) + 1e-9  # repulsion active at this pose
        assert np.allclose(g, fd, rtol=1e-4, atol=1e-5), (q, g, fd)
    assert checked > 350 and near > 30


def test_repulsion_acts_and_pushes_away_from_the_obstacle():
    sc = load_scenario("car-trap")
    field = CarPotential(sc.robot, sc.scene, sc.goals[0].state)
    attract_only = CarPotential(sc.robot, sc.scene, sc.goals[0].state, FieldParams(eta=0.0))
    q = np.array([5.2, 5.0, 0.0])  # front corners 0.3 from the cup bottom (q_star 0.6)
    _, F = field.forces(q)
    _, Fa = attract_only.forces(q)
    rep = F - Fa
    assert rep[0, 0] < 0 and rep[1, 0] < 0  # front corners pushed back (-x), away from the bottom
    assert np.allclose(rep[2:], 0)  # rear corners are 1.3 away: beyond q_star
    far = np.array([2.0, 8.5, 0.0])
    assert field.value(far) == pytest.approx(attract_only.value(far))


def test_control_point_jacobians_match_numerical():
    car = load_scenario("seed-car").robot
    rng = np.random.default_rng(1)
    local = rng.uniform(-1, 1, (7, 2))
    for _ in range(50):
        q = rng.uniform(-3, 3, 3)
        J = car.point_jacobians(q, local)
        num = np.zeros_like(J)
        for i in range(3):
            e = np.zeros(3); e[i] = 1e-6
            num[:, :, i] = (car.points_at((q + e)[None], local)[0] - car.points_at((q - e)[None], local)[0]) / 2e-6
        assert np.allclose(J, num, atol=1e-8)
        f = rng.normal(size=(7, 2))  # J^T f equals the numerical directional work
        assert np.allclose(np.einsum("pij,pi->j", J, f), np.einsum("pij,pi->j", num, f), atol=1e-7)


@pytest.mark.parametrize("scenario", ["seed-car", "car-trap"])
def test_potential_reaches_the_goal_with_valid_paths(scenario):
    sc = load_scenario(scenario)
    pb = Problem.from_scenario(sc)
    for seed in range(3):
        res = run(pb, "potential", seed=seed, time_limit=60)
        assert_path_valid(pb, res)
        assert res.stats["descent_steps"] > 0


def test_plain_descent_stalls_in_the_trap_and_the_escape_is_needed():
    pb = Problem.from_scenario(load_scenario("car-trap"))
    res = run(pb, "potential", seed=0, params={"escape_walks": 0, "navigation": False})
    assert not res.success and "local minimum" in res.reason
    assert len(res.states) == 0
    esc = run(pb, "potential", seed=0, params={"navigation": False})
    assert esc.success and esc.stats["escapes"] >= 1


@pytest.mark.parametrize("scenario", ["car-slot", "benchmarks/scenes/car-slot2.toml"])
def test_potential_defaults_pass_the_slots(scenario):
    """NF1 attraction plus walks from the first minimum: the slot scenes that the straight-line
    field failed on about half the time (11/20 on car-slot2)."""
    if scenario.endswith(".toml"):
        scenario = str(REPO / scenario)
    pb = Problem.from_scenario(load_scenario(scenario))
    for seed in (0, 1):
        assert_path_valid(pb, run(pb, "potential", seed=seed, time_limit=30))


def test_compiled_walk_keeps_exactly_the_certified_steps():
    """The potential planner's compiled random walk against a step-by-step walk in Python on
    the same checker (one clearance when it exceeds the sweep, else the certified motion), and
    every kept step re-checked by the independent numpy checker."""
    from planarmp.fields.walk_kernels import walk
    from planarmp.validity.state import StateChecker
    sc = load_scenario("car-trap")
    chk = StateChecker(sc.robot, sc.scene)
    rho = sc.robot.rho
    q0 = np.asarray(sc.start, float)
    steps = np.random.default_rng(4).normal(0.0, [0.6, 0.6, 0.5], (3000, 3))  # large: many are refused
    kept = np.empty_like(steps)
    k = walk(q0, steps, kept, *chk.polygon_kernel_args())
    ref, q = [], q0.copy()
    for d in steps:
        nq = q + d
        nq[2] = (nq[2] + math.pi) % (2 * math.pi) - math.pi
        c = chk.clearance(q)
        sweep = math.hypot(nq[0] - q[0], nq[1] - q[1]) + rho * abs((nq[2] - q[2] + math.pi) % (2 * math.pi) - math.pi)
        if c - chk.eps > sweep or (c > chk.eps and chk.motion_valid(q, nq)):
            q = nq
            ref.append(q)
    assert 100 < k < len(steps)  # the walk both moves and meets obstacles
    np.testing.assert_array_equal(kept[:k], np.array(ref))
    Q = np.vstack([q0, kept[:k]])
    assert BatchChecker(sc.robot, sc.scene).motions_valid(Q[:-1], Q[1:]).all()


def test_navigation_field_is_the_grid_geodesic_and_has_no_local_minima():
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    from planarmp.fields.navigation import NavigationGrid
    sc = load_scenario("car-slot")
    nav = NavigationGrid(sc.scene, 0.2, 0.1)
    goal = (sc.goals[0].state[0], sc.goals[0].state[1])
    F = nav.field(goal)
    H, W = nav.shape
    gi, gj = int(round((goal[1] - nav.oy) / nav.h)), int(round((goal[0] - nav.ox) / nav.h))
    offset = math.hypot(goal[0] - (nav.ox + gj * nav.h), goal[1] - (nav.oy + gi * nav.h))
    rows, cols, w = [], [], []
    for i in range(H):  # the same graph, built independently, solved by scipy
        for j in range(W):
            for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
                a, b = i + di, j + dj
                if 0 <= a < H and 0 <= b < W:
                    step = nav.h * (math.sqrt(2) if di and dj else 1.0)
                    c = step * max(nav.cost[i, j], nav.cost[a, b])
                    rows += [i * W + j, a * W + b]; cols += [a * W + b, i * W + j]; w += [c, c]
    ref = dijkstra(coo_matrix((w, (rows, cols)), shape=(H * W, H * W)).tocsr(), indices=gi * W + gj)
    assert np.allclose(F.ravel(), ref + offset, rtol=1e-12, atol=1e-9)
    for i in range(H):  # every cell but the goal's has a strictly lower neighbour
        for j in range(W):
            if (i, j) != (gi, gj):
                nb = [F[a, b] for a in range(max(i - 1, 0), min(i + 2, H)) for b in range(max(j - 1, 0), min(j + 2, W))]
                assert min(nb) < F[i, j]
    # between cells the field's gradient matches finite differences
    rng = np.random.default_rng(0)
    (x0, x1), (y0, y1) = sc.scene.bounds
    for _ in range(200):
        p = rng.uniform((x0 + 0.3, y0 + 0.3), (x1 - 0.3, y1 - 0.3))
        d, gx, gy = nav.distance(F, goal, p)
        e = 1e-6
        fx = (nav.distance(F, goal, p + (e, 0))[0] - nav.distance(F, goal, p - (e, 0))[0]) / (2 * e)
        fy = (nav.distance(F, goal, p + (0, e))[0] - nav.distance(F, goal, p - (0, e))[0]) / (2 * e)
        assert abs(fx - gx) < 1e-4 and abs(fy - gy) < 1e-4


ENCLOSED = """
format = 1
name = "car-enclosed-goal"
[workspace]
bounds = [[0, 10], [0, 10]]
[[obstacle]]
name = "box top"
vertices = [[6, 8], [9, 8], [9, 8.4], [6, 8.4]]
[[obstacle]]
name = "box bottom"
vertices = [[6, 5.6], [9, 5.6], [9, 6], [6, 6]]
[[obstacle]]
name = "box left"
vertices = [[5.6, 5.6], [6, 5.6], [6, 8.4], [5.6, 8.4]]
[[obstacle]]
name = "box right"
vertices = [[9, 5.6], [9.4, 5.6], [9.4, 8.4], [9, 8.4]]
[robot]
type = "car"
length = 1.0
width = 0.3
[start]
pose = [2, 2, 0]
[[goal]]
pose = [7.5, 7, 0]
"""


def test_unreachable_goal_fails_without_a_hang_or_a_false_success():
    pb = Problem.from_scenario(parse_scenario(ENCLOSED))
    res = run(pb, "potential", seed=0, time_limit=30, params={"max_minima": 2, "escape_walks": 3})
    assert not res.success and "goal not reached" in res.reason
    res = run(pb, "potential", seed=0, time_limit=1.0)
    assert not res.success


@pytest.mark.parametrize("planner", ["prm", "rrt-connect", "ompl:RRTConnect", "ompl:RRTstar", "ompl:PRM"])
def test_sampling_planners_solve_the_car_scenes(planner):
    for scenario in ("car-trap", "car-slot"):
        sc = load_scenario(scenario)
        pb = Problem.from_scenario(sc)
        params = {"max_time": 0.5} if planner == "ompl:RRTstar" else {}
        if "prm" in planner.lower():  # the slot is a narrow passage: a 1000-milestone roadmap misses it at times
            params = {"samples": 10000 if planner == "prm" else 3000}
        res = run(pb, planner, seed=3, time_limit=60, params=params)
        assert_path_valid(pb, res)


def test_attraction_is_continuous_at_rho_goal():
    sc = load_scenario("seed-car")
    empty = type(sc.scene).build(sc.scene.bounds, [])
    goal = np.array([5.0, 5.0, 0.0])
    field = CarPotential(sc.robot, empty, goal, FieldParams(eta=0.0, rho_goal=2.0))
    # translate the car straight away from the goal: every corner is at distance d exactly
    below, above = field.value_and_gradient(goal + [2.0 - 1e-9, 0, 0]), field.value_and_gradient(goal + [2.0 + 1e-9, 0, 0])
    assert below[0] == pytest.approx(4 * 0.5 * 4.0, rel=1e-6) and above[0] == pytest.approx(below[0], abs=1e-6)
    assert np.allclose(below[1], above[1], atol=1e-6)
    far = field.value_and_gradient(goal + [5.0, 0, 0])
    assert far[1][0] == pytest.approx(4 * 2.0, rel=1e-9)  # conic: constant pull rho_goal * zeta per point


def test_scenario_sets_potential_parameters():
    from planarmp.scenario.scene import resolve_scenario
    src = resolve_scenario("seed-car")[1] + "\n[planner.potential]\neta = 0.08\nescape_walks = 9\n"
    sc = parse_scenario(src)
    res = run(Problem.from_scenario(sc), "potential", seed=1, scenario_params=sc.planner_params)
    assert res.stats["params"]["eta"] == 0.08 and res.stats["params"]["escape_walks"] == 9
    from planarmp.errors import PlanarmpError
    typo = parse_scenario(resolve_scenario("seed-car")[1] + "\n[planner.potential]\netta = 0.08\n")
    with pytest.raises(PlanarmpError, match="unknown parameter 'etta'"):  # checked by the planner side
        run(Problem.from_scenario(typo), "potential", seed=1, scenario_params=typo.planner_params)


def test_navigation_costs_mark_exactly_the_cells_near_obstacles_and_walls():
    """The grid's slow cells are those within `margin` of an obstacle (inside included) or a
    wall, against shapely, on obstacles of different vertex counts (padded packing)."""
    import shapely

    from planarmp.fields.navigation import NavigationGrid
    from planarmp.scenario.scene import Scene
    scene = Scene.build(((0, 10), (0, 8)), [[(1, 1), (3, 1), (2, 3)], [(5, 1), (7, 1), (8, 2), (7, 4), (5, 4), (4, 2)],
                                            [(2, 5), (4, 5), (4, 6), (2, 6)]])
    margin = 0.35
    nav = NavigationGrid(scene, 0.1, margin)
    H, W = nav.shape
    X, Y = np.meshgrid(nav.ox + nav.h * np.arange(W), nav.oy + nav.h * np.arange(H))
    union = shapely.union_all([shapely.Polygon(P) for P in scene.obstacles])
    d = shapely.distance(shapely.points(X.ravel(), Y.ravel()), union).reshape(H, W)
    wall = np.minimum.reduce([X, 10 - X, Y, 8 - Y])
    near = np.minimum(d, wall) <= margin
    ambiguous = np.abs(np.minimum(d, wall) - margin) < 1e-9
    np.testing.assert_array_equal((nav.cost > 1)[~ambiguous], near[~ambiguous])
