"""Cars of any convex shape: the same validity as the rectangle in every checker, random shapes
against shapely, planners on a hexagon car, one-line errors for what is not supported."""
import numpy as np
import pytest
from conftest import assert_path_valid, shapely_state_valid

import planarmp
from planarmp import Scenario
from planarmp.errors import ScenarioError
from planarmp.planners import Problem
from planarmp.scene import parse_scenario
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


@pytest.mark.parametrize("robot,words", [
    ("shape = [[1, 0], [0, 1], [0.2, 0.2], [-1, 0], [0, -1]]", "robot.shape: a non-convex body is not supported yet"),
    ("shape = [[1, 0], [-1, 1], [-1, -1]]\nlength = 2", "robot.length: give either shape"),
    ("shapes = [[[1, 0], [-1, 1], [-1, -1]]]", "robot.shapes: a body of several polygons is not supported yet"),
    ("shape = [[0, 0], [1, 1], [1, 0], [0, 1]]", "robot.shape: polygon is self-intersecting"),
])
def test_unsupported_or_bad_shapes_are_one_line_errors(robot, words):
    with pytest.raises(ScenarioError, match=words.replace("(", r"\(")) as e:
        parse_scenario(SEED_CAR.replace("length = 1.0\nwidth = 0.3", robot), "s.toml")
    assert "\n" not in str(e.value)
