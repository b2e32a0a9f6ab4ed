"""Time limits held from outside: a planner whose solve cannot be interrupted (OMPL's C++) is
stopped `grace(limit)` after it started, in `planarmp.plan` and `planarmp plan` (a forked child),
and the caller gets a failed result saying so; the bench and the web app are tested in their
own modules (test_bench, test_web_hostile)."""
import importlib
import sys
import time

import pytest
from conftest import PLUGINS, cli

import planarmp
from planarmp.planners import bounded, registry


@pytest.fixture
def spin():
    """The test plugins, registered in this process for one test."""
    registry.get("ompl:RRTConnect")  # the registry loaded first (its built-in planners)
    before = set(registry._REGISTRY)
    sys.path.insert(0, str(PLUGINS))
    sys.modules.pop("crashy_planners", None)
    importlib.import_module("crashy_planners")
    sys.path.remove(str(PLUGINS))
    yield "test:spin"
    for k in set(registry._REGISTRY) - before:
        registry._REGISTRY.pop(k)


def test_grace_is_the_limit_plus_one_second_or_ten_percent():
    assert bounded.grace(2.0) == 3.0 and bounded.grace(30.0) == 33.0


def test_an_uninterruptible_planner_is_stopped_and_the_caller_goes_on(spin):
    assert not registry.get(spin).interruptible and registry.get("ompl:RRTConnect").interruptible is False
    assert registry.get("rrt-connect").interruptible
    t0 = time.perf_counter()
    res = planarmp.plan("seed-arm", planner=spin, time_limit=0.3)
    wall = time.perf_counter() - t0
    assert not res.success and res.stats["overrun"]
    assert res.reason == "test:spin did not return within its time limit of 0.3 s: stopped after 1.3 s"
    assert 1.3 <= wall < 1.3 + 5.0
    ok = planarmp.plan("seed-arm", planner="ompl:RRTConnect", seed=1, time_limit=10)  # this process goes on
    assert ok.success and ok.stats["collision_checks"] > 0  # counted in the child, reported here


def test_the_cli_reports_an_overrun_in_one_line_and_writes_its_result(spin, tmp_path):
    out = tmp_path / "r.json"
    r = cli("plan", "seed-arm", "--planner", spin, "--time-limit", "0.2", "--json", str(out))
    assert r.returncode == 1 and "did not return within its time limit of 0.2 s" in r.stdout + r.stderr
    import json
    d = json.loads(out.read_text())["results"][0]
    assert d["success"] is False and "did not return" in d["reason"]


def test_a_planner_error_in_the_child_reaches_the_caller(spin):
    from planarmp.planners.registry import register

    @register("test:raise-uninterruptible", ("arm",), interruptible=False)
    def _raise(problem, *, time_limit, seed):
        raise RuntimeError("boom from the child")
    with pytest.raises(RuntimeError, match="boom from the child"):
        planarmp.plan("seed-arm", planner="test:raise-uninterruptible", time_limit=1)
    registry._REGISTRY.pop("test:raise-uninterruptible")


def test_a_python_session_that_ran_ompl_exits_without_nanobinds_leak_report():
    """OMPL's solve runs in a child that exits without tearing its objects down, so the user's
    own interpreter has no OMPL objects left to report at its exit."""
    import subprocess
    import sys
    code = ("import planarmp\n"
            "r = planarmp.plan('seed-arm', planner='ompl:BITstar', seed=1, time_limit=5, max_time=0.1)\n"
            "print(r.success)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.strip() == "True", p.stderr
    assert "leak" not in p.stderr, p.stderr
