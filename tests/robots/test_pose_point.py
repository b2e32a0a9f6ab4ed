"""A car's pose point anywhere on its long axis: every checker places the same body for a
scene and its `pose_point` twin, and planners plan with it."""
import numpy as np
import pytest
from oracle import assert_path_valid, shapely_state_valid

from planarmp.errors import ScenarioError
from planarmp.planners import Problem, run
from planarmp.scenario.scene import Goal, Scene, parse_scenario
from planarmp.spaces import Car, CarLike
from planarmp.validity.batch import BatchChecker
from planarmp.validity.fcl_checker import FclChecker
from planarmp.validity.reference import ReferenceChecker
from planarmp.validity.state import StateChecker

SCENE = Scene.build(((0, 20), (0, 12)), [[(5, 3), (9, 3), (9, 6), (5, 6)], [(12, 7), (16, 8), (13, 11)],
                                         [(2, 8), (4, 8), (3, 10)]])


def _twin_poses(Q, pp):
    """Poses of the pose point `pp` ahead of the centre, for centre poses Q: the same body."""
    return np.c_[Q[:, 0] + pp * np.cos(Q[:, 2]), Q[:, 1] + pp * np.sin(Q[:, 2]), Q[:, 2]]


@pytest.mark.parametrize("make", [lambda pp: Car(4.689, 1.942, pp),
                                  lambda pp: CarLike(4.689, 1.942, "reeds-shepp", 3.0, pp)])
def test_a_pose_point_twin_has_the_same_validity_in_every_checker(make):
    rng = np.random.default_rng(7)
    Q = np.c_[rng.uniform(-1, 21, 10_000), rng.uniform(-1, 13, 10_000), rng.uniform(-np.pi, np.pi, 10_000)]
    centre, rear = make(0.0), make(-1.4155)
    Q2 = _twin_poses(Q, -1.4155)
    assert np.allclose(rear.body(Q2), centre.body(Q))
    want = shapely_state_valid(centre, SCENE, Q)
    assert 0.05 < want.mean() < 0.9
    assert (shapely_state_valid(rear, SCENE, Q2) == want).all()
    assert (BatchChecker(rear, SCENE).valid_mask(Q2) == want).all()
    assert (ReferenceChecker(rear, SCENE).valid_mask(Q2) == want).all()
    single, fcl = StateChecker(rear, SCENE), FclChecker(rear, SCENE)
    for i in range(0, 10_000, 10):  # one state at a time: every tenth
        assert single.is_valid(Q2[i]) == want[i] == fcl.is_valid(Q2[i]), i


def test_the_sweep_bound_uses_the_body_point_farthest_from_the_pose_point():
    car = Car(4.0, 2.0, -1.5)
    assert car.rho == pytest.approx(np.hypot(3.5, 1.0))
    a, b = np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.3])
    moved = np.abs(car.body(b[None]) - car.body(a[None])).max()
    assert moved <= car.sweep_bound(a, b) + 1e-12
    with pytest.raises(ValueError, match="pose_point"):
        Car(4.0, 2.0, 2.5)


CASE = """format = 1
name = "rear-axle"
[workspace]
bounds = [[0, 20], [0, 12]]
[[obstacle]]
vertices = [[5, 3], [9, 3], [9, 6], [5, 6]]
[robot]
type = "car"
length = 4.689
width = 1.942
steering = "reeds-shepp"
turning_radius = 3.6
pose_point = -1.4155
[start]
pose = [2.5, 1.5, 0]
[[goal]]
pose = [14, 4, 90]
"""


def test_scenario_pose_point_is_read_checked_and_planned_with():
    sc = parse_scenario(CASE, "rear.toml")
    assert sc.robot.pose_point == -1.4155 and sc.robot.describe()["pose_point"] == -1.4155
    with pytest.raises(ScenarioError, match=r"robot.pose_point.*\[-2.3445, 2.3445\]"):
        parse_scenario(CASE.replace("pose_point = -1.4155", "pose_point = -3"), "bad.toml")
    # start at x = 2.5 is inside the bounds only because the body reaches 2.5 - 0.929 behind it
    with pytest.raises(Exception, match="outside the workspace"):
        parse_scenario(CASE.replace("pose = [2.5, 1.5, 0]", "pose = [0.5, 1.5, 0]"), "bad.toml")
    pb = Problem.from_scenario(sc)
    for planner in ("hybrid-astar", "prm", "ompl:RRTConnect"):
        res = run(pb, planner, seed=0, time_limit=30)
        assert_path_valid(pb, res)
        D = np.asarray(res.dense_states)
        assert shapely_state_valid(sc.robot, sc.scene, D).all()


def test_the_holonomic_car_plans_with_a_pose_point():
    car = Car(1.0, 0.4, 0.5)  # posed by its front edge
    pb = Problem(SCENE, car, np.array([2.0, 2.0, 0.0]), Goal(state=np.array([17.0, 10.0, 1.0])))
    for planner in ("rrt-connect", "potential", "ompl:RRTConnect"):
        assert_path_valid(pb, run(pb, planner, seed=1, time_limit=30))
