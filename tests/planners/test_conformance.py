"""The planner conformance suite, generated from the registry (as OMPL's PlannerTest runs every
planner): every registered planner, on every robot it declares, solves a small scene (its path
checked independently), gives the same path for the same seed where it claims to, refuses an
out-of-range parameter in one line, and returns within its time limit on an unsolvable scene.
A planner gets these tests by registering."""
import json
import os
import subprocess
import sys
import time
from collections import defaultdict

import numpy as np
import pytest
from oracle import assert_path_valid

from planarmp.errors import PlannerError
from planarmp.jit.compiled import warm_up
from planarmp.planners import Problem, planners, run
from planarmp.planners.pipeline import kernel_units
from planarmp.scenario.scene import parse_scenario

HEAD = 'format = 1\nname = "conformance"\n'
ROBOTS = {
    "arm": """[robot]
type = "arm"
base = [5, 5]
link_lengths = [1.5, 1.5, 1.0]
""",
    "car": """[robot]
type = "car"
length = 1.0
width = 0.5
""",
    "dubins": """[robot]
type = "car"
length = 1.0
width = 0.5
steering = "dubins"
turning_radius = 1.0
""",
    "reeds-shepp": """[robot]
type = "car"
length = 1.0
width = 0.5
steering = "reeds-shepp"
turning_radius = 1.0
pose_point = -0.3
""",
    "needle": """[robot]
type = "needle"
length = 0.6
width = 0.4
wheel_radius = 1.0
speed = 1.0
turn_rates_deg = [-40, 0, 40]
""",
}
KIND = {"arm": "arm", "car": "car", "dubins": "carlike", "reeds-shepp": "carlike", "needle": "needle"}
SOLVABLE = {
    "arm": "[[obstacle]]\nvertices = [[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]\n"
           "[start]\njoints_deg = [0, 20, 20]\n[[goal]]\njoints_deg = [120, -30, -30]\n",
    "car": "[[obstacle]]\nvertices = [[4.5, 3], [5.5, 3], [5.5, 7], [4.5, 7]]\n"
           "[start]\npose = [2, 5, 0]\n[[goal]]\npose = [8, 5, 90]\n",
    "needle": "[[obstacle]]\nvertices = [[5, 1], [6, 1], [6, 2.5], [5, 2.5]]\n"
              "[start]\npose = [1, 5, 0]\n[[goal]]\nposition = [7, 6]\ntolerance = 0.8\n",
}
SOLVABLE["dubins"] = SOLVABLE["reeds-shepp"] = SOLVABLE["car"]
WALL = ("[[obstacle]]\nvertices = [[6, 3], [9.5, 3], [9.5, 3.5], [6, 3.5]]\n[[obstacle]]\n"
        "vertices = [[6, 7], [9.5, 7], [9.5, 7.5], [6, 7.5]]\n[[obstacle]]\nvertices = [[6, 3.5], [6.5, 3.5], "
        "[6.5, 7], [6, 7]]\n[[obstacle]]\nvertices = [[9, 3.5], [9.5, 3.5], [9.5, 7], [9, 7]]\n")
UNSOLVABLE = {  # the goal walled in (the arm: its first link cannot turn past either block)
    "arm": "[[obstacle]]\nvertices = [[4, 5.6], [6, 5.6], [6, 9], [4, 9]]\n[[obstacle]]\n"
           "vertices = [[4, 1], [6, 1], [6, 4.4], [4, 4.4]]\n"
           "[start]\njoints_deg = [0, 0, 0]\n[[goal]]\njoints_deg = [180, 0, 0]\n",
    "car": WALL + "[start]\npose = [2, 5, 0]\n[[goal]]\npose = [7.75, 5.25, 0]\n",
    "needle": WALL + "[start]\npose = [1, 5, 0]\n[[goal]]\nposition = [7.75, 5.25]\ntolerance = 0.3\n",
}
UNSOLVABLE["dubins"] = UNSOLVABLE["reeds-shepp"] = UNSOLVABLE["car"]


def _scenario(robot: str, body: str):
    return parse_scenario(HEAD + "[workspace]\nbounds = [[0, 10], [0, 10]]\n" + ROBOTS[robot] + body, "conformance.toml")


def _cases():
    out = []
    for name, spec in planners().items():
        if name.startswith("test:"):
            continue
        for robot, kind in KIND.items():
            if kind in spec.robots and not (kind == "carlike" and robot in spec.refuses):
                out.append(pytest.param(name, robot, id=f"{name}-{robot}"))
    return out


CASES = _cases()


def test_the_suite_covers_every_planner():
    names = {p.values[0] for p in CASES}
    assert names == {n for n in planners() if not n.startswith("test:")}


@pytest.mark.parametrize("planner,robot", CASES)
def test_solves_a_small_scene_with_a_valid_path(planner, robot):
    pb = Problem.from_scenario(_scenario(robot, SOLVABLE[robot]))
    res = run(pb, planner, seed=3, time_limit=20)
    assert_path_valid(pb, res)


@pytest.mark.parametrize("planner,robot", [c for c in CASES if planners()[c.values[0]].deterministic])
def test_the_same_seed_gives_the_same_path(planner, robot):
    sc = _scenario(robot, SOLVABLE[robot])
    a = run(Problem.from_scenario(sc), planner, seed=5, time_limit=20)
    b = run(Problem.from_scenario(sc), planner, seed=5, time_limit=20)
    assert a.success and np.array_equal(a.states, b.states)


@pytest.mark.parametrize("planner", sorted({c.values[0] for c in CASES}))
def test_an_out_of_range_parameter_is_one_line(planner):
    spec = planners()[planner]
    robot = next(r for n, r in (c.values for c in CASES) if n == planner)
    pb = Problem.from_scenario(_scenario(robot, SOLVABLE[robot]))
    ranged = [p for p in spec.all_params if p.type in (int, float) and (p.hi is not None or p.lo is not None)]
    chosen = [p for p in spec.all_params if p.choices]
    assert ranged or chosen, f"{planner} declares no bounded parameter"
    for p in ranged:
        bad = p.hi * 10 + 1 if p.hi is not None else p.lo - 1
        with pytest.raises(PlannerError) as ei:
            run(pb, planner, seed=0, time_limit=1, params={p.name: p.type(bad)})
        assert "\n" not in str(ei.value) and p.name in str(ei.value)
    for p in chosen:
        with pytest.raises(PlannerError, match="must be one of"):
            run(pb, planner, seed=0, time_limit=1, params={p.name: "no-such-choice"})


@pytest.mark.parametrize("planner,robot", CASES)
def test_returns_within_its_time_limit_on_an_unsolvable_scene(planner, robot):
    pb = Problem.from_scenario(_scenario(robot, UNSOLVABLE[robot]))
    warm_up(kernel_units(planners()[planner], pb.robot))  # a first compile is not the planner's time
    limit = 0.5
    t0, c0 = time.perf_counter(), time.thread_time()
    res = run(pb, planner, seed=0, time_limit=limit)
    assert not res.success and res.reason
    # the work this thread did (planning, then reading the graph, verifying): within the limit
    # plus 1 s.  CPU time, not wall time: on a loaded machine (the parallel suite's other worker
    # and its subprocesses on 2 cores) wall time measures the scheduler; a planner that ignores
    # its limit spins and shows here all the same.  The wall bound only catches a hang.
    assert time.thread_time() - c0 <= limit + 1.0, res.reason
    assert time.perf_counter() - t0 <= limit + 10.0, res.reason


def _timed_section_cases() -> dict[str, list]:
    """By robot: every hand-written planner on each robot it serves; OMPL's planners, which share
    their adapters' code, each on the first robot it serves, and the adapters' own paths
    (ompl:RRTConnect, ompl:PRM, ompl-control:RRT) on each."""
    by_robot, seen = defaultdict(list), set()
    for p in CASES:
        name, robot = p.values
        if name.startswith("ompl") and name in seen and name not in ("ompl:RRTConnect", "ompl:PRM", "ompl-control:RRT"):
            continue
        seen.add(name)
        spec = planners()[name]
        params = {"max_time": 0.05} if spec.param("max_time") is not None else {}
        toml = HEAD + "[workspace]\nbounds = [[0, 10], [0, 10]]\n" + ROBOTS[robot] + SOLVABLE[robot]
        by_robot[robot].append([name, robot, toml, params])
    return by_robot


TIMED_SECTION_CASES = _timed_section_cases()


@pytest.mark.parametrize("robot", sorted(TIMED_SECTION_CASES))
def test_a_timed_solve_loads_no_kernel_and_imports_no_module(robot):
    """Timing fairness: each planner's declared warm-up units (`register(kernels=...)`) load every
    compiled kernel its solve calls and import every module it needs, so that no one-time work
    (a kernel load or compile, scipy's or OMPL's first import: 10 ms to 0.5 s) falls inside a
    timer.  Each case runs in a forked child of a process that has done neither
    (`timed_section_probe.py`), as `planarmp plan` runs it."""
    cases = TIMED_SECTION_CASES[robot]
    p = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "timed_section_probe.py")],
                       input=json.dumps(cases), capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    results = [json.loads(line) for line in p.stdout.splitlines()]
    assert [r["planner"] for r in results] == [c[0] for c in cases]
    bad = [r for r in results if "error" in r or r["kernels"] or r["modules"]]
    assert not bad, bad


def _shipped_for(planner: str) -> list[str]:
    """The shipped scenarios whose robot `planner` plans for (not refused)."""
    from planarmp.planners.registry import check_robot
    from planarmp.scenario.scene import load_scenario, shipped_scenarios
    out = []
    for name in shipped_scenarios():
        try:
            check_robot(planners()[planner], load_scenario(name).robot)
        except PlannerError:
            continue
        out.append(name)
    return out


@pytest.mark.parametrize("planner", sorted({c.values[0] for c in CASES}))
def test_returns_on_every_shipped_scenario_of_its_robot_within_its_limit(planner):
    """Under a short limit, every planner returns on every shipped scene it plans for, never
    stopped from outside (`planners.bounded`: what caught OMPL's AORRTC looping forever on the
    Reeds-Shepp car), within the limit's grace plus time to verify and draw."""
    from planarmp.planners.bounded import grace
    from planarmp.scenario.scene import load_scenario
    limit = 0.1
    names = _shipped_for(planner)
    assert names
    for name in names:
        sc = load_scenario(name)
        pb = Problem.from_scenario(sc, 0)
        warm_up(kernel_units(planners()[planner], pb.robot))
        t0 = time.perf_counter()
        res = run(pb, planner, seed=0, time_limit=limit, scenario_params=sc.planner_params)
        wall = time.perf_counter() - t0
        assert not res.stats.get("overrun"), (name, res.reason)
        assert res.success or res.reason, name
        assert wall <= grace(limit) + 5.0, (name, wall)
