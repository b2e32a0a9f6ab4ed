"""Arm self-collision and polyline (`segments`) walls in every checker, against shapely; the
kinematic-chain scenarios."""
import json

import numpy as np
import pytest
import shapely
from conftest import cli
from oracle import assert_path_valid, dense_states, shapely_state_valid

from planarmp.errors import ScenarioError
from planarmp.planners import Problem, run
from planarmp.scenario.kinematic_chain import horn, scenario_toml, start_goal
from planarmp.scenario.scene import Scene, load_scenario, parse_scenario
from planarmp.spaces import Arm, Car
from planarmp.validity import BatchChecker, StateChecker
from planarmp.validity.fcl_checker import FclChecker
from planarmp.validity.reference import ReferenceChecker


def wall_scene(bounds=((-2, 2), (-2, 2)), walls=(), polygons=()):
    outlines = [np.asarray(w, float) for w in walls] + [np.asarray(p, float) for p in polygons]
    closed = [False] * len(walls) + [True] * len(polygons)
    names = [f"o{i}" for i in range(len(outlines))]
    return Scene.from_outlines(bounds, outlines, names, closed)


def all_valid(robot, scene, Q):
    """Validity of Q by every checker: batch (compiled), numpy reference, single-state, FCL."""
    batch, ref = BatchChecker(robot, scene), ReferenceChecker(robot, scene)
    single, fc = StateChecker(robot, scene), FclChecker(robot, scene)
    return {"batch": batch.valid_mask(Q), "reference": ref.valid_mask(Q),
            "single": np.array([single.is_valid(q) for q in Q]), "fcl": np.array([fc.is_valid(q) for q in Q])}


def chain(links):
    """OMPL's kinematic-chain scene, its self-colliding arm and the demo's start joints."""
    scene = parse_scenario(scenario_toml(links), "kc.toml").scene
    return scene, Arm([1.0 / links] * links, self_collision=True), start_goal(links)[0]


def test_random_chain_states_agree_with_shapely_in_every_checker():
    links = 7
    scene, arm, q0 = chain(links)
    rng = np.random.default_rng(1)
    # joint angles near the start's curl, so that states inside the horn (valid or not) are common
    Q = np.vstack([q0 + rng.normal(0, s, (1500, links)) for s in (0.15, 0.6, 2.0)])
    expect = shapely_state_valid(arm, scene, Q)
    assert 0.1 < expect.mean() < 0.9
    for name, got in all_valid(arm, scene, Q).items():
        assert np.array_equal(got, expect), name


def test_self_collision_alone_agrees_with_shapely_and_is_off_by_default():
    scene = wall_scene(bounds=((-7, 7), (-7, 7)))
    rng = np.random.default_rng(2)
    Q = rng.uniform(-np.pi, np.pi, (4000, 6))
    on, off = Arm([1.0] * 6, self_collision=True), Arm([1.0] * 6)
    expect = shapely_state_valid(on, scene, Q)
    assert 0.2 < expect.mean() < 0.9
    for name, got in all_valid(on, scene, Q).items():
        assert np.array_equal(got, expect), name
    for name, got in all_valid(off, scene, Q).items():
        assert got.all(), name


@pytest.mark.parametrize("lengths,q,valid", [
    # link 3 comes down onto link 1: its tip 1e-7 above link 1, or 1e-7 past it (crossing)
    ([1.0, 0.5, 0.5 * np.sin(3 * np.pi / 4) - 1e-7], [0.0, 3 * np.pi / 4, 3 * np.pi / 4], True),
    ([1.0, 0.5, 0.5 * np.sin(3 * np.pi / 4) + 1e-7], [0.0, 3 * np.pi / 4, 3 * np.pi / 4], False),
    ([1.0, 0.5, 1.0], [0.0, np.pi / 2, 3 * np.pi / 4], False),  # link 3 crosses link 1
    # neighbours folded over each other share more than their joint: not a self-collision
    ([1.0, 1.0, 1.5], [0.0, np.pi, 0.0], True),
])
def test_grazing_link_pairs(lengths, q, valid):
    arm = Arm(lengths, self_collision=True)
    scene = wall_scene(bounds=((-5, 5), (-5, 5)))
    Q = np.array([q], float)
    assert shapely_state_valid(arm, scene, Q)[0] == valid
    for name, got in all_valid(arm, scene, Q).items():
        assert got[0] == valid, name


def test_segment_contacts_agree_with_shapely_on_a_grid():
    """Segments with ends on a 4 x 4 integer grid: exact touches, shared ends and collinear
    overlaps everywhere; the numpy and compiled contact tests agree with shapely on each."""
    from planarmp.geometry import segments_touch
    from planarmp.validity.primitives import _segs_touch
    rng = np.random.default_rng(6)
    S = rng.integers(0, 4, (3000, 4, 2)).astype(float)
    S = S[(S[:, 0] != S[:, 1]).any(1) & (S[:, 2] != S[:, 3]).any(1)]
    expect = shapely.intersects(shapely.linestrings(S[:, :2]), shapely.linestrings(S[:, 2:]))
    assert 0.2 < expect.mean() < 0.8
    assert np.array_equal(segments_touch(S[:, 0], S[:, 1], S[:, 2], S[:, 3]), expect)
    assert np.array_equal([_segs_touch(*s.ravel()) for s in S], expect)


@pytest.mark.parametrize("wall,valid", [
    ([[1.5, 0.0], [2.5, 0.0]], True),     # collinear with the link, beyond its end: no contact
    ([[1.0, 0.0], [2.5, 0.0]], False),    # collinear, sharing the link's end point
    ([[0.5, 0.0], [2.5, 0.0]], False),    # collinear overlap
    ([[1.0, -1.0], [1.0, 1.0]], False),   # the link's end touches the wall (a T)
    ([[1.0 + 1e-9, -1.0], [1.0 + 1e-9, 1.0]], True),
    ([[0.5, -1.0], [0.5, 1.0]], False),   # crossing
])
def test_grazing_a_wall(wall, valid):
    arm = Arm([0.5, 0.5])
    scene = wall_scene(walls=[wall])
    Q = np.zeros((1, 2))
    assert shapely_state_valid(arm, scene, Q)[0] == valid
    for name, got in all_valid(arm, scene, Q).items():
        assert got[0] == valid, name


def test_a_car_against_walls_agrees_with_shapely():
    scene = wall_scene(bounds=((0, 10), (0, 10)), walls=[[[2, 2], [8, 2], [8, 8]], [[5, 5], [5, 9]]],
                       polygons=[[[1, 7], [3, 7], [3, 9], [1, 9]]])
    car = Car(1.2, 0.5)
    Q = car.sample(np.random.default_rng(3), 5000, scene.bounds)
    expect = shapely_state_valid(car, scene, Q)
    assert 0.5 < expect.mean() < 0.98
    for name, got in all_valid(car, scene, Q).items():
        assert np.array_equal(got, expect), name


def test_clearance_counts_half_the_distance_between_links():
    """Per-link clearance: at most half the distance to a link that is not a neighbour (what
    makes the per-link cover sound), the same in the batch and single-state checkers and FCL."""
    scene = wall_scene(bounds=((-5, 5), (-5, 5)), walls=[[[-4, -4], [4, -4]]])
    arm = Arm([1.0, 0.5, 0.9], self_collision=True)
    q = np.array([0.0, 2.5, 2.0])
    P = arm.joints(q)[0]
    links = [shapely.LineString(P[i:i + 2]) for i in range(3)]
    d02 = links[0].distance(links[2])
    wall = shapely.LineString([[-4, -4], [4, -4]])
    walls = 5 - np.abs(P[1:]).max()  # joints' distance to the workspace walls
    expect = min(d02 / 2, min(li.distance(wall) for li in links), walls)
    got = [BatchChecker(arm, scene).clearance(q[None])[0], StateChecker(arm, scene).clearance(q),
           FclChecker(arm, scene).clearance(q)]
    assert np.allclose(got, expect, atol=1e-9), (got, expect)
    parts = BatchChecker(arm, scene).clearance_parts(q[None])[0]
    assert parts[0] <= d02 / 2 + 1e-12 and parts[2] <= d02 / 2 + 1e-12


def test_certified_chain_motions_never_pass_through_the_chain_or_the_horn():
    links = 6
    scene, arm, q0 = chain(links)
    rng = np.random.default_rng(4)
    batch, single, fc = BatchChecker(arm, scene), StateChecker(arm, scene), FclChecker(arm, scene)
    Q = q0 + rng.normal(0, 0.5, (4000, links))
    Q = Q[batch.valid_mask(Q)][:300]
    A, B = Q[:150], Q[150:300]
    B = arm.normalize(A + 0.4 * arm.difference(A, B))
    ok = batch.motions_valid(A, B)
    dense_ok = np.array([shapely_state_valid(arm, scene, dense_states(arm, np.stack([a, b]), 1e-3)).all()
                         for a, b in zip(A, B)])
    assert 0.1 < dense_ok.mean() < 0.95
    for name, got in (("batch", ok), ("single", np.array([single.motion_valid(a, b) for a, b in zip(A, B)])),
                      ("fcl", np.array([fc.motion_valid(a, b) for a, b in zip(A, B)])),
                      ("resolution", BatchChecker(arm, scene, method="resolution").motions_valid(A, B))):
        assert not (got & ~dense_ok).any(), name  # never accepts a colliding motion
        assert (got == dense_ok).mean() > 0.9, name


def test_a_motion_folding_the_chain_through_itself_is_rejected():
    arm = Arm([1.0, 1.0, 2.0], self_collision=True)
    scene = wall_scene(bounds=((-5, 5), (-5, 5)))
    # link 3 swings from crossing link 1's line left of it to crossing it right of it: both
    # ends are free, the swing passes through link 1
    a = np.array([0.0, 2.6, np.radians(225) - 2.6])
    b = np.array([0.0, 2.6, np.radians(330) - 2.6])
    P = arm.joints(np.stack([a, b]))
    assert all(not shapely.intersects(shapely.LineString(p[0:2]), shapely.LineString(p[2:4])) for p in P)
    assert not shapely_state_valid(arm, scene, dense_states(arm, np.stack([a, b]), 1e-3)).all()
    for chk in (BatchChecker(arm, scene), StateChecker(arm, scene), FclChecker(arm, scene)):
        assert chk.is_valid(a) and chk.is_valid(b)
        assert not chk.motion_valid(a, b), type(chk).__name__


def test_the_scenario_is_omplss_horn_and_its_start_and_goal():
    sc = load_scenario("kinematic-chain-10")
    assert sc.robot.self_collision and np.allclose(sc.robot.lengths, 0.1) and sc.robot.dim == 10
    lower, upper = horn(10)
    eps, w = np.log(10) / 10, 0.1
    assert np.allclose(lower[0], [w, -eps]) and np.allclose(upper[0], [w, eps]) and len(lower) == 10
    # each wall turns by pi/10 a segment, its segments w (1 +- pi eps) long
    seg = np.diff(lower, axis=0)
    assert np.allclose(np.hypot(*seg.T), w * (1 + np.pi * eps))
    assert np.allclose(np.diff(np.arctan2(seg[:, 1], seg[:, 0])), np.pi / 10)
    assert np.allclose(np.hypot(*np.diff(upper, axis=0).T), w * (1 - np.pi * eps))
    assert [np.allclose(o, h) for o, h in zip(sc.scene.outlines, (lower, upper))] == [True, True]
    assert sc.scene.closed == (False, False)
    q0, q1 = start_goal(10)
    assert np.allclose(sc.start, q0) and np.allclose(sc.goals[0].state, q1)
    assert q0[0] == 0 and np.allclose(q0[1:], np.pi / 10) and np.isclose(q1[0], np.pi - 0.001) and not q1[1:].any()


@pytest.mark.parametrize("planner", ["rrt-connect", "ompl:RRTConnect", "ompl:KPIECE1"])
def test_planners_thread_the_horn_with_valid_paths(planner):
    pb = Problem.from_scenario(parse_scenario(scenario_toml(6), "kc.toml"))
    res = run(pb, planner, seed=1, time_limit=30)
    assert_path_valid(pb, res)


def test_scenarios_make_writes_a_loading_scenario(tmp_path):
    out = tmp_path / "kc7.toml"
    r = cli("scenarios", "--make", "kinematic-chain", "--links", "7", "-o", str(out))
    assert r.returncode == 0, r.stderr
    sc = parse_scenario(out.read_text(), str(out))
    assert sc.name == "kinematic-chain-7" and sc.robot.dim == 7 and len(sc.scene.outlines) == 2
    r = cli("plan", str(out), "--planner", "rrt-connect", "--json", str(tmp_path / "r.json"))
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "r.json").read_text())["results"][0]["success"]
    for args, msg in ((["--links", "2"], "--links must be an integer >= 3"), ([], "needs --links N")):
        r = cli("scenarios", "--make", "kinematic-chain", *args, "-o", str(tmp_path / "bad.toml"))
        assert r.returncode == 2 and msg in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "bad.toml").exists()


@pytest.mark.parametrize("obstacle,msg", [
    ('segments = [[0, 0]]', "a polyline needs at least 2 points"),
    ('segments = [[0, 0], [0, 0], [1, 1]]', "segment 0 has zero length"),
    ('segments = [[0, 0], [1, 1]]\nvertices = [[0, 0], [1, 0], [0, 1]]', "exactly one of vertices"),
    ('segments = [[0, "a"], [1, 1]]', "expected a list of [x, y] pairs"),
])
def test_bad_segments_are_one_line_errors(obstacle, msg):
    text = ('format = 1\nname = "w"\n[workspace]\nbounds = [[0, 10], [0, 10]]\n[[obstacle]]\n' + obstacle +
            '\n[robot]\ntype = "arm"\nbase = [5, 5]\nlink_lengths = [1, 1]\n[start]\njoints_deg = [0, 0]\n'
            '[[goal]]\njoints_deg = [90, 0]\n')
    with pytest.raises(ScenarioError) as ei:
        parse_scenario(text, "w.toml")
    assert msg in str(ei.value) and "obstacle 0" in str(ei.value) and "\n" not in str(ei.value)


def test_self_collision_must_be_a_boolean_and_a_self_colliding_start_is_named():
    head = ('format = 1\nname = "s"\n[workspace]\nbounds = [[-5, 5], [-5, 5]]\n[robot]\ntype = "arm"\n'
            'link_lengths = [1, 0.5, 1]\n')
    tail = '[start]\njoints_deg = [0, 90, 135]\n[[goal]]\njoints_deg = [0, 0, 0]\n'
    with pytest.raises(ScenarioError, match="robot.self_collision: expected true or false"):
        parse_scenario(head + 'self_collision = "yes"\n' + tail, "s.toml")
    with pytest.raises(ScenarioError, match="in collision with itself"):
        parse_scenario(head + 'self_collision = true\n' + tail, "s.toml")
    assert parse_scenario(head + tail, "s.toml").robot.self_collision is False
