import numpy as np
import pytest
from conftest import cli

from planarmp.errors import IKError, InvalidStartError, ScenarioError
from planarmp.scenario.scene import load_scenario, parse_scenario, shipped_scenarios
from planarmp.validity import BatchChecker

CAR = """
format = 1
name = "t"
[workspace]
bounds = [[0, 10], [0, 10]]
[[obstacle]]
name = "box"
vertices = [[4, 4], [6, 4], [6, 6], [4, 6]]
[robot]
type = "car"
length = 1.0
width = 0.3
[start]
pose = [1, 1, 0]
[[goal]]
pose = [9, 9, 90]
"""

ARM = """
format = 1
name = "a"
[workspace]
bounds = [[0, 100], [0, 100]]
[robot]
type = "arm"
base = [0, 0]
link_lengths = [30, 30, 30, 30]
[start]
end_effector = [15, 75]
[[goal]]
end_effector = [80, 35]
"""


def test_shipped():
    names = shipped_scenarios()
    assert {"seed-arm", "seed-arm5", "seed-car", "seed-needle-1", "seed-needle-2"} <= set(names)
    for n in names:
        sc = load_scenario(n)
        assert sc.name == n


@pytest.mark.parametrize("name,n", [("seed-arm", 4), ("seed-arm5", 5)])
def test_seed_arm_choice(name, n):
    """Both targets reachable; the straight joint-space line between the IK solutions collides."""
    sc = load_scenario(name)
    assert sc.robot.dim == n
    assert np.allclose(sc.robot.end_effector(sc.start)[0], [15, 75], atol=1e-6)
    assert np.allclose(sc.robot.end_effector(sc.goals[0].state)[0], [80, 35], atol=1e-6)
    chk = BatchChecker(sc.robot, sc.scene)
    assert chk.is_valid(sc.start) and chk.is_valid(sc.goals[0].state)
    assert not chk.motion_valid(sc.start, sc.goals[0].state)
    assert sc.planner_params["prm"] == {"samples": 1000, "neighbors": 15}
    # the course report's tolerance; not its 1-degree step (it fails: see the file's comment); its N on seed-arm
    assert sc.planner_params["rrt"] == ({"max_nodes": 5000, "goal_tolerance_deg": 3.0} if n == 4 else
                                        {"goal_tolerance_deg": 3.0})


def test_seed_car_and_needles():
    sc = load_scenario("seed-car")
    assert len(sc.scene.obstacles) == 6 and np.allclose(sc.goals[0].state, [2, 8, np.pi / 4])
    n1, n2 = load_scenario("seed-needle-1"), load_scenario("seed-needle-2")
    assert [g.position.tolist() for g in n1.goals] == [[35, 40], [10, 35], [45, 35]]
    assert [g.position.tolist() for g in n2.goals] == [[35, 40], [30, 27], [48, 25]]
    assert n1.robot.v == pytest.approx(0.8) and np.allclose(np.degrees(n1.robot.turn_rates), [-30, 0, 30])


def bad(text, match, cls=ScenarioError):
    with pytest.raises(cls, match=match) as ei:
        parse_scenario(text, "bad.toml")
    msg = str(ei.value)
    assert msg.startswith("bad.toml: ") and "\n" not in msg
    return msg


@pytest.mark.parametrize("edit,match", [
    (lambda s: s.replace("[robot]", "[robot\n"), "malformed TOML"),
    (lambda s: s + "\nextra = 1\n", "extra: unknown key"),
    (lambda s: s.replace('width = 0.3', 'width = 0.3\ncolour = "red"'), "robot.colour: unknown key"),
    (lambda s: s.replace("length = 1.0", 'length = "long"'), "robot.length: expected a number"),
    (lambda s: s.replace("length = 1.0", "length = nan"), "robot.length: must be finite"),
    (lambda s: s.replace("length = 1.0", "length = -1.0"), "robot.length: must be positive"),
    (lambda s: s.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [6, 4]]"), "obstacle 0 .'box'. vertices: .*at least 3"),
    (lambda s: s.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [5, 5], [6, 6]]"), "'box'.*collinear"),
    (lambda s: s.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [6, 6], [6, 4], [4, 6]]"), "'box'.*self-intersecting"),
    (lambda s: s.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [6, inf], [6, 6], [4, 6]]"), "'box'.*finite"),
    (lambda s: s.replace("[[0, 10], [0, 10]]", "[[10, 0], [0, 10]]"), "workspace.bounds: x bounds are inverted"),
    (lambda s: s.replace("pose = [1, 1, 0]", "pose = [-1, 1, 0]"), "start.pose: is outside the workspace"),
    (lambda s: s.replace("pose = [9, 9, 90]", "pose = [5, 5, 0]"), "goal 0.pose: is in collision with 'box'"),
    (lambda s: s.replace('type = "car"', 'type = "boat"'), "robot.type: unknown robot type 'boat'"),
    (lambda s: s.replace("format = 1", "format = 2"), "format: unsupported"),
    (lambda s: s.replace("pose = [1, 1, 0]", "pose = [1, 1]"), "start.pose: expected 3 numbers"),
    (lambda s: s + '\n[planner.prm]\nsamples = [1, 2]\n', "planner.prm.samples: expected a single value"),
    (lambda s: s.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [1e308, 4], [6, 6], [4, 6]]"), "'box'.*within"),
    (lambda s: s.replace("[[0, 10], [0, 10]]", "[[0, 1e160], [0, 10]]"), "workspace.bounds: must lie within"),
])
def test_malformed_car(edit, match):
    bad(edit(CAR), match)


@pytest.mark.parametrize("table,match", [
    ('[planner.nope]\nx = 1\n', "planner.nope: unknown planner 'nope'"),
    ('[planner.prm]\nsampels = 10\n', "planner.prm: unknown parameter 'sampels'"),
    ('[planner.prm]\nsamples = "many"\n', "planner.prm: parameter 'samples' expects int"),
])
def test_bad_planner_tables_are_refused_by_the_planner_side(tmp_path, table, match):
    """The scene keeps its tables raw; the registry checks them (CLI before planning, `run`,
    `planarmp.plan`), with the same one-line error naming the file."""

    from planarmp.errors import PlannerError
    from planarmp.planners.registry import check_tables
    sc = parse_scenario(CAR + "\n" + table, "bad.toml")
    with pytest.raises(PlannerError, match=match) as ei:
        check_tables(sc.planner_params, "bad.toml: ")
    assert str(ei.value).startswith("bad.toml: ") and "\n" not in str(ei.value)
    f = tmp_path / "bad.toml"
    f.write_text(CAR + "\n" + table)
    p = cli("plan", str(f), "--planner", "rrt-connect")
    assert p.returncode == 2 and match.split(": ")[-1].split("'")[0] in p.stderr and p.stderr.count("\n") == 1


def test_scene_imports_no_planner_code():
    import subprocess
    import sys
    code = "import sys, planarmp.scenario.scene; print(any(m.startswith('planarmp.planners') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip()
    assert out == "False"


def test_start_in_collision_is_invalid_start():
    bad(CAR.replace("pose = [1, 1, 0]", "pose = [4.2, 4.2, 0]"), "start.pose: is in collision", InvalidStartError)


def test_ik_errors():
    bad(ARM.replace("end_effector = [80, 35]", "end_effector = [99, 99]"), "goal 0.end_effector: .*out of reach", IKError)
    inner = ARM.replace("[30, 30, 30, 30]", "[60, 10, 10, 10]").replace("end_effector = [15, 75]", "end_effector = [5, 5]")
    bad(inner, "start.end_effector: .*too close to the base", IKError)
    walled = ARM.replace("[robot]", '[[obstacle]]\nvertices = [[70, 25], [90, 25], [90, 45], [70, 45]]\n[robot]')
    bad(walled, "goal 0.end_effector: every IK solution .* in collision", IKError)
    bad(ARM.replace("end_effector = [15, 75]", "joints_deg = [0, 0]"), "start.joints_deg: expected 4 numbers")
    bad(ARM.replace("end_effector = [15, 75]", "end_effector = [15, 75]\njoints_deg = [0, 0, 0, 0]"), "exactly one")


def test_missing_file_and_unknown_name():
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario("/nonexistent/x.toml")
    with pytest.raises(ScenarioError, match="unknown scenario"):
        load_scenario("seed-nothing")


def test_unseen_scenario_plans(tmp_path):
    """A scenario written to the format, never seen before, plans like the shipped ones."""
    from oracle import assert_path_valid

    from planarmp.planners import Problem, run
    f = tmp_path / "mine.toml"
    f.write_text(CAR)
    sc = load_scenario(str(f))
    pb = Problem.from_scenario(sc)
    for planner in ("prm", "ompl:RRTConnect"):
        res = run(pb, planner, seed=3, time_limit=30)
        assert_path_valid(pb, res)


def test_extreme_magnitudes_print_one_line_and_no_warning(tmp_path):
    import warnings
    f = tmp_path / "huge.toml"
    f.write_text(CAR.replace("[[4, 4], [6, 4], [6, 6], [4, 6]]", "[[4, 4], [1e308, 4], [6, 6], [4, 6]]"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        p = cli("show", str(f), "--out", str(tmp_path / "x.png"))
    assert not caught, [str(w.message) for w in caught]
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "Warning" not in p.stderr
    assert not (tmp_path / "x.png").exists()


def test_validity_imports_no_scene_module():
    """Scenes use validity checkers; validity needs only the Scene type: one way."""
    import subprocess
    import sys
    code = "import sys, planarmp.validity; print('planarmp.scenario.scene' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "False"


def test_the_ik_step_is_the_jacobians_pseudo_inverse_and_its_error():
    """The closed-form 2 x n pseudo-inverse agrees with numpy's SVD one, also where the
    Jacobian is singular (the arm stretched out along a line), and the Jacobian is forward
    kinematics' derivative (central differences)."""
    from planarmp.spaces import Arm
    from planarmp.spaces.arm import _pinv_2xn
    arm = Arm([1.0, 0.7, 0.5, 0.3], base=(0.2, -0.1))
    rng = np.random.default_rng(3)
    h = 1e-6
    for q in [*rng.uniform(-np.pi, np.pi, (50, 4)), np.zeros(4), np.array([0.0, np.pi, 0.0, 0.0])]:
        J = arm.jacobian(q)
        step = h * np.eye(4)
        numeric = (arm.end_effector(q + step) - arm.end_effector(q - step)).T / (2 * h)
        np.testing.assert_allclose(J, numeric, atol=1e-7)
        np.testing.assert_allclose(_pinv_2xn(J), np.linalg.pinv(J), atol=1e-9)
