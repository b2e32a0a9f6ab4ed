import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import cli, cli_process
from oracle import assert_path_valid

from planarmp.planners import Problem, Result
from planarmp.scenario.scene import load_scenario


@pytest.mark.parametrize("scenario", ["seed-arm", "seed-car"])
def test_plan_json_is_valid(tmp_path, scenario):
    out, fig = tmp_path / "r.json", tmp_path / "r.png"
    p = cli("plan", scenario, "--planner", "ompl:RRTConnect", "--json", str(out), "--plot", str(fig))
    assert p.returncode == 0, p.stderr
    data = json.loads(out.read_text())
    assert data["format"] == 1 and data["scenario"] == scenario and fig.stat().st_size > 1000
    r = data["results"][0]
    assert set(r) >= {"goal_index", "planner", "seed", "success", "time_s", "path_length", "states", "controls",
                      "durations", "stats"}
    sc = load_scenario(scenario)
    pb = Problem.from_scenario(sc)
    assert_path_valid(pb, Result(planner=r["planner"], success=r["success"], states=np.array(r["states"])))


@pytest.mark.parametrize("args,match", [
    (["plan", "seed-arm", "--planner", "nope"], "unknown planner 'nope'"),
    (["plan", "seed-arm", "--planner", "prm", "--param", "bogus=1"], "unknown parameter 'bogus'"),
    (["plan", "seed-arm", "--planner", "prm", "--param", "samples"], "KEY=VALUE"),
    (["plan", "missing.toml", "--planner", "prm"], "no such scenario file"),
    (["plan", "seed-arm"], "--planner"),
    (["plan", "seed-needle-1", "--planner", "prm"], "does not plan for the needle"),
])
def test_errors_one_line_status_2_no_output(tmp_path, args, match):
    out = tmp_path / "o.json"
    p = cli(*args, "--json", str(out))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0] and "Traceback" not in p.stderr
    assert not out.exists()


def test_malformed_file_error(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('format = 1\nname = "x"\n[workspace]\nbounds = [[0, 1], [0, 1]]\n[[obstacle]]\n'
                 'vertices = [[0.1, 0.1], [0.9, 0.9], [0.9, 0.1], [0.1, 0.9]]\n[robot]\ntype = "car"\n')
    p = cli("show", str(f), "--out", str(tmp_path / "x.png"))  # a bow-tie: its edges cross
    assert p.returncode == 2 and "self-intersecting" in p.stderr and str(f) in p.stderr
    assert not (tmp_path / "x.png").exists()


def test_listing_commands(tmp_path):
    p = cli("scenarios")
    assert p.returncode == 0 and "seed-arm" in p.stdout and "seed-needle-2" in p.stdout
    p = cli("planners")
    assert p.returncode == 0 and "samples (int, default 1000, in [1, 1e+06])" in p.stdout
    p = cli("show", "seed-car", "--out", str(tmp_path / "s.png"))
    assert p.returncode == 0 and (tmp_path / "s.png").exists()


def test_failed_plan_exits_nonzero(tmp_path):
    out = tmp_path / "f.json"
    p = cli("plan", "seed-arm", "--planner", "prm", "--param", "samples=5", "--param", "neighbors=2", "--param", "grow=false",
            "--json", str(out))
    assert p.returncode == 1
    r = json.loads(out.read_text())["results"][0]
    assert r["success"] is False and r["states"] == [] and r["reason"]


def test_outputs_get_the_users_umask_and_leave_no_temporary_files(tmp_path):
    """Outputs are written atomically yet get the user's umask (a bare mkstemp file is mode 0600)."""
    import os
    import stat
    out, fig = tmp_path / "r.json", tmp_path / "r.png"
    p = subprocess.run(["sh", "-c", f"umask 022 && {sys.executable} -m planarmp.cli plan seed-car --planner prm "
                                    f"--json {out} --plot {fig}"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    for f in (out, fig):
        assert stat.S_IMODE(os.stat(f).st_mode) == 0o644
    assert sorted(os.listdir(tmp_path)) == ["r.json", "r.png"]


def test_no_binding_noise_on_exit(tmp_path):
    """No nanobind "leaked ..." report on stderr after an OMPL run (BIT* leaves the most objects)."""
    out = tmp_path / "b.json"
    p = cli_process("plan", "seed-arm", "--planner", "ompl:BITstar", "--param", "max_time=0.1", "--json", str(out))
    assert p.returncode == 0 and p.stderr == "" and p.stdout.count("\n") == 1
    assert json.loads(out.read_text())["results"][0]["success"]


def test_every_output_is_checked_before_planning_and_written_all_or_none(tmp_path):
    """Bad output paths and formats: one line, status 2, nothing written (not even the outputs
    that were fine); a failed grid plan's JSON has a reason."""
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    good = tmp_path / "r.json"
    cases = [
        (("plan", "seed-arm", "--planner", "prm", "--json", str(good), "--plot", str(tmp_path / "x.xyz")), "plot format"),
        (("plan", "seed-arm", "--planner", "prm", "--json", str(good), "--animate", str(tmp_path / "a.xyz")),
         "animation format"),
        (("plan", "seed-arm", "--planner", "prm", "--json", str(tmp_path)), "json format"),
        (("plan", "seed-arm", "--planner", "prm", "--json", str(good), "--plot", str(blocker / "p.png")),
         "is a file, not a directory"),
        (("bench", "seed-arm", "--planners", "prm", "--out", str(blocker)), "is a file, not a directory"),
        (("grid", "bench", "--sizes", "10", "--out", str(blocker)), "is a file, not a directory"),
        (("plan", "seed-arm", "--planner", "prm", "--time-limit", "1e10"), "time limit"),
        (("plan", "seed-arm", "--planner", "prm", "--seed", "-1"), "seed must be"),
        (("plan", "seed-arm", "--planner", "prm", "--param", "samples=10000000000"), "must be in"),
    ]
    for args, match in cases:
        p = cli(*args)
        assert p.returncode == 2, (args, p.stderr)
        assert p.stderr.count("\n") == 1 and match in p.stderr and "Traceback" not in p.stderr, (args, p.stderr)
        assert not good.exists(), args
    assert sorted(x.name for x in tmp_path.iterdir()) == ["afile"]  # no temporary file left either
    maze = tmp_path / "walled.txt"
    maze.write_text("S.#..\n..#..\n..#.G\n")
    out = tmp_path / "g.json"
    p = cli("grid", "plan", "--map", str(maze), "--algorithm", "jps", "--connectivity", "8", "--json", str(out))
    assert p.returncode == 1
    d = json.loads(out.read_text())
    assert d["success"] is False and "not reachable" in d["reason"]


def test_grid_plan_with_jps_plus_returns_jps_path_and_reports_its_table_reads(tmp_path):
    maze = tmp_path / "m.txt"
    maze.write_text("S....#....\n.##..#.##.\n.#.......#\n.#..###...\n....#....G\n")
    got = {}
    for alg in ("jps", "jps+"):
        out = tmp_path / f"{alg}.json"
        p = cli("grid", "plan", "--map", str(maze), "--algorithm", alg, "--connectivity", "8", "--json", str(out))
        assert p.returncode == 0, p.stderr
        got[alg] = json.loads(out.read_text())
    a, b = got["jps"], got["jps+"]
    assert b["success"] and (b["cost"], b["path"], b["expansions"]) == (a["cost"], a["path"], a["expansions"])
    assert b["table_reads"] > 0 and "cells_scanned" in a and b["prep_s"] > 0
    p = cli("grid", "plan", "--map", str(maze), "--algorithm", "jps+", "--connectivity", "4")
    assert p.returncode == 2 and "jps+ searches 8-connected grids only" in p.stderr and "Traceback" not in p.stderr


def test_python_dash_m_planarmp_is_the_command():
    r = subprocess.run([sys.executable, "-m", "planarmp", "plan", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("usage: planarmp plan") and "--time-limit S" in r.stdout
