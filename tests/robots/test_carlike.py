"""Car-like cars: the curves against OMPL's, kinematic feasibility checked from dense_states
alone, certified curve motions against a dense shapely check, the scenario keys and refusals."""
from __future__ import annotations

import math

import numpy as np
import pytest
from oracle import shapely_state_valid

from planarmp.errors import PlannerError, ScenarioError
from planarmp.planners import Problem, run
from planarmp.scenario.scene import Scene, parse_scenario
from planarmp.spaces import CarLike
from planarmp.spaces import curves as C
from planarmp.validity import BatchChecker
from planarmp.validity.state import StateChecker

N = 10_000


def _pairs(rng, n):
    A = np.c_[rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)]
    B = np.c_[rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)]
    k = n // 5  # a fifth of the pairs close together (short curves, cusps, tiny turns)
    B[:k] = A[:k] + rng.normal(0, 0.4, (k, 3))
    B[:, 2] = (B[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return A, B


def _ompl_space(kind, R):
    from ompl import base as ob
    sp = (ob.DubinsStateSpace if kind == "dubins" else ob.ReedsSheppStateSpace)(R)
    b = ob.RealVectorBounds(2)
    b.setLow(-100); b.setHigh(100)
    sp.setBounds(b)
    return sp


@pytest.mark.parametrize("kind", ["dubins", "reeds-shepp"])
def test_curves_equal_omplS_distance_and_interpolation(kind):
    """10,000 random pairs: lengths equal OMPL's to 1e-9 relative.  Interpolation equals OMPL's
    to 1e-9 for Dubins; for Reeds-Shepp too except where two different words have the same
    shortest length (both reach the goal; OMPL and planarmp keep a different one of the tie):
    there the planarmp curve must still end on the goal, with OMPL's length."""
    R = 1.7
    rng = np.random.default_rng(0)
    A, B = _pairs(rng, N)
    ck = 0 if kind == "dubins" else 1
    mine = C.distances(ck, A, B, R)
    T = rng.uniform(0, 1, N)
    P = np.empty((N, 3))
    C.interpolate(ck, A, B, R, T, P)
    ends = np.empty((N, 3))
    C.interpolate(ck, A, B, R, np.ones(N), ends)
    sp = _ompl_space(kind, R)
    s1, s2, s3 = sp.allocState(), sp.allocState(), sp.allocState()
    ref = np.empty(N)
    differs = []
    for i in range(N):
        s1.setXY(*A[i, :2]); s1.setYaw(A[i, 2]); s2.setXY(*B[i, :2]); s2.setYaw(B[i, 2])
        ref[i] = sp.distance(s1, s2)
        sp.interpolate(s1, s2, T[i], s3)
        e = max(abs(s3.getX() - P[i, 0]), abs(s3.getY() - P[i, 1]),
                abs((s3.getYaw() - P[i, 2] + math.pi) % (2 * math.pi) - math.pi))
        if e > 1e-9 * max(1.0, ref[i]):
            differs.append(i)
    assert np.all(np.abs(mine - ref) <= 1e-9 * np.maximum(ref, 1.0))
    err = ends - B
    err[:, 2] = (err[:, 2] + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(err).max() < 1e-9  # every planarmp curve ends on its goal
    if kind == "dubins":
        assert differs == []
    else:
        assert len(differs) < 0.02 * N  # ties only (about 0.9% of these pairs)


def _feasible(robot, D, R, forward_only):
    """From dense poses alone: the pose point moves along its heading (no sideways slip), turns
    no tighter than R, and (Dubins) never backs up."""
    d = D[1:, :2] - D[:-1, :2]
    step = np.hypot(d[:, 0], d[:, 1])
    dth = (D[1:, 2] - D[:-1, 2] + math.pi) % (2 * math.pi) - math.pi
    mid = D[:-1, 2] + 0.5 * dth
    along = d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)
    side = -d[:, 0] * np.sin(mid) + d[:, 1] * np.cos(mid)
    moving = step > 1e-6 * R  # below that, rounding where curves meet decides the direction
    assert np.all(np.abs(side[moving]) <= 1e-6 * R + 0.02 * step[moving] ** 2 / R)  # chord of an arc: O(ds^2)
    # a chord of length c on a circle of radius r turns the heading by 2 asin(c / 2r): at most
    # that for r = R (the tightest turn allowed), up to 1e-7 rad of rounding where curves meet
    assert np.all(np.abs(dth[moving]) <= 2 * np.arcsin(np.minimum(1.0, step[moving] / (2 * R))) * (1 + 1e-6) + 1e-7)
    assert np.all(np.abs(dth[~moving]) < 1e-6)  # no turning on the spot
    if forward_only:
        assert np.all(along[moving] > 0)


@pytest.mark.parametrize("kind", ["dubins", "reeds-shepp"])
def test_sampled_curves_are_kinematically_feasible_and_include_the_cusps(kind):
    R = 2.0
    robot = CarLike(1.0, 0.5, kind, R)
    rng = np.random.default_rng(1)
    A, B = _pairs(rng, 300)
    cusps = 0
    for a, b in zip(A, B):
        c = robot.curve(a, b)
        D = c.sample(0.05, math.radians(3))
        assert np.allclose(D[0], a) and np.allclose(D[-1, :2], b[:2], atol=1e-9)
        _feasible(robot, D, R, kind == "dubins")
        assert math.isclose(sum(abs(v) for _, v in c.segments), c.length, rel_tol=1e-12)
        for s in c.cusps():  # each cusp is a sample, and the direction flips there
            assert np.min(np.abs(np.cumsum(np.r_[0, np.hypot(*np.diff(D[:, :2], axis=0).T)]) - s)) < 1e-3 * max(1, s)
            cusps += 1
    if kind == "dubins":
        assert cusps == 0
    else:
        assert cusps > 50


def test_an_arc_with_rounding_noise_has_no_cusp():
    """A hybrid-astar path on parking-garage (turning radius 4.5): between these states the
    shortest Reeds-Shepp word is one forward arc of 0.85 plus, at the last bits of the floats, a
    reverse segment of ~4e-16, which once counted as a cusp (5 where the path has 1).  Segments
    of rounding-error length are no motion: no cusp, and sampling still ends at the end pose."""
    robot = CarLike(4.4, 1.8, "reeds-shepp", 4.5)
    pairs = [([8.010947933954586, 5.675030923828968, 0.1885618083164127],
              [8.824554024001989, 5.911493021626499, 0.3771236166328254]),
             ([10.334275666150708, 6.681049606327004, 0.37712361663282545],
              [11.14788175619811, 6.917511704124536, 0.18856180831641275])]
    for a, b in pairs:
        c = robot.curve(np.array(a), np.array(b))
        assert c.lens[:np.count_nonzero(c.kinds != C.N_)].min() < 1e-12 * 4.5  # the noise is there
        assert len(c.segments) == 1 and c.segments[0][1] == pytest.approx(0.8485, abs=1e-3)
        assert c.cusps() == [] and robot.cusps(np.array([a, b])) == 0
        assert np.allclose(c.sample(0.05, math.radians(3))[-1], c.pose_at(c.length), atol=1e-12)
    rng = np.random.default_rng(3)  # arcs of either turn and direction, ends nudged by a few ulps
    for _ in range(200):
        a = rng.uniform(-5, 5, 3)
        d = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 3.0)  # signed arc length
        turn = rng.choice([-1.0, 1.0])
        b = np.array([a[0] + 4.5 * turn * (math.sin(a[2] + turn * d / 4.5) - math.sin(a[2])),
                      a[1] - 4.5 * turn * (math.cos(a[2] + turn * d / 4.5) - math.cos(a[2])),
                      a[2] + turn * d / 4.5])
        b = b + rng.integers(-4, 5, 3) * np.spacing(np.abs(b))
        assert robot.cusps(np.array([a, b])) == 0, (a, b)


@pytest.mark.parametrize("kind", ["dubins", "reeds-shepp"])
def test_certified_curve_motions_agree_with_a_dense_shapely_check(kind):
    rng = np.random.default_rng(2)
    obstacles = []
    for _ in range(6):
        c = rng.uniform(3, 17, 2)
        ang = np.sort(rng.uniform(0, 2 * math.pi, 5))
        obstacles.append(c + np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.8, 2.0))
    scene = Scene.build(((0, 20), (0, 20)), obstacles)
    robot = CarLike(1.6, 0.8, kind, 1.5)
    batch, single = BatchChecker(robot, scene), StateChecker(robot, scene)
    A, B = _pairs(rng, 3000)
    A[:, :2] = rng.uniform(1, 19, (3000, 2))
    B[:, :2] = np.clip(A[:, :2] + rng.normal(0, 3, (3000, 2)), 1, 19)
    ok = batch.valid_mask(A) & batch.valid_mask(B)
    A, B = A[ok][:600], B[ok][:600]
    cert = batch.motions_valid(A, B)
    assert [single.motion_valid(a, b) for a, b in zip(A, B)] == cert.tolist()
    dense_ok = np.array([shapely_state_valid(robot, scene, robot.curve(a, b).sample(0.01, math.radians(1))).all()
                         for a, b in zip(A, B)])
    assert 0.2 < cert.mean() < 0.9
    assert not np.any(cert & ~dense_ok)  # sound: a certified motion never collides
    assert (cert == dense_ok).mean() > 0.97  # and it rarely rejects a free one


CARLIKE = """
format = 1
name = "carlike"
[workspace]
bounds = [[0, 30], [0, 20]]
[[obstacle]]
vertices = [[12, 0], [16, 0], [16, 12], [12, 12]]
[robot]
type = "car"
length = 4.0
width = 1.8
{robot}
[start]
pose = [5, 5, 90]
[[goal]]
pose = [24, 5, -90]
"""


def test_scenario_keys_and_their_errors():
    sc = parse_scenario(CARLIKE.format(robot='steering = "reeds-shepp"\nturning_radius = 4.0'))
    assert isinstance(sc.robot, CarLike) and sc.robot.reverses and sc.robot.turning_radius == 4.0
    assert type(parse_scenario(CARLIKE.format(robot="")).robot).__name__ == "Car"  # holonomic stays the default
    for robot, msg in (('steering = "tank"', "robot.steering"), ('steering = "dubins"', "turning_radius: missing"),
                       ('turning_radius = 3.0', "only for steering"),
                       ('steering = "dubins"\nturning_radius = -1', "must be positive"),
                       ('steering = 3\nturning_radius = 1', "expected a string")):
        with pytest.raises(ScenarioError, match=msg):
            parse_scenario(CARLIKE.format(robot=robot))


@pytest.mark.parametrize("planner", ["ompl:RRT", "ompl:RRTConnect", "ompl:RRTstar"])
def test_ompl_planners_follow_the_curves(planner):
    sc = parse_scenario(CARLIKE.format(robot='steering = "reeds-shepp"\nturning_radius = 4.0'))
    pb = Problem.from_scenario(sc)
    res = run(pb, planner, seed=1, time_limit=20)
    assert res.success, res.reason
    D = res.dense_states
    assert np.allclose(D[0], pb.start) and np.allclose(D[-1], res.states[-1])
    _feasible(sc.robot, D, 4.0, False)
    assert shapely_state_valid(sc.robot, sc.scene, D).all()
    assert math.isclose(res.path_length, sum(sc.robot.curve(a, b).length for a, b in zip(res.states[:-1],
                                                                                          res.states[1:])))


def test_refusals_are_one_clear_error():
    sc = parse_scenario(CARLIKE.format(robot='steering = "dubins"\nturning_radius = 4.0'))
    pb = Problem.from_scenario(sc)
    with pytest.raises(PlannerError, match="moves the car's body freely"):
        run(pb, "potential", seed=0)
    with pytest.raises(PlannerError, match="not symmetric"):
        run(pb, "ompl:RRTConnect", seed=0)


SCENES = ["parking-parallel", "parking-garage", "three-point-turn", "dubins-slalom"]


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("planner", ["hybrid-astar", "rrt", "prm"])
def test_hand_planners_solve_the_shipped_car_like_scenes_feasibly(scene, planner):
    """Every returned path, checked from its dense_states alone: kinematically feasible (no
    sideways motion, radius respected, no reversing for Dubins) and collision-free (shapely)."""
    from planarmp.scenario.scene import load_scenario
    sc = load_scenario(scene)
    pb = Problem.from_scenario(sc)
    res = run(pb, planner, seed=0, time_limit=30)
    assert res.success, res.reason
    D = res.dense_states
    assert np.allclose(D[0], pb.start) and np.allclose(D[-1], pb.goal.state)
    _feasible(sc.robot, D, sc.robot.turning_radius, sc.robot.steering == "dubins")
    assert shapely_state_valid(sc.robot, sc.scene, D).all()
    steps = np.hypot(*np.diff(D[:, :2], axis=0).T)
    assert steps.max() <= 0.01 * sc.scene.size * (1 + 1e-9)  # the format's density
    if sc.robot.steering == "dubins":
        assert res.stats["cusps"] == 0


def test_hybrid_astar_reverses_into_the_parking_spot():
    from planarmp.scenario.scene import load_scenario
    pb = Problem.from_scenario(load_scenario("parking-parallel"))
    res = run(pb, "hybrid-astar", seed=0, time_limit=30)
    assert res.success and res.stats["cusps"] >= 1
    assert any(v < 0 for v in pb.robot.directions(res.states))


# three-point-turn's shortcut path is already the shortest manoeuvre (4.5 pi: a half turn at full lock)
@pytest.mark.parametrize("scene,shorter", [("parking-parallel", True), ("three-point-turn", False)])
def test_polishing_moves_poses_to_shorten_a_path_and_keeps_it_valid(scene, shorter):
    """hybrid-astar's smoothing (shortcut, then poses moved where that shortens the curves meeting
    there) never lengthens a path, keeps it valid under the independent dense check, and on a
    lattice path with room to improve does better than shortcutting alone."""
    from oracle import assert_path_valid

    from planarmp.planners.shortcut import perturb, polish, shortcut
    from planarmp.scenario.scene import load_scenario
    pb = Problem.from_scenario(load_scenario(scene))
    raw = run(pb, "hybrid-astar", seed=0, time_limit=30, params={"smooth": False})
    assert raw.success, raw.reason

    def length(Q):
        return float(pb.robot.distance(Q[:-1], Q[1:]).sum())

    cut = shortcut(pb, raw.states, np.random.default_rng(0))
    scale = pb.robot.length / 2
    moved = perturb(pb, cut, np.random.default_rng(0), scale)
    assert length(moved) <= length(cut) + 1e-9 and len(moved) == len(cut)
    assert np.array_equal(moved[0], cut[0]) and np.array_equal(moved[-1], cut[-1])
    polished = polish(pb, raw.states, np.random.default_rng(0), scale)
    assert length(polished) <= length(cut) + 1e-9 and length(cut) <= length(raw.states) + 1e-9
    assert pb.checker.motions_valid(polished[:-1], polished[1:]).all()
    res = run(pb, "hybrid-astar", seed=0, time_limit=30)
    assert_path_valid(pb, res)
    if shorter:
        assert length(polished) < length(cut) - 1e-6 and length(res.states) < length(cut) - 1e-6


DEAD_END = """
format = 1
name = "dead-end"
[workspace]
bounds = [[0, 30], [0, 5]]
[robot]
type = "car"
length = 4.0
width = 1.8
steering = "dubins"
turning_radius = 4.5
[start]
pose = [10, 2.5, 0]
[[goal]]
pose = [5, 2.5, 0]
"""


@pytest.mark.parametrize("planner", ["hybrid-astar", "ompl:RRT", "rrt"])
def test_a_goal_behind_a_forward_only_car_in_a_narrow_street_fails_cleanly(planner):
    """A street 5 m wide, turning radius 4.5: a Dubins car cannot turn round, so the goal behind
    it is unreachable.  The lattice search says so when it has exhausted what it can reach; the
    sampling planners run out of time; none returns a path."""
    pb = Problem.from_scenario(parse_scenario(DEAD_END))
    res = run(pb, planner, seed=0, time_limit=1.5)
    assert not res.success and res.reason and len(res.states) == 0
    if planner == "hybrid-astar":
        assert "unreachable" in res.reason


@pytest.mark.parametrize("scene,planner", [("parking-parallel", "ompl:PRM"), ("parking-garage", "ompl:RRTConnect"),
                                           ("parking-garage", "ompl:PRM"), ("three-point-turn", "ompl:RRT"),
                                           ("three-point-turn", "ompl:RRTConnect"), ("dubins-slalom", "ompl:RRT"),
                                           ("dubins-slalom", "ompl:PRM")])
def test_ompl_planners_on_the_car_like_scenes_checked_from_the_json(tmp_path, scene, planner):
    """`planarmp plan` in a fresh process (OMPL's stream seeded there alone, so the run is
    reproducible), and the path checked from the JSON's dense_states alone."""
    import json
    import subprocess
    import sys

    from planarmp.scenario.scene import load_scenario
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "planarmp.cli", "plan", scene, "--planner", planner, "--seed", "1",
                        "--time-limit", "30", "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    r = json.loads(out.read_text())["results"][0]
    sc = load_scenario(scene)
    D = np.array(r["dense_states"])
    assert np.allclose(D[0], sc.start) and np.allclose(D[-1], sc.goals[0].state)
    _feasible(sc.robot, D, sc.robot.turning_radius, sc.robot.steering == "dubins")
    assert shapely_state_valid(sc.robot, sc.scene, D).all()
    assert r["stats"]["reproducible_seed"] is True


@pytest.mark.parametrize("kind", [0, 1])
def test_nearest_by_curve_is_the_exact_argmin_of_curve_lengths(kind):
    """The curve RRT's nearest node skips candidates by their straight distance; it must still
    pick what an argmin over every candidate's curve length picks (ties: the first)."""
    rng = np.random.default_rng(kind)
    for _ in range(200):
        m = int(rng.integers(1, 60))
        Q = np.column_stack([rng.uniform(0, 30, m), rng.uniform(0, 10, m), rng.uniform(-np.pi, np.pi, m)])
        Q[rng.integers(0, m, m // 4)] = Q[0]  # duplicates: ties
        cand = rng.permutation(m).astype(np.int64)[: int(rng.integers(1, m + 1))]
        q = Q[cand[-1]] if rng.random() < 0.2 else np.array([rng.uniform(0, 30), rng.uniform(0, 10),
                                                             rng.uniform(-np.pi, np.pi)])
        d = C.distances(kind, np.ascontiguousarray(Q[cand]), np.tile(q, (len(cand), 1)), 4.5)
        assert C.nearest_by_curve(kind, Q, cand, q, 4.5) == cand[int(np.argmin(d))]


@pytest.mark.parametrize("planner", ["hybrid-astar", "rrt", "prm"])
def test_dubins_dense_states_never_step_backward_where_curves_meet(planner):
    """Every dense step of a Dubins path goes forward, the tiny ones where two curves meet too
    (each curve's samples end on its state exactly)."""
    from planarmp.scenario.scene import load_scenario
    sc = load_scenario("dubins-slalom")
    for seed in (0, 1):
        res = run(Problem.from_scenario(sc), planner, seed=seed, time_limit=30)
        assert res.success, res.reason
        D = np.asarray(res.dense_states)
        d = D[1:, :2] - D[:-1, :2]
        along = d[:, 0] * np.cos(D[:-1, 2]) + d[:, 1] * np.sin(D[:-1, 2])
        assert along.min() >= -1e-12, along.min()
        assert np.array_equal(D[-1], res.states[-1])


WALLED_IN = """format = 1
name = "walled-in"
[workspace]
bounds = [[0, 30], [0, 20]]
[[obstacle]]
vertices = [[18, 6], [26, 6], [26, 7], [18, 7]]
[[obstacle]]
vertices = [[18, 13], [26, 13], [26, 14], [18, 14]]
[[obstacle]]
vertices = [[18, 7], [19, 7], [19, 13], [18, 13]]
[[obstacle]]
vertices = [[25, 7], [26, 7], [26, 13], [25, 13]]
[robot]
type = "car"
length = 4.0
width = 1.8
steering = "reeds-shepp"
turning_radius = 4.0
pose_point = -1.4
[start]
pose = [5, 10, 0]
[[goal]]
pose = [20.5, 10, 0]
"""


@pytest.mark.parametrize("planner", ["hybrid-astar", "prm", "rrt", "ompl:RRT", "ompl:RRTConnect", "ompl:PRM",
                                     "ompl:RRTstar", "ompl:PRMstar"])
def test_every_car_like_planner_returns_within_its_time_limit_on_an_unsolvable_scene(planner):
    """The goal is walled in: a planner either proves it unreachable or stops at its time limit,
    within max(1 s, 10%) of it."""
    import time
    sc = parse_scenario(WALLED_IN, "walled-in.toml")
    t0 = time.perf_counter()
    limit = 1.0
    res = run(Problem.from_scenario(sc), planner, seed=0, time_limit=limit)
    assert not res.success and res.reason
    assert time.perf_counter() - t0 <= limit + max(1.0, 0.1 * limit), res.reason


GAP = """format = 1
name = "gap-6.4"
[workspace]
bounds = [[0, 30], [0, 10]]
[[obstacle]]
name = "kerb"
vertices = [[0, 0], [30, 0], [30, 0.5], [0, 0.5]]
[[obstacle]]
name = "parked car A"
vertices = [[5, 0.7], [9, 0.7], [9, 2.5], [5, 2.5]]
[[obstacle]]
name = "parked car B"
vertices = [[15.4, 0.7], [19.4, 0.7], [19.4, 2.5], [15.4, 2.5]]
[robot]
type = "car"
length = 4.0
width = 1.8
steering = "reeds-shepp"
turning_radius = 4.0
[start]
pose = [6, 5, 0]
[[goal]]
pose = [12.2, 1.6, 0]
"""


def test_hybrid_astar_refines_until_it_parks_in_a_gap_its_first_resolution_cannot_represent():
    """A 6.4 m gap between two parked cars: the first resolution's lattice is exhausted; the
    search refines (and searches from the goal too) until it parks."""
    sc = parse_scenario(GAP, "gap.toml")
    pb = Problem.from_scenario(sc)
    res = run(pb, "hybrid-astar", seed=0, time_limit=30)
    assert res.success, res.reason
    assert res.stats["attempts"] > 2 and res.stats["resolution"]["cell"] < sc.robot.width / 4.5
    D = np.asarray(res.dense_states)
    assert shapely_state_valid(sc.robot, sc.scene, D).all()
    _feasible(sc.robot, D, sc.robot.turning_radius, False)
