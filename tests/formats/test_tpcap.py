"""TPCAP parking cases in: the importer's car, frame, cleaning, errors; and a case it writes plans."""
import math

import numpy as np
import pytest
from conftest import cli
from oracle import assert_path_valid, shapely_state_valid

from planarmp.errors import ScenarioError
from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario, parse_scenario
from planarmp.scenario.tpcap import read_case, to_toml

# a small parallel-parking case written in TPCAP's format: two parked cars, a kerb with a bay
# (non-convex, its first vertex repeated at the end and one vertex twice), rear-axle poses
OBSTACLES = [
    [(-2, -3), (2.5, -3), (2.5, -1.1), (-2, -1.1)],
    [(10.5, -3), (15, -3), (15, -1.1), (10.5, -1.1)],
    [(-8, -4.5), (22, -4.5), (22, -3.2), (13, -3.2), (13, -3.6), (13, -3.6), (2, -3.6), (2, -3.2), (-8, -3.2),
     (-8, -4.5)],
]
START = (3.0, 4.0, 0.0)
GOAL = (4.5, -2.1, 0.0)


def case_csv(dx=0.0, dy=0.0, obstacles=OBSTACLES, start=START, goal=GOAL):
    vals = [start[0] + dx, start[1] + dy, start[2], goal[0] + dx, goal[1] + dy, goal[2], len(obstacles)]
    vals += [len(P) for P in obstacles]
    vals += [c for P in obstacles for x, y in P for c in (x + dx, y + dy)]
    return ",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in vals) + "\n"


def test_the_case_becomes_tpcaps_car_in_tpcaps_workspace():
    case, report = read_case(case_csv(), "Case0.csv")
    sc = parse_scenario(to_toml(case, "Case0", "Case0.csv"), "Case0.toml")
    r = sc.robot
    assert (r.kind, r.steering) == ("carlike", "reeds-shepp")
    assert r.length == pytest.approx(4.689) and r.width == pytest.approx(1.942)
    assert r.pose_point == pytest.approx(-1.4155) and r.turning_radius == pytest.approx(2.8 / math.tan(0.75))
    assert sc.scene.bounds == ((-5.0, 12.5), (-10.1, 12.0))  # the poses' box grown by 8
    assert np.allclose(sc.start, START) and np.allclose(sc.goals[0].state, GOAL)
    # the rear overhang: the body ends 0.929 behind the rear axle
    assert np.isclose(r.body(sc.start[None])[0][:, 0].min(), START[0] - 0.929)
    assert len(sc.scene.outlines) == 3 and len(sc.scene.obstacles) > 3  # the kerb is split
    assert report == "3 obstacles; dropped 2 repeated vertices"


def test_a_far_away_case_moves_to_a_local_frame_without_losing_precision():
    near, _ = read_case(case_csv(), "near.csv")
    far, report = read_case(case_csv(5e9 + 0.123456789, -7e9), "far.csv")
    assert "moved to a local frame" in report and far["offset"] is not None
    assert far["start"] == [0.0, 0.0, 0.0]
    for P, Q in zip(near["obstacles"], far["obstacles"]):
        assert np.allclose(P - np.array(START[:2]), Q, atol=1e-6)
    text = to_toml(far, "far", "far.csv")
    assert "local frame" in text and parse_scenario(text, "far.toml").robot.pose_point == pytest.approx(-1.4155)


@pytest.mark.parametrize("text,match", [
    ("1,2,3\n", "too short"),
    (",".join(case_csv().strip().split(",")[:-2]) + "\n", "the row has"),
    (case_csv().replace("4.0,", "nan,", 1), "not finite"),
    (case_csv().replace("4.0,", "x,", 1), "not a number"),
    ("1,2,3,4,5,6,1.5,3,0,0,1,0,0,1\n", "obstacle count"),
    ("1,2,3,4,5,6,1,2,0,0,1,0\n", "vertex count must be an integer >= 3"),
])
def test_bad_case_files_are_one_line_errors(tmp_path, text, match):
    f = tmp_path / "Case9.csv"
    f.write_text(text)
    with pytest.raises(ScenarioError, match=match):
        read_case(text, str(f))
    out = tmp_path / "o.toml"
    p = cli("import", "tpcap", f, "-o", out)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and match in p.stderr and str(f) in p.stderr
    assert not out.exists()


def test_import_command_writes_a_scenario_that_plans(tmp_path):
    f = tmp_path / "Case0.csv"
    f.write_text(case_csv())
    out = tmp_path / "case0.toml"
    p = cli("import", "tpcap", f, "-o", out)
    assert p.returncode == 0, p.stderr
    assert p.stderr.strip() == f"planarmp: {f}: 3 obstacles; dropped 2 repeated vertices; wrote {out}"
    sc = load_scenario(str(out))
    pb = Problem.from_scenario(sc)
    res = run(pb, "hybrid-astar", seed=0, time_limit=30)
    assert_path_valid(pb, res)
    assert shapely_state_valid(sc.robot, sc.scene, np.asarray(res.dense_states)).all()
    p = cli("import", "tpcap", f)
    assert p.returncode == 0 and p.stdout.startswith("format = 1") and 'name = "Case0"' in p.stdout
