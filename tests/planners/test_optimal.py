"""Better paths for more time: the hand AORRTC and OMPL's optimisers record their best
cost over time, the costs never rise and end on the returned path's, the cost approaches a known
optimum, and `planarmp bench --progress` writes it where Planner Arena reads it."""
import math
import sqlite3

import numpy as np
import pytest
from conftest import cli
from oracle import assert_path_valid

from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario, parse_scenario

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


@pytest.mark.parametrize("name,planner", [("seed-needle-1", "sst"), ("seed-arm", "aorrtc"),
                                          ("seed-car", "aorrtc"),
                                          ("car-slot", "aorrtc"), ("seed-car", "ompl:RRTstar"),
                                          ("seed-arm", "ompl:BITstar"), ("three-point-turn", "ompl:RRTstar"),
                                          ("parking-parallel", "aorrtc"), ("dubins-slalom", "aorrtc")])
def test_the_best_cost_never_rises_and_ends_on_the_returned_path(name, planner):
    sc = load_scenario(name)
    pb = Problem.from_scenario(sc)
    # sst by a count of iterations (the same run on any machine), the others for 0.4 s after their first path
    params, seed = ({"max_iters": 12000, "max_time": 60}, 4) if planner == "sst" else ({"max_time": 0.4}, 3)
    res = run(pb, planner, seed=seed, time_limit=60 if planner == "sst" else 10, params=params,
              scenario_params=sc.planner_params)
    _check_progress(pb, res)
    if planner == "aorrtc":
        first = res.stats["progress"][0][1]
        assert res.path_length <= first and res.stats["searches"] >= 2
    if planner == "sst":  # sparse: far fewer nodes kept than iterations made, and it improves on its first path
        assert res.stats["nodes"] < res.stats["iterations"] / 2 and len(res.stats["progress"]) >= 2


def test_in_an_empty_workspace_the_cost_reaches_the_straight_line():
    sc = parse_scenario(EMPTY_CAR, "empty")
    pb = Problem.from_scenario(sc)
    optimum = float(sc.robot.distance(sc.start, sc.goals[0].state))
    res = run(pb, "aorrtc", seed=0, time_limit=5, params={"max_time": 0.3})
    _check_progress(pb, res)
    assert optimum <= res.path_length <= 1.001 * optimum


SQUARE_CAR = EMPTY_CAR.replace('[start]', '''[[obstacle]]
vertices = [[4, 4], [6, 4], [6, 6], [4, 6]]
[start]''').replace("pose = [1, 1, 0]", "pose = [2, 5, 0]").replace("pose = [9, 8, 60]", "pose = [8, 5, 0]")


def test_around_a_square_the_cost_approaches_the_shortest_way_round():
    """A 1 x 0.5 car from (2, 5) to (8, 5), heading 0 at both ends, past a 2 x 2 square centred on
    the line.  Its centre keeps 0.25 (half its width) from the square whatever its heading, so
    over the square's 2 m it runs 1.25 beside the line: no path is shorter than
    2 + 2 hypot(2, 1.25).  Keeping its heading, it clears the square grown by the rectangle, a
    path of 3 + 2 hypot(1.5, 1.25): the optimum lies between, and AORRTC gets within 3% of the
    upper one."""
    sc = parse_scenario(SQUARE_CAR, "square")
    pb = Problem.from_scenario(sc)
    res = run(pb, "aorrtc", seed=2, time_limit=30, params={"max_time": 2.0})
    _check_progress(pb, res)
    lower, upper = 2 + 2 * math.hypot(2.0, 1.25), 3 + 2 * math.hypot(1.5, 1.25)
    assert lower <= res.path_length <= 1.03 * upper, (res.path_length, lower, upper, res.stats["progress"])


def test_every_search_after_the_first_only_finds_cheaper_paths():
    """The cost-augmented searches succeed only below the best cost, so the number of
    improvements is the number of successful searches after the first (shortcutting a cheaper
    path never makes it dearer)."""
    sc = load_scenario("seed-arm")
    res = run(Problem.from_scenario(sc), "aorrtc", seed=7, time_limit=60, params={"searches": 6, "max_time": 60})
    c = [cost for _, cost in res.stats["progress"]]
    assert len(c) >= 3 and all(b < a for a, b in zip(c, c[1:])), c


def test_the_informed_box_holds_the_informed_set():
    """Every state of the informed set (found by rejection over the whole space) lies in the box
    the sampler draws from, for the arm's wrapped joints, the car's heading and a car-like car's
    curves (Reeds-Shepp and forward-only Dubins, start -> state -> goal), whose box is set by
    the curve length's lower bounds (straight distance, R times the heading change)."""
    from planarmp.planners.curve_aorrtc import _lower_bounds
    from planarmp.planners.informed import informed_box, informed_sampler
    rng = np.random.default_rng(0)
    for name in ("seed-arm", "seed-car", "parking-parallel", "dubins-slalom"):
        sc = load_scenario(name)
        r, a, b = sc.robot, sc.start, sc.goals[0].state
        curves = r.kind == "carlike"
        w = np.array([1.0, 1.0, r.turning_radius]) if curves else None
        lower = (lambda A, B: _lower_bounds(A, B, r.turning_radius)) if curves else None
        d = float(r.distance(a[None], b[None])[0])
        for cost in (1.05 * d, 1.5 * d, 3 * d):
            lo, hi = informed_box(r, a, b, cost, sc.scene.bounds, w)
            X = r.sample(rng, 200000, sc.scene.bounds)
            X = X[r.distance(a[None], X) + r.distance(X, b[None]) < cost]
            if len(X) == 0 and curves:  # the set may be thinner than 200,000 uniform draws hit
                continue
            assert len(X) > 0
            for j in range(r.dim):
                x = X[:, j]
                if r.angular[j]:  # x within the box modulo a turn
                    inside = np.zeros(len(x), bool)
                    for k in (-1, 0, 1):
                        inside |= (x + 2 * np.pi * k >= lo[j] - 1e-9) & (x + 2 * np.pi * k <= hi[j] + 1e-9)
                else:
                    inside = (x >= lo[j] - 1e-9) & (x <= hi[j] + 1e-9)
                assert inside.all(), (name, cost, j)
            S = informed_sampler(r, a, b, cost, sc.scene.bounds, w, lower)(rng, 500)
            assert (r.distance(a[None], S) + r.distance(S, b[None]) < cost).all()


@pytest.mark.parametrize("name", ["seed-car", "parking-parallel"])
def test_a_fixed_number_of_searches_is_deterministic(name):
    sc = load_scenario(name)
    a, b = (run(Problem.from_scenario(sc), "aorrtc", seed=5, time_limit=60,
                params={"searches": 4, "max_time": 60}) for _ in range(2))
    assert a.stats["searches"] == b.stats["searches"] == 4
    np.testing.assert_array_equal(a.states, b.states)


def test_a_car_like_car_gets_a_shorter_path_than_hybrid_astar_gives_it():
    """The car-like AORRTC starts from hybrid-astar's path; its searches, below that path's
    length, find a shorter one, every curve certified (checked densely along the curves)."""
    sc = load_scenario("parking-parallel")
    pb = Problem.from_scenario(sc)
    first = run(pb, "hybrid-astar", seed=1, time_limit=30, scenario_params=sc.planner_params)
    res = run(pb, "aorrtc", seed=1, time_limit=60, params={"searches": 8, "max_time": 60})
    _check_progress(pb, res)
    assert res.stats["progress"][0][1] == pytest.approx(first.path_length, rel=1e-9)
    assert res.path_length < 0.97 * first.path_length, res.stats["progress"]


def test_bench_progress_reaches_the_log_the_database_and_the_summary(tmp_path):
    out = tmp_path / "b"
    r = cli("bench", "seed-car", "--planners", "aorrtc,rrt-connect", "--runs", "2", "--time-limit", "1",
            "--param", "aorrtc.max_time=0.3", "--progress", "--quiet", "--out", out)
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


def _shapely_clearance(robot, scene, Q):
    """The car's clearance at states Q from shapely alone: the body polygon's distance to every
    obstacle outline and to the walls (a body inside the box is nearest the walls at a vertex)."""
    import shapely
    closed = scene.closed or (True,) * len(scene.outlines)
    obstacles = [shapely.Polygon(P) if c else shapely.LineString(P) for P, c in zip(scene.outlines, closed)]
    (x0, x1), (y0, y1) = scene.bounds
    out = []
    for P in robot.body(np.atleast_2d(Q)):
        body = shapely.Polygon(P)
        walls = np.min([P[:, 0] - x0, x1 - P[:, 0], P[:, 1] - y0, y1 - P[:, 1]])
        out.append(min([walls] + [body.distance(o) for o in obstacles]))
    return np.array(out)


def _objective_by_shapely(sc, name, Q, pieces=40):
    """J of path Q recomputed with shapely's clearance, each motion cut into `pieces`."""
    from planarmp.planners.objectives import Objective
    obj = Objective.of(Problem.from_scenario(sc), name)
    total = 0.0
    for a, b in zip(Q[:-1], Q[1:]):
        S = sc.robot.interpolate(a, b, np.linspace(0, 1, pieces + 1))
        r = obj.w_len + obj.w_clear / (np.maximum(_shapely_clearance(sc.robot, sc.scene, S), 0) + obj.offset)
        total += float(sc.robot.distance(a[None], b[None])[0]) * 0.5 * (r[:-1] + r[1:]).mean()
    return total


@pytest.mark.parametrize("planner", ["aorrtc", "ompl:RRTstar"])
def test_a_clearance_objective_buys_clearance_with_length(planner):
    """On seed-car, the path optimised for clearance costs less under the clearance objective than
    the path optimised for length, and is longer; each result's `cost` is its path's objective,
    as shapely's clearance recomputes it (within 2%), and its progress ends on it."""
    sc = load_scenario("seed-car")
    runs = {}
    for name in ("length", "clearance"):
        pb = Problem.from_scenario(sc)
        params = {"objective": name, "max_time": 0.8}
        if planner == "aorrtc":
            params.update(searches=12, max_time=60)
        res = run(pb, planner, seed=1, time_limit=60, params=params, scenario_params=sc.planner_params)
        assert_path_valid(pb, res)
        assert res.stats["objective"] == name and res.stats["progress"][-1][1] == pytest.approx(res.stats["cost"])
        runs[name] = res
    length, clear = runs["length"], runs["clearance"]
    assert clear.path_length > length.path_length
    assert _objective_by_shapely(sc, "clearance", clear.states) < _objective_by_shapely(sc, "clearance", length.states)
    assert clear.stats["cost"] == pytest.approx(_objective_by_shapely(sc, "clearance", clear.states), rel=0.02)
    assert length.stats["cost"] == pytest.approx(length.path_length, rel=1e-9)


def test_length_plus_clearance_lies_between_and_weighs_as_told():
    """length+clearance: a heavier clearance weight gives a path no shorter and no closer to the
    obstacles (by the clearance objective) than a light one, with the same searches."""
    sc = load_scenario("seed-car")
    out = []
    for w in (0.05, 2.0):
        res = run(Problem.from_scenario(sc), "aorrtc", seed=3, time_limit=60,
                  params={"objective": "length+clearance", "clearance_weight": w, "searches": 10, "max_time": 60})
        out.append(res)
    light, heavy = out
    assert heavy.path_length >= light.path_length
    assert _objective_by_shapely(sc, "clearance", heavy.states) <= _objective_by_shapely(sc, "clearance", light.states)


def test_an_objective_the_robot_cannot_have_is_one_clear_error():
    r = cli("plan", "three-point-turn", "--planner", "ompl:RRTstar", "--param", "objective=clearance")
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "objective 'clearance'" in r.stderr and "Traceback" not in r.stderr
    r = cli("plan", "seed-car", "--planner", "aorrtc", "--param", "objective=shortest")
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and "objective" in r.stderr, r.stderr
