import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import cli, shipped_by_robot
from oracle import assert_path_valid

from planarmp.errors import PlannerError
from planarmp.planners import Problem, run
from planarmp.scenario.scene import Goal, Scene, load_scenario
from planarmp.spaces import Arm
from planarmp.validity import BatchChecker

GEOMETRIC = [("prm", {}), ("rrt", {"max_nodes": 40000, "step_deg": 10}), ("rrt-connect", {}),
             ("ompl:RRTConnect", {}), ("ompl:PRM", {}), ("ompl:RRT", {"step_deg": 20})]


@pytest.mark.parametrize("scenario", ["seed-arm", "seed-car"])
@pytest.mark.parametrize("planner,params", GEOMETRIC)
def test_paths_valid(scenario, planner, params):
    sc = load_scenario(scenario)
    pb = Problem.from_scenario(sc)
    if sc.robot.kind == "car" and "step_deg" in params:
        params = {k: v for k, v in params.items() if k != "step_deg"}
    res = run(pb, planner, seed=2, time_limit=60, params=params, scenario_params=sc.planner_params)
    assert_path_valid(pb, res)
    assert res.stats["collision_checks"] > 0
    assert res.path_length == pytest.approx(sc.robot.path_length(res.states))


def test_simplify_shortens_and_stays_valid(seed_arm):
    pb = Problem.from_scenario(seed_arm)
    raw = run(pb, "rrt-connect", seed=4, scenario_params=seed_arm.planner_params)
    short = run(pb, "rrt-connect", seed=4, params={"simplify": "true"}, scenario_params=seed_arm.planner_params)
    assert_path_valid(pb, short)
    assert short.path_length < raw.path_length


def random_arm_problem(n, seed):
    rng = np.random.default_rng(seed)
    L = np.full(n, 10.0 / n)
    obstacles = []
    for _ in range(3):
        a, r = rng.uniform(0, 2 * np.pi), rng.uniform(4, 8)
        c = r * np.array([np.cos(a), np.sin(a)])
        obstacles.append(c + rng.uniform(0.5, 1.2) * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]))
    scene = Scene.build([[-11, 11], [-11, 11]], obstacles)
    arm = Arm(L)
    chk = BatchChecker(arm, scene)
    Q = arm.sample(rng, 5000, scene.bounds)
    Q = Q[chk.valid_mask(Q)]
    return Problem(scene, arm, Q[0], Goal(state=Q[1]))


@pytest.mark.parametrize("n", range(2, 9))
def test_arms_of_any_size(n):
    pb = random_arm_problem(n, n)
    for planner in ("prm", "rrt-connect"):
        res = run(pb, planner, seed=1, time_limit=60, params={"samples": 600} if planner == "prm" else {})
        assert_path_valid(pb, res)


@pytest.mark.parametrize("planner", ["prm", "rrt", "rrt-connect"])
def test_hand_planners_deterministic(seed_arm, planner):
    params = {"step_deg": 10, "max_nodes": 40000} if planner == "rrt" else {}
    pb = Problem.from_scenario(seed_arm)
    a = run(pb, planner, seed=11, params=params, scenario_params=seed_arm.planner_params)
    b = run(Problem.from_scenario(seed_arm), planner, seed=11, params=params, scenario_params=seed_arm.planner_params)
    assert a.success and np.array_equal(a.states, b.states)


@pytest.mark.parametrize("planner,extra", [("ompl:PRM", []), ("ompl:RRT", ["--param", "step_deg=20"])])
def test_ompl_deterministic_in_fresh_processes(tmp_path, planner, extra):
    """OMPL's RNG is process-global: the same seed in two fresh processes gives the same path."""
    paths = []
    for i in range(2):
        out = tmp_path / f"r{i}.json"
        subprocess.run([sys.executable, "-m", "planarmp.cli", "plan", "seed-arm", "--planner", planner, "--seed", "5",
                        "--json", str(out), *extra], check=True, capture_output=True)
        paths.append(json.loads(out.read_text())["results"][0]["states"])
    assert paths[0] and paths[0] == paths[1]


def test_roadmap_that_cannot_answer_fails_cleanly():
    """A wall splits the workspace: the query has no answer; failure with a reason, no path."""
    scene = Scene.build([[0, 10], [0, 10]], [[[4.8, 0], [5.2, 0], [5.2, 10], [4.8, 10]]])
    from planarmp.spaces import Car
    pb = Problem(scene, Car(1.0, 0.3), np.array([2.0, 5.0, 0.0]), Goal(state=np.array([8.0, 5.0, 0.0])))
    for planner in ("prm", "ompl:PRM"):
        res = run(pb, planner, seed=0, time_limit=30, params={"samples": 300, "grow": False})
        assert not res.success and "does not connect" in res.reason and len(res.states) == 0
        grown = run(pb, planner, seed=0, time_limit=1.0, params={"samples": 300})  # grows until the limit
        assert not grown.success and len(grown.states) == 0
    res = run(pb, "rrt", seed=0, time_limit=30, params={"max_nodes": 500})
    assert not res.success and "budget" in res.reason


def test_unknown_planner_and_param(seed_arm):
    pb = Problem.from_scenario(seed_arm)
    with pytest.raises(PlannerError, match="unknown planner"):
        run(pb, "astar", seed=0)
    with pytest.raises(PlannerError, match="unknown parameter 'k'"):
        run(pb, "prm", params={"k": "3"})
    with pytest.raises(PlannerError, match="expects int"):
        run(pb, "prm", params={"samples": "lots"})


def test_the_seeds_literal_rrt_settings_fail_and_the_shipped_ones_work(seed_arm):
    """The course report's RRT (5000 nodes, 1 deg step, 3 deg tolerance) exhausts its node budget on
    seed-arm (README and examples/arm_seed.py report the rate); the scenario's own [planner.rrt]
    settings plan a valid path."""
    pb = Problem.from_scenario(seed_arm)
    literal = run(pb, "rrt", seed=0, params={"max_nodes": 5000, "step_deg": 1, "goal_tolerance_deg": 3})
    assert not literal.success and "node budget exhausted" in literal.reason
    assert literal.stats["nodes"] == 5000
    # the failure says how near the tree came: the closest of its nodes, outside the tolerance
    V = literal.graph["vertices"]
    closest = float(np.min(np.abs((V - pb.goal.state + np.pi) % (2 * np.pi) - np.pi).sum(1)))
    assert literal.stats["closest_to_goal"] == pytest.approx(closest, abs=1e-9)
    assert closest > np.radians(3) and f"closest node is {closest:.3g} rad" in literal.reason
    shipped = run(pb, "rrt", seed=0, scenario_params=seed_arm.planner_params)
    assert_path_valid(pb, shipped)


@pytest.mark.parametrize("metric", ["arm", "car"])
def test_kd_tree_nearest_is_exact_with_ties(metric):
    from planarmp.planners.tree_kernels import kd_append, kd_arrays, kd_build, nearest
    rng = np.random.default_rng(3)
    for n in ((2, 4, 5, 8) if metric == "arm" else (3,)):
        ang = np.ones(n, bool) if metric == "arm" else np.array([False, False, True])
        w = np.ones(n) if metric == "arm" else np.array([1.0, 1.0, 2.5])
        p = 1 if metric == "arm" else 2
        for m in (1, 13, 500, 5000):
            Q = rng.uniform(-np.pi, np.pi, (m, n))
            Q[: m // 2] *= 0.2  # clustered like a tree, plus spread points across the wrap
            Q[m // 2:: 7] = np.round(Q[m // 2:: 7], 1)  # a grid of rounded points: many exact ties
            if m > 20:
                Q[10:20] = Q[5]  # duplicates: the lowest index must win
            kd = kd_arrays(m, n)
            kd_build(Q, (3 * m) // 4, kd)
            for i in range((3 * m) // 4, m):  # the unindexed tail, as trees add nodes
                kd_append(kd, i, Q[i])
            T = np.vstack([rng.uniform(-np.pi, np.pi, (100, n)), np.round(rng.uniform(-3, 3, (50, n)), 1), Q[:5]])
            for t in T:
                d = np.abs(Q - t)
                d = np.where(ang, np.minimum(d, 2 * np.pi - d), d) * w
                ref = d.sum(1) if p == 1 else (d * d).sum(1)
                i = nearest(m, t, kd, ang, w, p)
                assert i == int(np.flatnonzero(ref == ref.min())[0])


def test_compiled_arm_rrt_is_deterministic_and_the_numpy_loop_still_plans(seed_arm):
    """The compiled RRT is deterministic per seed; with a resolution-mode checker `rrt` takes
    the generic numpy loop, which also returns a valid path."""
    pb = Problem.from_scenario(seed_arm)
    a = run(pb, "rrt", seed=7, params={"step_deg": 10, "max_nodes": 40000})
    b = run(pb, "rrt", seed=7, params={"step_deg": 10, "max_nodes": 40000})
    assert a.success and np.array_equal(a.states, b.states)
    assert_path_valid(pb, a)
    pb2 = Problem(seed_arm.scene, seed_arm.robot, seed_arm.start, seed_arm.goals[0],
                  checker=BatchChecker(seed_arm.robot, seed_arm.scene, method="resolution"))
    # the numpy loop is slow (seconds) and tested for its path, not its speed: a limit no busy machine hits;
    # 30-degree steps grow it to hundreds of nodes (10-degree steps: thousands, 20 s)
    c = run(pb2, "rrt", seed=7, time_limit=300, params={"step_deg": 30, "max_nodes": 40000})
    assert_path_valid(pb2, c)
    assert c.stats["nodes"] > 100
    short = run(pb2, "rrt", seed=7, params={"step_deg": 1, "max_nodes": 50})
    assert not short.success and short.stats["nodes"] == 50
    V = short.graph["vertices"]
    assert short.stats["closest_to_goal"] == pytest.approx(float(pb2.robot.distance(V, pb2.goal.state).min()))


@pytest.mark.parametrize("planner", ["ompl:BITstar", "ompl:RRTstar", "ompl:PRMstar"])
def test_optimising_planners_solve_the_arm_first_then_optimise(seed_arm, planner):
    """The optimisers, BIT* included, plan on the arm's SO(2)^n to a first exact solution, then
    optimise for max_time, and report both times."""
    pb = Problem.from_scenario(seed_arm)
    res = run(pb, planner, seed=1, time_limit=30, params={"max_time": 0.3})
    assert_path_valid(pb, res)
    first = res.stats["first_solution_s"]
    assert 0 < first < res.time_s and res.time_s < first + 0.3 + 1.0


def test_an_ompl_exception_becomes_a_failed_result(seed_arm):
    """A real OMPL exception (path-length informed sampling on a compound SO2 space) comes back
    as a failed result with OMPL's message, not a traceback."""
    from planarmp.planners import ompl_binding as O
    from planarmp.planners.ompl_errors import failures_as_results

    @failures_as_results("probe")
    def solve(problem, **kw):
        ss, si, _ = O.geometric_setup(problem)
        ss.setOptimizationObjective(O.ob.PathLengthOptimizationObjective(si))  # not the wrapped one
        ss.setPlanner(O.og.BITstar(si))
        ss.solve(O.ptc_time(1.0))
        raise AssertionError("OMPL did not raise")
    res = solve(Problem.from_scenario(seed_arm))
    assert not res.success and "OMPL raised" in res.reason and "PathLengthDirectInfSampler" in res.reason


def test_ompl_car_space_weights_rotation_as_the_robot_does():
    """OMPL's SE(2) distance gets the robot's rotation weight rho: pure translations and pure
    rotations measure the same on both sides, and OMPL's default range (0.2 of its extent) is
    the hand planners' default step."""
    import math

    import numpy as np

    from planarmp.planners import ompl_binding as O
    sc = load_scenario("car-slot")
    robot = sc.robot
    sp = O.geometric_space(robot, sc.scene.bounds)
    a, b = sp.allocState(), sp.allocState()
    for qa, qb in (((1, 1, 0.3), (4, 5, 0.3)), ((2, 2, -2.0), (2, 2, 1.0)), ((1, 1, 3.0), (1, 1, -3.0))):
        a.setXY(*qa[:2]); a.setYaw(qa[2]); b.setXY(*qb[:2]); b.setYaw(qb[2])
        assert math.isclose(sp.distance(a, b), float(robot.distance(np.array(qa), np.array(qb))), rel_tol=1e-12)
    a.setXY(1, 1); a.setYaw(0.0); b.setXY(2, 3); b.setYaw(1.0)  # mixed: L1 vs L2 of the two parts
    d_ompl, d_robot = sp.distance(a, b), float(robot.distance(np.array([1, 1, 0.0]), np.array([2, 3, 1.0])))
    assert d_robot < d_ompl <= math.sqrt(2) * d_robot
    assert math.isclose(sp.getMaximumExtent(), robot.extent(sc.scene.bounds), rel_tol=1e-12)
    arm = load_scenario("seed-arm")  # the arm's extent is OMPL's too: n half turns
    assert math.isclose(O.geometric_space(arm.robot, arm.scene.bounds).getMaximumExtent(),
                        arm.robot.extent(arm.scene.bounds), rel_tol=1e-12)


@pytest.mark.parametrize("scenario", ["seed-arm", "seed-car", "parking-garage"])
def test_prm_grows_its_roadmap_incrementally_with_every_edge_of_a_fresh_one(scenario):
    """Roadmap.grow adds milestones and checks only the pairs with a new end: the result holds
    every edge a roadmap built at once over the same milestones has (and the old edges besides),
    and every added edge passes the dense shapely check."""
    from oracle import dense_states, shapely_state_valid

    from planarmp.planners.prm import Roadmap
    pb = Problem.from_scenario(load_scenario(scenario))
    rng = np.random.default_rng(4)
    small = Roadmap.build(pb.robot, pb.checker, pb.scene.bounds, 150, 10, rng)
    grown = small.grow(150, rng)
    assert len(grown.V) == 300 and np.array_equal(grown.V[:150], small.V)
    fresh = Roadmap.from_milestones(pb.robot, pb.checker, pb.scene.bounds, grown.V, 10)
    have = set(map(tuple, grown.E))
    assert set(map(tuple, fresh.E)) <= have and set(map(tuple, small.E)) <= have
    assert len(have) == len(grown.E) == len(grown.W)
    assert np.allclose(grown.W, pb.robot.distance(grown.V[grown.E[:, 0]], grown.V[grown.E[:, 1]]))
    new = grown.E[len(small.E):]
    assert len(new) > 0 and (new.max(1) >= 150).all()
    step = 2e-4 * pb.scene.size
    for i, j in new[:: max(1, len(new) // 60)]:  # a sample of the new edges, densely (curves for the car-like)
        path = grown.V[[i, j]]
        D = pb.robot.dense(path, step) if pb.robot.kind == "carlike" else dense_states(pb.robot, path, step)
        assert shapely_state_valid(pb.robot, pb.scene, D).all()


@pytest.mark.parametrize("name,goal,planner", [
    (name, g, p) for name, kind, g in shipped_by_robot() if kind in ("arm", "car")
    for p in ("prm", "rrt", "rrt-connect", "kpiece") + (("potential",) if kind == "car" else ())])
def test_hand_planners_at_their_defaults_solve_every_shipped_arm_and_car_scenario(name, goal, planner):
    """Defaults plus the scenario's own tables, one fixed seed: a path, and it passes the
    independent dense check (shapely, 2e-4 of the scene per step)."""
    sc = load_scenario(name)
    pb = Problem.from_scenario(sc, goal)
    res = run(pb, planner, seed=0, time_limit=30, scenario_params=sc.planner_params)
    assert_path_valid(pb, res)


@pytest.mark.parametrize("planner", ["ompl:InformedRRTstar", "ompl:SORRTstar"])
def test_settings_ompl_cannot_run_are_refused_before_any_work(planner):
    """OMPL's RRT* family dies (SIGSEGV) on ordered sampling without informed sampling: planarmp
    refuses the pair in one line, and runs either alone."""
    r = cli("plan", "seed-car", "--planner", planner, "--param", "informed_sampling=0", "--param",
            "ordered_sampling=1", "--time-limit", "0.2")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "ordered_sampling needs informed_sampling" in r.stderr and planner in r.stderr
    ok = cli("plan", "seed-car", "--planner", planner, "--param", "informed_sampling=0", "--param",
             "ordered_sampling=0", "--time-limit", "0.3")
    assert ok.returncode in (0, 1) and "Traceback" not in ok.stderr, ok.stderr


def test_the_planner_modules_are_found_from_their_registrations():
    """The registry finds its modules by their `register(` lines: exactly the modules whose
    planners are registered (OMPL's discovered ones and test plugins aside)."""
    from planarmp.planners import planners
    from planarmp.planners.registry import planner_modules
    found = {f"planarmp.planners.{m}" for m in planner_modules()}
    registered = {spec.solve.__module__ for spec in planners().values()} - {"planarmp.planners.ompl_discovered"}
    assert found == {m for m in registered if m.startswith("planarmp.planners.")}
    assert {"planarmp.planners.rrt", "planarmp.planners.ompl_control", "planarmp.planners.hybrid_astar"} <= found
