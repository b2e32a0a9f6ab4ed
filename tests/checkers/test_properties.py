"""Property-based tests (hypothesis): any parameter value through `plan`'s argument path gives a
result or one clean error, never a traceback; the arm's certified motion check never passes an
edge that a dense shapely check finds colliding; the k-d tree's nearest is exact with ties."""
from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracle import dense_states, shapely_state_valid

from planarmp.cli import main
from planarmp.planners import planners
from planarmp.scenario.scene import load_scenario
from planarmp.validity import BatchChecker

SCENARIO = {"arm": "seed-arm", "car": "car-slot", "needle": "seed-needle-1", "carlike": "three-point-turn"}

_VALUES = st.one_of(
    st.integers(-10**12, 10**12).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["0", "1", "-1", "0.5", "1e10", "-1e-300", "nan", "inf", "true", "false", "", "abc", "1,2",
                     "compiled", "fcl", "4294967296", "1e308"]),
)


def _cases():
    out = []
    for name, spec in planners().items():
        if name.startswith("test:"):
            continue
        for p in spec.all_params:
            out.append((name, spec.robots[0], p.name))
    return out


CASES = _cases()


def test_any_parameter_value_gives_a_result_or_one_clean_error():
    """The property below, run in an interpreter of its own (as every `planarmp plan` runs): in
    a suite worker that had run hundreds of other tests, one of its OMPL runs crashed inside
    OMPL's solve (an RRT*-family planner; not reproduced in a fresh process)."""
    code = "import test_properties as t; t.any_parameter_value_property(); print('property holds')"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=os.path.dirname(__file__),
                       env=dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=os.pathsep.join(
                           [os.path.dirname(os.path.dirname(__file__)), os.environ.get("PYTHONPATH", "")])))
    assert p.returncode == 0 and "property holds" in p.stdout, p.stdout[-2000:] + p.stderr[-3000:]


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(case=st.sampled_from(CASES), value=_VALUES,
       seed=st.one_of(st.integers(0, 100), st.integers(0, 100), st.integers(-5, 2**33)),
       limit=st.sampled_from(["0.2"] * 6 + ["-1", "nan", "1e10", "0"]))
def any_parameter_value_property(case, value, seed, limit):
    planner, robot, key = case
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["plan", SCENARIO[robot], "--planner", planner, "--goal", "0", "--seed", str(seed),
                   "--time-limit", limit, "--param", f"{key}={value}"])
    text = err.getvalue()
    assert rc in (0, 1, 2), text
    assert "Traceback" not in text
    if rc == 2:
        assert text.count("\n") == 1 and text.startswith("planarmp: error: ")
    else:
        assert text == ""  # quiet: no warnings, no binding noise


@pytest.fixture(scope="module")
def arm_world():
    sc = load_scenario("seed-arm")
    return sc, BatchChecker(sc.robot, sc.scene)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(qa=st.lists(st.floats(-np.pi, np.pi), min_size=4, max_size=4),
       qb=st.lists(st.floats(-np.pi, np.pi), min_size=4, max_size=4), frac=st.floats(0.01, 1.0))
def test_arm_motion_certificate_agrees_with_a_dense_shapely_check(arm_world, qa, qb, frac):
    sc, chk = arm_world
    robot = sc.robot
    a = np.array(qa)
    b = robot.normalize(a + frac * robot.difference(a, np.array(qb)))
    if not chk.valid_mask(np.array([a, b])).all():
        return
    certified = bool(chk.motions_valid(a[None], b[None])[0])
    dense_ok = shapely_state_valid(robot, sc.scene, dense_states(robot, np.array([a, b]), 2e-3 * sc.scene.size)).all()
    if certified:
        assert dense_ok  # soundness: a certified edge never collides
    if not dense_ok:
        assert not certified


@settings(max_examples=60, deadline=None, derandomize=True)
@given(data=st.data())
def test_kd_tree_nearest_is_exact_under_ties(data):
    from planarmp.planners import tree_kernels as T
    dim = data.draw(st.integers(1, 5))
    n = data.draw(st.integers(1, 400))
    p = data.draw(st.sampled_from([1, 2]))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    Q = np.round(rng.uniform(-3, 3, (n, dim)), 0)  # a coarse lattice: ties everywhere
    ang = np.array([bool(data.draw(st.booleans())) for _ in range(dim)])
    w = np.ones(dim)
    kd = T.kd_arrays(n, dim)
    built = data.draw(st.integers(0, n))
    if built:
        T.kd_build(Q, built, kd)
    for i in range(built, n):  # the unindexed tail, as trees add nodes
        T.kd_append(kd, i, Q[i])
    for _ in range(20):
        tgt = np.round(rng.uniform(-3, 3, dim), 0)
        i = T.nearest(n, tgt, kd, ang, w, p)
        d = np.array([T._dist(Q[k], tgt, ang, w, p) for k in range(n)])
        assert d[i] == d.min()
