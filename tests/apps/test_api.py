"""planarmp.plan: one call from Python, for every way of naming a scenario."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from oracle import assert_path_valid  # noqa: E402

import planarmp  # noqa: E402
from planarmp.errors import PlannerError  # noqa: E402
from planarmp.planners import Problem  # noqa: E402
from planarmp.scenario.scene import load_scenario, resolve_scenario  # noqa: E402


def test_plan_by_name_path_text_and_scenario(tmp_path):
    src, text = resolve_scenario("seed-car")
    path = tmp_path / "car.toml"
    path.write_text(text)
    sc = load_scenario("seed-car")
    results = [planarmp.plan(ref, "rrt-connect", seed=3) for ref in ("seed-car", str(path), text, sc)]
    for r in results:
        assert_path_valid(Problem.from_scenario(sc), r)
    assert all(np.array_equal(r.states, results[0].states) for r in results)  # same seed, same problem


def test_scenario_tables_apply_and_params_override():
    r = planarmp.plan("seed-arm", "prm", seed=1)
    assert r.success and r.stats["params"]["samples"] == 1000  # the scenario's [planner.prm]
    r2 = planarmp.plan("seed-arm", "prm", seed=1, samples=400, grow=True)
    assert r2.stats["params"]["samples"] == 400


def test_result_plots_and_animates(tmp_path):
    r = planarmp.plan("seed-car", "rrt-connect", seed=0)
    ax = r.plot()
    assert len(ax.patches) > 0 and "rrt-connect" in ax.get_title()
    out = r.animate(str(tmp_path / "car.gif"))
    assert out.endswith("car.gif") and (tmp_path / "car.gif").stat().st_size > 1000


def test_bad_goal_and_planner_are_clear_errors():
    with pytest.raises(PlannerError, match="goal 5 out of range"):
        planarmp.plan("seed-car", "prm", goal=5)
    with pytest.raises(PlannerError, match="unknown planner"):
        planarmp.plan("seed-car", "astar")


def test_an_ompl_run_is_reproducible_from_its_seed_in_one_process_and_across_processes():
    """OMPL's RNG is process-global; planarmp reseeds it before every run, so the same query
    again in one process, and in a fresh process, gives the same path, and another seed another."""
    import json
    import subprocess
    import sys
    code = ("import json, planarmp\n"
            "a = planarmp.plan('seed-arm', 'ompl:RRTConnect', seed=5)\n"
            "c = planarmp.plan('seed-arm', 'ompl:RRTConnect', seed=6)\n"
            "b = planarmp.plan('seed-arm', 'ompl:RRTConnect', seed=5)\n"
            "print(json.dumps([a.stats['reproducible_seed'], b.stats['reproducible_seed'],"
            " a.states.tolist(), b.states.tolist(), c.states.tolist()]))\n")
    runs = [json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                      check=True).stdout.splitlines()[-1]) for _ in range(2)]
    (ra, rb, pa, pb, pc), (_, _, pa2, _, _) = runs
    assert ra and rb
    assert pa == pb == pa2  # the same seed: the same path, in one process and in a fresh one
    assert pa != pc  # another seed draws another stream
