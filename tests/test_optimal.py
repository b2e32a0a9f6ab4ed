"""Better paths for more time: the hand anytime planner and OMPL's optimisers record their best
cost over time, the costs never rise and end on the returned path's, the cost approaches a known
optimum, and `planarmp bench --progress` writes it where Planner Arena reads it."""
import math
import sqlite3

import numpy as np
import pytest
from conftest import assert_path_valid, cli

from planarmp.planners import Problem, run
from planarmp.scene import load_scenario, parse_scenario

EMPTY_CAR = """format = 1
name = "empty"
[workspace]
bounds = [[0, 10], [0, 10]]
[robot]
type = "car"
length = 1.0
width = 0.5
[start]
pose = [1, 1, 0]
[[goal]]
pose = [9, 8, 60]
"""


def _check_progress(pb, res):
    p = res.stats["progress"]
    assert p, "no progress recorded"
    t, c = np.array(p).T
    assert (np.diff(t) >= 0).all() and (np.diff(c) <= 1e-12).all(), p  # cost never rises
    assert c[-1] == pytest.approx(res.path_length, rel=1e-9)
    assert_path_valid(pb, res)


@pytest.mark.parametrize("name,planner", [("seed-needle-1", "sst"), ("seed-arm", "anytime-rrt-connect"),
                                          ("seed-car", "anytime-rrt-connect"),
                                          ("car-slot", "anytime-rrt-connect"), ("seed-car", "ompl:RRTstar"),
                                          ("seed-arm", "ompl:BITstar"), ("three-point-turn", "ompl:RRTstar")])
def test_the_best_cost_never_rises_and_ends_on_the_returned_path(name, planner):
    sc = load_scenario(name)
    pb = Problem.from_scenario(sc)
    # sst by a count of iterations (the same run on any machine), the others for 0.4 s after their first path
    params, seed = ({"max_iters": 12000, "max_time": 60}, 4) if planner == "sst" else ({"max_time": 0.4}, 3)
    res = run(pb, planner, seed=seed, time_limit=60 if planner == "sst" else 10, params=params,
              scenario_params=sc.planner_params)
    _check_progress(pb, res)
    if planner == "anytime-rrt-connect":
        first = res.stats["progress"][0][1]
        assert res.path_length <= first and res.stats["searches"] >= 2
    if planner == "sst":  # sparse: far fewer nodes kept than iterations made, and it improves on its first path
        assert res.stats["nodes"] < res.stats["iterations"] / 2 and len(res.stats["progress"]) >= 2


def test_in_an_empty_workspace_the_cost_reaches_the_straight_line():
    sc = parse_scenario(EMPTY_CAR, "empty")
    pb = Problem.from_scenario(sc)
    optimum = float(sc.robot.distance(sc.start, sc.goals[0].state))
    res = run(pb, "anytime-rrt-connect", seed=0, time_limit=5, params={"max_time": 0.3})
    _check_progress(pb, res)
    assert optimum <= res.path_length <= 1.001 * optimum


def test_a_fixed_number_of_searches_is_deterministic():
    sc = load_scenario("seed-car")
    a, b = (run(Problem.from_scenario(sc), "anytime-rrt-connect", seed=5, time_limit=60,
                params={"searches": 4, "max_time": 60}) for _ in range(2))
    assert a.stats["searches"] == b.stats["searches"] == 4
    np.testing.assert_array_equal(a.states, b.states)


def test_bench_progress_reaches_the_log_the_database_and_the_summary(tmp_path):
    out = tmp_path / "b"
    r = cli("bench", "seed-car", "--planners", "anytime-rrt-connect,rrt-connect", "--runs", "2", "--time-limit", "1",
            "--param", "anytime-rrt-connect.max_time=0.3", "--progress", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    con = sqlite3.connect(out / "results.db")
    rows = con.execute("select p.name, r.seed, g.time, g.best_cost from progress g join runs r on g.runid = r.id "
                       "join plannerConfigs p on r.plannerid = p.id order by p.name, r.seed, g.time").fetchall()
    assert len(rows) == 2 * 2 * 100
    kinds = {k for (k,) in con.execute("select distinct typeof(time) from progress")}
    assert kinds == {"real"}, kinds  # Planner Arena plots numbers, not text
    for name in {x[0] for x in rows}:
        for seed in (0, 1):
            costs = [c for n, s, _, c in rows if n == name and s == seed and c is not None]
            assert costs and all(b <= a + 1e-12 for a, b in zip(costs, costs[1:])), (name, seed)
    summary = (out / "summary.md").read_text()
    assert "Best cost over time" in summary and "cost at 0.1 s" in summary and "time to 1.05x best" in summary
    assert (out / "plots" / "progress-seed-car-goal0.png").exists()
    assert math.isfinite(rows[-1][3])
