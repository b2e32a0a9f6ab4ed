"""Cars of any shape (one simple polygon, convex or not, or several): the same validity as the
rectangle in every checker, random shapes against shapely, motions never accepted through an
obstacle, planners on a hexagon, an L and a body of three bars, one-line errors."""
import numpy as np
import pytest
from oracle import assert_path_valid, shapely_state_valid

import planarmp
from planarmp import Scenario
from planarmp.errors import ScenarioError
from planarmp.planners import Problem
from planarmp.scenario.scene import parse_scenario
from planarmp.validity.batch import BatchChecker
from planarmp.validity.fcl_checker import FclChecker
from planarmp.validity.reference import ReferenceChecker

SEED_CAR = open("planarmp/scenarios/seed-car.toml").read()
HEXAGON = "shape = [[0.5, 0], [0.3, 0.2], [-0.4, 0.2], [-0.5, 0], [-0.4, -0.2], [0.3, -0.2]]"


def _states(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(0, 10, n), rng.uniform(0, 10, n), rng.uniform(-np.pi, np.pi, n)]


def _every_checker(sc, Q):
    pb = Problem.from_scenario(sc)
    fcl, single = FclChecker(sc.robot, sc.scene), pb.single_checker()
    return {"batch": BatchChecker(sc.robot, sc.scene).valid_mask(Q), "reference": ReferenceChecker(sc.robot, sc.scene)
            .valid_mask(Q), "fcl": np.array([fcl.is_valid(q) for q in Q]),
            "single": np.array([single.is_valid(q) for q in Q])}


def test_a_rectangle_as_shape_is_the_rectangle_in_every_checker():
    rect = parse_scenario(SEED_CAR, "rect")
    same = parse_scenario(SEED_CAR.replace("length = 1.0\nwidth = 0.3", "shape = [[0.5, -0.15], [0.5, 0.15], "
                                           "[-0.5, 0.15], [-0.5, -0.15]]"), "shape")
    assert same.robot.shape is not None and same.robot.rho == pytest.approx(rect.robot.rho)
    Q = _states(10_000)
    a, b = _every_checker(rect, Q), _every_checker(same, Q)
    assert 0.2 < a["batch"].mean() < 0.9
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    A, B = Q[:500], Q[500:1000]
    np.testing.assert_array_equal(BatchChecker(rect.robot, rect.scene).motions_valid(A, B),
                                  BatchChecker(same.robot, same.scene).motions_valid(A, B))


def test_random_convex_shapes_agree_with_shapely():
    rng = np.random.default_rng(4)
    checked = 0
    for trial in range(10):
        k = int(rng.integers(3, 9))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        P = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.1, 0.35, 2) + rng.uniform(-0.05, 0.05, 2)
        text = SEED_CAR.replace("length = 1.0\nwidth = 0.3", f"shape = {P.tolist()}")
        try:
            sc = parse_scenario(text, "random")
        except ScenarioError as exc:  # a random hull may put the start or a goal in collision
            assert any(w in str(exc) for w in ("collision", "collinear", "outside the workspace")), str(exc)
            continue
        Q = _states(3000, trial)
        want = shapely_state_valid(sc.robot, sc.scene, Q)
        for name, got in _every_checker(sc, Q).items():
            np.testing.assert_array_equal(got, want, err_msg=f"{name}, shape {P.tolist()}")
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("planner", ["rrt-connect", "prm", "kpiece", "ompl:RRTConnect", "potential"])
def test_planners_drive_a_hexagon_car(planner):
    sc = parse_scenario(SEED_CAR.replace("length = 1.0\nwidth = 0.3", HEXAGON), "hexagon")
    res = planarmp.plan(sc, planner=planner, seed=1, time_limit=30)
    assert_path_valid(Problem.from_scenario(sc), res)


def test_a_car_like_hexagon_parks():
    car = Scenario.car(shape=[[2.0, 0], [1.5, 0.9], [-1.0, 0.9], [-1.5, 0], [-1.0, -0.9], [1.5, -0.9]],
                       steering="reeds-shepp", turning_radius=4.0, start=(5, 5, 0), goal=(22, 12, 90),
                       bounds=((0, 30), (0, 20)), obstacles=[[(10, 0), (14, 0), (14, 9), (10, 9)]])
    res = planarmp.plan(car, planner="hybrid-astar", seed=0, time_limit=20)
    assert_path_valid(Problem.from_scenario(car), res)


L_SHAPE = [[0.5, -0.15], [0.5, 0.15], [-0.1, 0.15], [-0.1, 0.35], [-0.5, 0.35], [-0.5, -0.15]]
THREE_BARS = [[[-0.5, 0.15], [0.5, 0.15], [0.5, 0.2], [-0.5, 0.2]], [[-0.5, -0.025], [0.5, -0.025], [0.5, 0.025],
              [-0.5, 0.025]], [[-0.5, -0.2], [0.5, -0.2], [0.5, -0.15], [-0.5, -0.15]]]


def _star(rng, k):
    """A random star-shaped (simple, usually non-convex) polygon of k vertices around the origin."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    while np.diff(np.r_[ang, ang[0] + 2 * np.pi]).min() < 0.15:
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.08, 0.4, k)
    return np.c_[r * np.cos(ang), r * np.sin(ang)]


def _body_scene(body: str, seed_text=SEED_CAR):
    return parse_scenario(seed_text.replace("length = 1.0\nwidth = 0.3", body), "body")


def test_random_non_convex_and_multi_part_bodies_agree_with_shapely():
    rng = np.random.default_rng(11)
    checked, non_convex = 0, 0
    for trial in range(16):
        if trial % 2:
            polys = [_star(rng, int(rng.integers(5, 11))) + rng.uniform(-0.3, 0.3, 2) for _ in range(2)]
            body = f"shapes = {[P.tolist() for P in polys]}"
        else:
            body = f"shape = {_star(rng, int(rng.integers(5, 13))).tolist()}"
        try:
            sc = _body_scene(body)
        except ScenarioError as exc:  # a random body may put the start or a goal in collision
            assert any(w in str(exc) for w in ("collision", "collinear", "outside the workspace")), str(exc)
            continue
        non_convex += len(sc.robot.rigid_body.parts) > len(sc.robot.rigid_body.outlines)
        Q = _states(2000, trial)
        want = shapely_state_valid(sc.robot, sc.scene, Q)
        assert 0.05 < want.mean() < 0.98
        for name, got in _every_checker(sc, Q).items():
            np.testing.assert_array_equal(got, want, err_msg=f"{name}, {body}")
        checked += 1
    assert checked >= 8 and non_convex >= 4


def test_certified_motions_of_a_non_convex_body_never_cross_an_obstacle():
    sc = _body_scene(f"shape = {L_SHAPE}")
    chk = BatchChecker(sc.robot, sc.scene)
    rng = np.random.default_rng(3)
    Q = _states(6000, 5)
    Q = Q[chk.valid_mask(Q)]
    A, B = Q[:1000], Q[1:1001] + 0.0
    B[:, :2] = A[:, :2] + rng.uniform(-1.5, 1.5, (len(A), 2))
    B[:, 2] = A[:, 2] + rng.uniform(-1.5, 1.5, len(A))
    ok = chk.motions_valid(A, B)
    assert 0.1 < ok.mean() < 0.9
    for a, b in zip(A[ok], B[ok]):
        t = np.linspace(0, 1, 400)[:, None]
        D = sc.robot.difference(a[None], b[None])[0]
        assert shapely_state_valid(sc.robot, sc.scene, a + t * D).all(), (a, b)
    # the convex hull would refuse states the L's notch leaves free
    hull = _body_scene("shape = [[0.5, -0.15], [0.5, 0.15], [-0.1, 0.35], [-0.5, 0.35], [-0.5, -0.15]]")
    assert (chk.valid_mask(Q) > BatchChecker(hull.robot, hull.scene).valid_mask(Q)).any()


@pytest.mark.parametrize("planner", ["rrt-connect", "ompl:RRTConnect", "prm", "potential"])
def test_planners_drive_an_l_shaped_car(planner):
    sc = _body_scene(f"shape = {L_SHAPE}")
    res = planarmp.plan(sc, planner=planner, seed=2, time_limit=30)
    assert_path_valid(Problem.from_scenario(sc), res)


@pytest.mark.parametrize("planner", ["rrt-connect", "ompl:RRTConnect", "kpiece"])
def test_planners_drive_a_body_of_three_bars(planner):
    sc = _body_scene(f"shapes = {THREE_BARS}")
    assert len(sc.robot.rigid_body.parts) == 3 and sc.robot.length == pytest.approx(1.0)
    res = planarmp.plan(sc, planner=planner, seed=2, time_limit=30)
    assert_path_valid(Problem.from_scenario(sc), res)


def test_a_car_like_l_parks_and_its_scenario_round_trips():
    car = Scenario.car(shape=[[2.0, -0.9], [2.0, 0.9], [0.0, 0.9], [0.0, 0.3], [-1.5, 0.3], [-1.5, -0.9]],
                       steering="reeds-shepp", turning_radius=4.0, start=(5, 5, 0), goal=(22, 12, 90),
                       bounds=((0, 30), (0, 20)), obstacles=[[(10, 0), (14, 0), (14, 9), (10, 9)]])
    assert parse_scenario(car.to_toml(), "again") == car
    res = planarmp.plan(car, planner="hybrid-astar", seed=0, time_limit=20)
    assert_path_valid(Problem.from_scenario(car), res)


def test_the_viewer_gets_every_outline_of_a_body():
    from planarmp.web.shapes import draw_json, scene_json
    sc = _body_scene(f"shapes = {THREE_BARS}")
    js = scene_json(sc)
    assert js["robot"]["body"] == "polygons" and len(js["start"]["body"]) == 3
    assert js["robot"]["shapes"] == [np.asarray(P).tolist() for P in sc.robot.shapes]
    res = planarmp.plan(sc, planner="rrt-connect", seed=0, time_limit=10)
    frames = draw_json(sc, res)["frames"]
    assert all(len(f) == 3 and all(len(P) == 4 for P in f) for f in frames)


@pytest.mark.parametrize("robot,words", [
    ("shape = [[1, 0], [-1, 1], [-1, -1]]\nlength = 2", "robot.length: give either shape"),
    ("shapes = [[[1, 0], [-1, 1], [-1, -1]], [[0, 0], [1, 1], [1, 0], [0, 1]]]",
     "robot.shapes[1]: polygon is self-intersecting"),
    ("shapes = []", "robot.shapes: expected a non-empty list"),
    ("shape = [[1, 0], [-1, 1], [-1, -1]]\nshapes = [[[1, 0], [-1, 1], [-1, -1]]]", "robot.shapes: give either"),
    ("shape = [[0, 0], [1, 1], [1, 0], [0, 1]]", "robot.shape: polygon is self-intersecting"),
])
def test_bad_shapes_are_one_line_errors(robot, words):
    with pytest.raises(ScenarioError, match=words.replace("(", r"\(").replace("[", r"\[")) as e:
        parse_scenario(SEED_CAR.replace("length = 1.0\nwidth = 0.3", robot), "s.toml")
    assert "\n" not in str(e.value)


def test_the_potential_field_refuses_a_body_of_several_polygons_in_one_line():
    from planarmp.errors import PlannerError
    sc = _body_scene(f"shapes = {THREE_BARS}")
    with pytest.raises(PlannerError, match="several polygons") as e:
        planarmp.plan(sc, planner="potential", seed=0, time_limit=5)
    assert "\n" not in str(e.value)
