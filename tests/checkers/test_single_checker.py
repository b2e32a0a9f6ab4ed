"""The compiled single-state checker (OMPL's callbacks) against the batch checker, FCL and shapely,
and OMPL's planners on either checker."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import shipped_by_robot
from oracle import assert_path_valid, dense_states, shapely_state_valid
from test_geometry import ROBOTS

from planarmp.planners import Problem, run
from planarmp.planners.needle_common import arcs_valid
from planarmp.planners.registry import get
from planarmp.scenario.scene import load_scenario
from planarmp.validity import BatchChecker, StateChecker
from planarmp.validity.fcl_checker import FclChecker

SCENES = {"arm": "seed-arm", "car": "seed-car", "needle": "seed-needle-1"}


def _states(robot, scene, rng, m):
    """Uniform states plus, for the arm, states near valid ones (uniform arm states are ~95% out
    of bounds, so both classes need help to appear often)."""
    Q = robot.sample(rng, m, scene.bounds)
    if robot.kind == "arm":
        V = Q[BatchChecker(robot, scene).valid_mask(Q)]
        k = m // 2
        Q[:k] = robot.normalize(V[rng.integers(len(V), size=k)] + rng.normal(0, 0.3, (k, robot.dim)))
    return Q


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_states_agree_with_batch_fcl_and_shapely(kind):
    robot, scene = ROBOTS[kind]
    Q = _states(robot, scene, np.random.default_rng(11), 20000)
    cc, npk, fc = StateChecker(robot, scene), BatchChecker(robot, scene), FclChecker(robot, scene)
    a = np.array([cc.is_valid(q) for q in Q])
    assert 0.05 < a.mean() < 0.95
    assert (a == npk.valid_mask(Q)).all()
    assert (a == shapely_state_valid(robot, scene, Q)).all()
    sub = np.arange(0, len(Q), 5)
    assert (a[sub] == np.array([fc.is_valid(q) for q in Q[sub]])).all()
    c = np.array([cc.clearance(q) for q in Q])
    assert np.array_equal(c, npk.clearance(Q))  # the same arithmetic: bit for bit
    cf = np.array([fc.clearance(q) for q in Q[sub]])
    v = a[sub]
    assert np.allclose(c[sub][v], cf[v], atol=1e-9) and (cf[~v] <= 0).all() and (c[sub][~v] == 0).all()
    assert cc.state_checks == 40000


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_motions_agree_with_batch_fcl_and_dense_shapely(kind):
    robot, scene = ROBOTS[kind]
    rng = np.random.default_rng(12)
    npk, cc, fc = BatchChecker(robot, scene), StateChecker(robot, scene), FclChecker(robot, scene)
    Q = _states(robot, scene, rng, 40000)
    V = Q[npk.valid_mask(Q)]
    A = V[rng.integers(len(V), size=2000)]
    B = V[rng.integers(len(V), size=2000)]
    B = robot.normalize(A + rng.uniform(0.05, 0.6, (2000, 1)) * robot.difference(A, B))  # mixed lengths
    ok_b = npk.motions_valid(A, B)
    ok_c = np.array([cc.motion_valid(a, b) for a, b in zip(A, B)])
    # the numpy bisection cover (a separate implementation of the same certificate)
    ok_n = npk.certify(lambda e, t: robot.interpolate(A[e], B[e], t), robot.sweep_parts(A, B))
    assert 0.1 < ok_c.mean() < 0.95
    assert (ok_c == ok_b).all() and (ok_c == ok_n).all()
    assert cc.motion_checks == 2000
    sub = np.arange(0, 2000, 10)
    assert (ok_c[sub] == np.array([fc.motion_valid(a, b) for a, b in zip(A[sub], B[sub])])).all()
    # certified: nothing accepted collides anywhere along the motion (dense shapely check)
    for a, b in zip(A[ok_c][:150], B[ok_c][:150]):
        assert shapely_state_valid(robot, scene, dense_states(robot, np.stack([a, b]), 2e-3 * scene.size)).all()


def test_needle_arcs_and_propagation_agree_with_batch():
    sc = load_scenario("seed-needle-1")
    robot, scene = sc.robot, sc.scene
    rng = np.random.default_rng(13)
    npk, cc = BatchChecker(robot, scene), StateChecker(robot, scene)
    S = robot.sample(rng, 6000, scene.bounds)
    S = S[npk.valid_mask(S)][:2000]
    om = rng.choice(robot.turn_rates, len(S))
    T = rng.uniform(0.2, 12.0, len(S))
    ok_b = arcs_valid(npk, S, om, T)
    ok_c = np.array([cc.arc_valid(s, w, t) for s, w, t in zip(S, om, T)])
    # numpy: the exact tip-in-bounds test and the numpy bisection cover along the arcs
    ok_n = robot.tip_arc_in_bounds(S, om, T, scene.bounds)
    ok_n[ok_n] = npk.certify(lambda e, t: robot.propagate(S[ok_n][e], om[ok_n][e], t * T[ok_n][e]),
                             robot.arc_sweep_bound(om[ok_n], T[ok_n]))
    assert 0.1 < ok_c.mean() < 0.95
    assert (ok_c == ok_b).all() and (ok_c == ok_n).all()
    P = np.array([cc.propagate(s, w, t) for s, w, t in zip(S, om, T)])
    assert np.allclose(P, robot.propagate(S, om, T), atol=1e-12)


def test_bound_callables_read_their_buffers_at_call_time():
    sc = load_scenario("seed-arm")
    cc = StateChecker(sc.robot, sc.scene)
    q = np.zeros(sc.robot.dim)
    valid = cc.bind("is_valid", q)
    clear = cc.bind("clearance", q, cap=0.5)
    q[:] = sc.start
    assert valid() and cc.is_valid(sc.start)
    assert clear() == min(0.5, cc.clearance(sc.start))
    q[:] = np.pi / 2 + np.zeros(sc.robot.dim)  # folded back over the base: leaves the workspace
    assert not valid() and not cc.is_valid(q)
    with pytest.raises(ValueError):
        cc.bind("is_valid", np.zeros(3))


@pytest.mark.parametrize("scenario,planner", [("seed-arm", "ompl:RRTConnect"), ("seed-car", "ompl:RRTConnect"),
                                              ("seed-needle-1", "ompl-control:RRT")])
def test_same_seed_same_path_with_either_checker(scenario, planner):
    """Both checkers answer every query alike, so OMPL's run under one seed is the same."""
    pb = Problem.from_scenario(load_scenario(scenario))
    a = run(pb, planner, seed=3, time_limit=30, params={"checker": "compiled"})
    b = run(pb, planner, seed=3, time_limit=30, params={"checker": "fcl"})
    assert a.success and b.success
    assert np.array_equal(a.states, b.states)
    assert a.stats["motion_checks"] == b.stats["motion_checks"]
    assert a.stats["params"]["checker"] == "compiled" and b.stats["params"]["checker"] == "fcl"


@pytest.mark.parametrize("name", ["ompl:RRTConnect", "ompl:PRM", "ompl:RRT", "ompl:RRTstar", "ompl:PRMstar",
                                  "ompl:BITstar", "ompl-control:RRT", "ompl-control:KPIECE1", "ompl-control:EST"])
def test_every_ompl_planner_declares_the_checker(name):
    p = get(name).param("checker")
    assert p is not None and p.default == "compiled" and set(p.choices) == {"compiled", "fcl"}


@pytest.mark.parametrize("scenario,planner,params", [
    ("seed-arm", "ompl:PRM", {"samples": 1000}), ("seed-car", "ompl:RRT", {}), ("seed-car", "ompl:PRM", {}),
    ("car-slot", "ompl:RRTConnect", {}), ("seed-needle-2", "ompl-control:KPIECE1", {})])
def test_compiled_checker_paths_pass_the_dense_check(scenario, planner, params):
    sc = load_scenario(scenario)
    pb = Problem.from_scenario(sc)
    res = run(pb, planner, seed=2, time_limit=30, params=params, scenario_params=sc.planner_params)
    assert_path_valid(pb, res)
    assert res.stats["collision_checks"] > 0 and res.stats["load_s"] >= 0
    if planner.startswith("ompl-control"):  # states are checked at step ends; no motion checks
        assert res.stats["motion_checks"] == 0 and res.stats["propagations"] > 0
    else:
        assert res.stats["motion_checks"] > 0


def test_unknown_checker_is_a_clear_error(tmp_path):
    p = subprocess.run([sys.executable, "-m", "planarmp.cli", "plan", "seed-arm", "--planner", "ompl:RRTConnect",
                        "--param", "checker=gjk"], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0 and "checker" in p.stderr and "compiled" in p.stderr


def test_warm_up_runs_before_the_timer(monkeypatch):
    """Kernel loading happens before the planner's clock starts and is reported as load_s."""
    from planarmp.jit import compiled
    from planarmp.planners import registry
    events = []
    monkeypatch.setitem(compiled._UNITS, "test-unit", (lambda kind: events.append(f"warm {kind}"), ("arm", "car")))
    spec = registry.get("prm")

    def solve(problem, **kw):
        events.append("solve")
        return spec.solve(problem, **kw)
    monkeypatch.setitem(registry._REGISTRY, "prm", spec.__class__(spec.name, spec.robots, spec.params, solve,
                                                                  spec.description, spec.families, spec.refuses,
                                                                  ("test-unit",)))
    sc = load_scenario("seed-arm")
    res = run(Problem.from_scenario(sc), "prm", seed=0, params={"samples": 200})
    assert events == ["warm arm", "solve"]  # only the robot's kind, once, before the clock
    assert res.stats["load_s"] > 0
    run(Problem.from_scenario(sc), "prm", seed=0, params={"samples": 200})
    assert events == ["warm arm", "solve", "solve"]
    compiled._done.discard(("test-unit", "arm"))


OMPL_GEOMETRIC = ["ompl:PRM", "ompl:RRT", "ompl:RRTConnect", "ompl:RRTstar", "ompl:BITstar", "ompl:PRMstar"]
OMPL_CONTROL = ["ompl-control:RRT", "ompl-control:KPIECE1", "ompl-control:EST"]


# car-like scenes are not here: OMPL's planners are checked on them in test_carlike, each in a
# fresh process (their success there depends on OMPL's process-wide random stream)
@pytest.mark.parametrize("name,kind,goal", [c for c in shipped_by_robot() if c[1] != "carlike"])
def test_every_ompl_planner_on_every_shipped_scenario_passes_the_dense_check(name, kind, goal):
    sc = load_scenario(name)
    planners = OMPL_CONTROL if kind == "needle" else OMPL_GEOMETRIC
    for planner in planners:
        pb = Problem.from_scenario(sc, goal)
        params = {"max_time": 0.05} if planner in ("ompl:RRTstar", "ompl:BITstar", "ompl:PRMstar") else {}
        res = run(pb, planner, seed=1, time_limit=30, params=params, scenario_params=sc.planner_params)
        assert_path_valid(pb, res)
