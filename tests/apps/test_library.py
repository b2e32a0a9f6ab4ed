"""planarmp as a Python library: scenarios built in code (checked as files are), their TOML
round trip, notebook pictures, and a benchmark that returns a DataFrame."""
import numpy as np
import pytest

import planarmp
from planarmp import Scenario
from planarmp.errors import ScenarioError
from planarmp.scenario.scene import load_scenario

PNG = b"\x89PNG\r\n\x1a\n"


def five_link_arm():
    return Scenario.arm(links=[2, 2, 1.5, 1, 1], base=(0, 0), obstacles=[[(3, 1), (5, 1), (5, 3), (3, 3)]],
                        start={"joints_deg": [0, 0, 0, 0, 0]}, goal={"end_effector": [-4, 3]},
                        bounds=((-8, 8), (-8, 8)))


def test_an_arm_built_in_code_plans_and_round_trips_through_toml():
    sc = five_link_arm()
    assert sc.robot.dim == 5 and len(sc.goals) == 1 and np.allclose(sc.robot.lengths, [2, 2, 1.5, 1, 1])
    again = load_scenario(sc.to_toml())
    assert again == sc and again.to_toml() == sc.to_toml()
    np.testing.assert_allclose(again.goals[0].state, sc.goals[0].state)
    res = planarmp.plan(sc, planner="rrt-connect", seed=1, time_limit=10)
    assert res.success
    assert res._repr_png_().startswith(PNG) and sc._repr_png_().startswith(PNG)


def test_cars_needles_walls_and_several_goals():
    car = Scenario.car(length=1.0, width=0.5, start=(1, 1, 0), goal=[(8, 8, 90), {"pose": [8, 2, 0]}],
                       steering="reeds-shepp", turning_radius=1.0, pose_point=-0.3, wheelbase=0.8,
                       limits={"speed": 1.0, "accel": 0.5, "steer_rate": 1.0},
                       obstacles=[{"segments": [[4, 0], [4, 6]], "name": "wall"}])
    assert car.robot.kind == "carlike" and len(car.goals) == 2 and car.robot.limits.accel == 0.5
    assert car.scene.names == ("wall",) and car.scene.closed == (False,)
    res = planarmp.plan(car, planner="hybrid-astar", seed=0, time_limit=20)
    assert res.success and res.trajectory is not None  # drive limits: the trajectory comes along
    needle = Scenario.needle(length=0.6, width=0.4, wheel_radius=1.0, speed=1.0, turn_rates_deg=[-40, 0, 40],
                             start=(1, 5, 0), goal={"position": [8, 5], "tolerance": 0.5})
    assert needle.robot.kind == "needle" and load_scenario(needle.to_toml()) == needle


@pytest.mark.parametrize("build,words", [
    (lambda: Scenario.arm(links=[2, -1], start={"joints_deg": [0, 0]}, goal={"joints_deg": [9, 0]}),
     "Scenario.arm(): argument links: every link length must be positive"),
    (lambda: Scenario.arm(links=[2, 2], base=(50, 0), start={"joints_deg": [0, 0]}, goal={"joints_deg": [9, 0]}),
     "Scenario.arm(): argument base: is outside the workspace bounds"),
    (lambda: Scenario.car(length=1, width=0.5, start=(1, 1, 0), goal=(8, 8, 90),
                          obstacles=[[(0, 0), (2, 2), (2, 0), (0, 2)]]),
     "Scenario.car(): argument obstacles[0] vertices: polygon is self-intersecting"),
    (lambda: Scenario.car(length=1, width=0.5, start=(1, 1), goal=(8, 8, 90)),
     "Scenario.car(): argument start: a pose is (x, y, theta_deg)"),
    (lambda: Scenario.car(length=1, width=0.5, start=(1, 1, 0), goal=(8, 8, 90), steering="dubins"),
     "Scenario.car(): argument turning_radius: missing required key"),
])
def test_a_bad_argument_is_named_in_one_line(build, words):
    with pytest.raises(ScenarioError) as e:
        build()
    assert str(e.value).startswith(words) and "\n" not in str(e.value), str(e.value)


# planarmp.bench and planarmp.load_bench: examples/notebooks/benchmark.ipynb runs a sweep and checks its
# DataFrame (tests/test_notebooks.py)
