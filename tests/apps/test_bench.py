"""planarmp bench: isolation (crash, kill, hang), resume, OMPL log -> SQLite, Dask LocalCluster."""
from __future__ import annotations

import csv
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
from conftest import cli, plugin_env


def bench(args, env=None, check=True, **kw):
    """`planarmp bench ARGS`: in this process, or (with `env`: plugins on PYTHONPATH, which a
    process reads once) in a real one."""
    if env is None and not kw:
        p = cli("bench", *args)
    else:
        p = subprocess.run([sys.executable, "-m", "planarmp.cli", "bench", *args], capture_output=True, text=True,
                           env=env, **kw)
    if check:
        assert p.returncode == 0, p.stderr[-2000:]
    return p


def db_counts(path):
    con = sqlite3.connect(path)
    rows = con.execute("select p.name, count(*), sum(r.solved) from runs r join plannerConfigs p "
                       "on r.plannerid = p.id group by p.name").fetchall()
    con.close()
    return {n: (c, s) for n, c, s in rows}


def keys(path):
    out = []
    with open(path) as f:
        for line in f:
            try:
                out.append(json.loads(line)["key"])
            except json.JSONDecodeError:
                pass
    return out


def test_sweep_writes_db_csv_plots_and_summary(tmp_path):
    out = tmp_path / "b"
    p = bench(["seed-arm", "--planners", "prm,rrt-connect,ompl:RRTConnect", "--runs", "2", "--jobs", "2",
               "--time-limit", "20", "--out", str(out)])
    assert "| seed-arm#0 | prm | 2 | 100% |" in p.stdout
    assert db_counts(out / "results.db") == {"prm": (2, 2), "rrt-connect": (2, 2), "ompl:RRTConnect": (2, 2)}
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 and all(r["success"] == "True" for r in rows)
    assert {r["seed"] for r in rows} == {"0", "1"}
    assert (out / "plots" / "seed-arm-goal0.png").stat().st_size > 1000
    assert (out / "summary.md").read_text().count("| seed-arm#0 |") == 3
    # OMPL's own parser accepted the log: experiment and planner configs are in the db
    con = sqlite3.connect(out / "results.db")
    assert con.execute("select count(*) from experiments").fetchone()[0] == 1
    assert con.execute("select count(*) from runs where status = 6").fetchone()[0] == 6
    # an existing sweep is not overwritten without --resume
    again = bench(["seed-arm", "--planners", "prm", "--runs", "1", "--out", str(out)], check=False)
    assert again.returncode == 2 and again.stderr.count("\n") == 1 and "--resume" in again.stderr


def test_crashing_killed_and_hanging_trials_are_recorded_and_the_sweep_completes(tmp_path):
    env = plugin_env("crashy_planners")
    out = tmp_path / "b"
    bench(["seed-arm", "--planners", "test:sigkill,test:hang,test:spin,test:raise,test:exit,prm", "--runs", "1", "--jobs", "2",
           "--time-limit", "1", "--hard-timeout", "8", "--quiet", "--out", str(out)], env=env)
    recs = {json.loads(l)["planner"]: json.loads(l) for l in open(out / "runs.jsonl")}
    assert recs["test:sigkill"]["status"] == "crash" and "SIGKILL" in recs["test:sigkill"]["reason"]
    assert recs["test:hang"]["status"] == "timeout" and "hard timeout" in recs["test:hang"]["reason"]
    # an uninterruptible planner is stopped by its alarm at its limit + 1 s, long before the hard timeout
    assert recs["test:spin"]["status"] == "timeout" and recs["test:spin"]["reason"] == \
        "test:spin did not return within its time limit of 1 s: stopped after 2 s"
    assert recs["test:spin"]["wall_s"] < 8
    assert recs["test:raise"]["status"] == "error" and "boom" in recs["test:raise"]["reason"]
    assert recs["test:exit"]["status"] == "crash" and "status 3" in recs["test:exit"]["reason"]
    assert recs["prm"]["success"] is True
    counts = db_counts(out / "results.db")
    assert counts["prm"] == (1, 1) and counts["test:sigkill"] == (1, 0) and counts["test:hang"] == (1, 0)
    con = sqlite3.connect(out / "results.db")
    status = dict(con.execute("select p.name, r.status from runs r join plannerConfigs p on r.plannerid = p.id"))
    assert status["test:sigkill"] == 7 and status["test:hang"] == 4  # OMPL's Crash and Timeout


def test_interrupted_sweep_resumes_without_duplicates(tmp_path):
    out = tmp_path / "b"
    args = ["seed-arm", "--planners", "prm,rrt-connect", "--runs", "4", "--jobs", "1", "--quiet", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "planarmp.cli", "bench", *args], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    jsonl = out / "runs.jsonl"
    t0 = time.time()
    while time.time() - t0 < 120:
        if jsonl.exists() and len(keys(jsonl)) >= 2:
            break
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # abrupt: the sweep and its running trial die
    proc.wait()
    before = keys(jsonl)
    assert 2 <= len(before) < 8
    with open(jsonl, "a") as f:
        f.write('{"key": "seed-arm|goal0|prm|{}|run3", "succ')  # a record torn by the interruption
    bench(args + ["--resume"])
    after = keys(jsonl)
    assert len(after) == len(set(after)) == 8
    assert after[:len(before)] == before  # nothing already done was redone or lost
    assert db_counts(out / "results.db") == {"prm": (4, 4), "rrt-connect": (4, 4)}


def test_dask_local_cluster_gives_the_same_runs(tmp_path):
    distributed = pytest.importorskip("distributed")
    from planarmp.cli import main
    args = ["seed-arm", "--planners", "prm,rrt-connect", "--runs", "2", "--quiet"]
    assert main(["bench", *args, "--jobs", "2", "--out", str(tmp_path / "local")]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert main(["bench", *args, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")]) == 0

    def table(d):
        with open(tmp_path / d / "runs.csv") as f:
            return [(r["key"], r["success"], r["path_length"], r["collision_checks"]) for r in csv.DictReader(f)]
    assert table("local") == table("dask") and len(table("local")) == 4
    assert db_counts(tmp_path / "dask" / "results.db") == db_counts(tmp_path / "local" / "results.db")


def test_bad_bench_input_gives_one_line(tmp_path):
    for args, needle in ((["seed-arm", "--planners", "nope"], "unknown planner"),
                         (["seed-arm", "--planners", "prm", "--param", "prm.bogus=1"], "no parameter 'bogus'"),
                         (["seed-arm", "--planners", "needle-rrt"], "does not plan for the arm"),
                         (["missing.toml", "--planners", "prm"], "no such scenario file")):
        p = bench([*args, "--out", str(tmp_path / "x")], check=False)
        assert p.returncode == 2 and needle in p.stderr and p.stderr.count("\n") == 1, p.stderr
    assert not (tmp_path / "x" / "runs.jsonl").exists()


def test_the_subprocess_isolation_used_on_dask_workers_records_crashes(tmp_path, monkeypatch):
    from planarmp.bench.trial import Trial, run_isolated
    for k, v in plugin_env("crashy_planners").items():
        monkeypatch.setenv(k, v)
    rec = {p: run_isolated(Trial("seed-arm", 0, p, 0, 0, 1.0, {}, kill_after=8.0))
           for p in ("test:sigkill", "test:hang", "test:spin", "test:exit", "test:raise")}
    assert rec["test:sigkill"]["status"] == "crash" and "SIGKILL" in rec["test:sigkill"]["reason"]
    assert rec["test:hang"]["status"] == "timeout"
    assert rec["test:spin"]["status"] == "timeout" and "did not return within its time limit" in rec["test:spin"]["reason"]
    assert rec["test:exit"]["status"] == "crash" and "status 3" in rec["test:exit"]["reason"]
    assert rec["test:raise"]["status"] == "error" and "boom" in rec["test:raise"]["reason"]


def test_one_planner_in_several_configurations(tmp_path):
    """NAME[KEY=VALUE,...] entries are planner configurations of their own, in the db too."""
    out = tmp_path / "cfg"
    p = bench(["seed-arm", "--planners", "ompl:RRTConnect,ompl:RRTConnect[checker=fcl],prm[samples=300,grow=false]",
               "--runs", "2", "--jobs", "2", "--time-limit", "20", "--quiet", "--out", str(out)])
    assert p.returncode == 0
    counts = db_counts(out / "results.db")
    assert set(counts) == {"ompl:RRTConnect", "ompl:RRTConnect[checker=fcl]", "prm[grow=false,samples=300]"}
    recs = [json.loads(line) for line in open(out / "runs.jsonl")]
    assert sorted(r["params"].get("checker", "-") for r in recs if r["planner"] == "ompl:RRTConnect") == \
        ["-", "-", "fcl", "fcl"]
    assert all(r["load_s"] >= 0 for r in recs)


@pytest.mark.parametrize("spec,why", [("prm[samples=1", "unbalanced"), ("prm]", "unbalanced"),
                                      ("prm[nope=3]", "no parameter 'nope'"), ("prm[samples]", "KEY=VALUE"),
                                      ("prm,prm", "same configuration twice")])
def test_bad_planner_configurations_are_one_line_errors(tmp_path, spec, why):
    p = bench(["seed-arm", "--planners", spec, "--runs", "1", "--out", str(tmp_path / "x")], check=False)
    assert p.returncode == 2 and why in p.stderr and p.stderr.strip().count("\n") == 0
    assert not (tmp_path / "x").exists()


def test_a_scenario_file_travels_as_text(tmp_path):
    """Workers need no shared files: a trial carries its scenario's text and runs after the
    file is gone (as on a machine that does not have it)."""
    from planarmp.bench.cli import make_trials
    from planarmp.bench.trial import execute
    from planarmp.cli import build_parser
    from planarmp.scenario.scene import resolve_scenario
    f = tmp_path / "mine.toml"
    f.write_text(resolve_scenario("seed-car")[1].replace('name = "seed-car"', 'name = "mine"'))
    args = build_parser().parse_args(["bench", str(f), "--planners", "rrt-connect", "--runs", "1", "--out",
                                      str(tmp_path / "o")])
    (t,) = make_trials(args)
    assert t.scenario == str(f) and "[robot]" in t.scenario_text
    f.unlink()
    rec = execute(t)
    assert rec["success"] and rec["scenario"] == str(f)


def _plugin_env(tmp_path):
    return plugin_env("crashy_planners")


def test_ctrl_c_stops_the_sweep_keeps_finished_trials_and_writes_reports(tmp_path):
    out = tmp_path / "b"
    args = ["seed-arm", "--planners", "prm,test:slow", "--runs", "3", "--jobs", "1", "--quiet", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "planarmp.cli", "bench", *args], start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_plugin_env(tmp_path))
    jsonl = out / "runs.jsonl"
    t0 = time.time()
    while time.time() - t0 < 120 and not (jsonl.exists() and keys(jsonl)):
        time.sleep(0.1)
    time.sleep(1.0)  # test:slow is running now
    os.kill(proc.pid, signal.SIGUSR1)  # prints every thread's stack and goes on
    time.sleep(0.3)
    t_int = time.time()
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends: the whole process group
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.kill(proc.pid, signal.SIGUSR1)  # the CLI dumps every thread's stack: where does it wait?
        time.sleep(2.0)
        os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
        raise AssertionError(f"the sweep did not stop within 60 s of Ctrl-C; its stderr:\n{err}") from None
    assert proc.returncode == 130, err
    assert time.time() - t_int < 10  # the 30 s trial was killed, the four queued ones never started
    assert "Traceback" not in err and "interrupted: 1 of 6 trials finished" in err
    assert "most recent call first" in err and "run_forked" in err  # the stack dump, from the waiting thread
    recs = [json.loads(x) for x in open(jsonl)]
    assert [r["planner"] for r in recs] == ["prm"] and recs[0]["success"]
    assert "| seed-arm#0 | prm | 1 | 100% |" in (out / "summary.md").read_text()
    assert db_counts(out / "results.db") == {"prm": (1, 1)}
    # and --resume runs what is left (the slow one with a short hard timeout)
    p = bench(args[:-3] + ["--planners", "prm", "--quiet", "--out", str(out), "--resume"], env=_plugin_env(tmp_path))
    assert db_counts(out / "results.db") == {"prm": (3, 3)}, p.stderr


def test_resume_with_another_seed_runs_new_trials_and_reports_only_them(tmp_path):
    out = tmp_path / "b"
    base = ["seed-arm", "--planners", "rrt-connect", "--runs", "2", "--quiet", "--out", str(out)]
    bench(base + ["--seed", "0"])
    bench(base + ["--seed", "100", "--resume"])
    recs = [json.loads(x) for x in open(out / "runs.jsonl")]
    assert sorted(r["seed"] for r in recs) == [0, 1, 100, 101]  # nothing passed off as new
    with open(out / "runs.csv") as f:
        assert sorted(int(r["seed"]) for r in csv.DictReader(f)) == [100, 101]
    # a changed time limit or planner parameter is a different run as well
    bench(base + ["--seed", "100", "--resume", "--time-limit", "7"])
    bench(base + ["--seed", "100", "--resume", "--param", "max_nodes=90000"])
    assert len(open(out / "runs.jsonl").readlines()) == 8
    # the same settings again: nothing runs
    bench(base + ["--seed", "100", "--resume", "--param", "max_nodes=90000"])
    assert len(open(out / "runs.jsonl").readlines()) == 8


def test_resume_runs_again_what_other_code_ran_unless_told_to_keep_it(tmp_path, monkeypatch):
    """A run's key holds a digest of planarmp's code: a sweep resumed after an edit, a pull or an
    upgrade runs its trials again (and reports only the new runs); `--resume-any-code` keeps
    the older code's runs."""
    from planarmp.bench import cli as bench_cli
    out = tmp_path / "b"
    base = ["seed-arm", "--planners", "rrt-connect", "--runs", "2", "--quiet", "--out", str(out)]
    bench(base)
    first = [json.loads(x) for x in open(out / "runs.jsonl")]
    assert len(first) == 2 and all(r["code"] == bench_cli.code_version() for r in first)
    bench(base + ["--resume"])  # the same code: nothing runs
    assert len(open(out / "runs.jsonl").readlines()) == 2
    monkeypatch.setattr(bench_cli, "code_version", lambda: "0another0version")  # as after an edit
    bench(base + ["--resume", "--resume-any-code"])  # the older code's runs kept: nothing runs
    assert len(open(out / "runs.jsonl").readlines()) == 2
    bench(base + ["--resume"])  # run again, by "this" code
    recs = [json.loads(x) for x in open(out / "runs.jsonl")]
    assert len(recs) == 4 and [r["code"] for r in recs[2:]] == ["0another0version"] * 2
    with open(out / "runs.csv") as f:
        assert len(list(csv.DictReader(f))) == 2  # the report: this code's runs only
    bench(base + ["--resume", "--resume-any-code"])  # both codes' runs stored: the newer one reported
    with open(out / "runs.csv") as f:
        assert len(list(csv.DictReader(f))) == 2
    p = bench(base + ["--resume-any-code"], check=False)
    assert p.returncode == 2 and "give --resume with it" in p.stderr


def test_the_code_version_covers_every_module_of_the_package(tmp_path):
    import dataclasses

    from planarmp.bench import trial
    v = trial.code_version()
    assert len(v) == 16 and v == trial.code_version()
    t = trial.Trial("seed-arm", 0, "prm", 0, 0, 1.0, code=v)
    assert t.key.endswith(f"|code{v}") and trial.without_code(t.key) == dataclasses.replace(t, code="").key
    w = dataclasses.replace(t, warm_run=True)
    assert trial.without_code(w.key) == dataclasses.replace(w, code="").key


def test_damaged_records_are_reported_and_rerun(tmp_path):
    out = tmp_path / "b"
    base = ["seed-arm", "--planners", "rrt-connect", "--runs", "4", "--quiet", "--out", str(out)]
    bench(base)
    lines = open(out / "runs.jsonl").readlines()
    recs = [json.loads(x) for x in lines]
    missing = dict(recs[0]); del missing["success"]
    wrong = dict(recs[1]); wrong["goal_index"] = "zero"
    listy = dict(recs[2]); listy["key"] = [1, 2]
    with open(out / "runs.jsonl", "wb") as f:
        f.write((json.dumps(missing) + "\n").encode())
        f.write((json.dumps(wrong) + "\n").encode())
        f.write((json.dumps(listy) + "\n").encode())
        f.write(b"\xff\xfe\x00garbage\x9c\n")
        f.write(b"[1, 2, 3]\n")
        f.write(lines[3].encode())
    p = bench(base + ["--resume"])
    damaged = [ln for ln in p.stderr.splitlines() if "damaged record" in ln]
    assert len(damaged) == 5, p.stderr
    assert "'success' missing" in damaged[0] and "'goal_index'" in damaged[1] and "'key'" in damaged[2]
    assert "not a JSON line" in damaged[3] and "list" in damaged[4]
    assert db_counts(out / "results.db") == {"rrt-connect": (4, 4)}
    recs2 = [json.loads(x) for x in open(out / "runs.jsonl")]  # the file is clean again
    assert len(recs2) == 4 and recs2[0] == recs[3]
    assert "damaged" not in bench(base + ["--resume"]).stderr


def _seed_log_env(tmp_path):
    """A plugin planner that logs (pid, seed) of every call to the returned env's SEED_LOG."""
    return plugin_env("seed_log_planner", SEED_LOG=str(tmp_path / "seeds.txt"))


def _calls_by_pid(log) -> dict[str, list[int]]:
    by_pid: dict[str, list[int]] = {}
    for pid, seed in (line.split() for line in log.read_text().splitlines()):
        by_pid.setdefault(pid, []).append(int(seed))
    return by_pid


def test_fresh_process_forks_a_worker_per_trial_and_workers_otherwise_run_many(tmp_path):
    env = _seed_log_env(tmp_path)
    log = tmp_path / "seeds.txt"
    bench(["seed-arm", "--planners", "test:logged", "--runs", "3", "--quiet", "--out", str(tmp_path / "a"),
           "--fresh-process"], env=env)
    assert sorted(_calls_by_pid(log).values()) == [[0], [1], [2]]
    log.unlink()
    bench(["seed-arm", "--planners", "test:logged", "--runs", "4", "--quiet", "--out", str(tmp_path / "b")], env=env)
    assert len(_calls_by_pid(log)) == 1 and sorted(_calls_by_pid(log).popitem()[1]) == [0, 1, 2, 3]


def test_warm_run_plans_once_untimed_before_the_timed_run(tmp_path):
    env = _seed_log_env(tmp_path)
    log = tmp_path / "seeds.txt"
    out = tmp_path / "b"
    base = ["seed-arm", "--planners", "test:logged", "--runs", "2", "--quiet", "--out", str(out)]
    bench(base + ["--warm-run"], env=env)
    from planarmp.bench.trial import WARM_SEED_OFFSET
    # per trial, in its worker process: the warm run (another seed), then at once the timed one
    by_pid = _calls_by_pid(log)
    pairs = [tuple(seeds[i:i + 2]) for seeds in by_pid.values() for i in range(0, len(seeds), 2)]
    assert sorted(pairs) == [(WARM_SEED_OFFSET, 0), (WARM_SEED_OFFSET + 1, 1)]
    recs = [json.loads(x) for x in open(out / "runs.jsonl")]
    assert all(r["warm_run"] and r["key"].endswith("|warm") and r["success"] for r in recs)
    assert sorted(r["seed"] for r in recs) == [0, 1]
    # without --warm-run these are other trials: --resume runs them
    bench(base + ["--resume"], env=env)
    assert len(open(out / "runs.jsonl").readlines()) == 4


def test_a_warm_run_gets_its_own_time_limit_before_the_hard_timeout():
    """With --warm-run a trial may plan for up to twice its limit (untimed, then timed): the
    default hard timeout must not kill a trial whose two runs each use the whole limit."""
    from planarmp.bench.trial import Trial
    cold = Trial("seed-arm", 0, "rrt", 0, 0, 30.0, {})
    warm = Trial("seed-arm", 0, "rrt", 0, 0, 30.0, {}, warm_run=True)
    assert cold.hard_timeout() == 30 + 15 + 15
    assert warm.hard_timeout() == 60 + 30 + 15 and warm.hard_timeout() > 2 * 30 + 15
    assert Trial("seed-arm", 0, "rrt", 0, 0, 30.0, {}, kill_after=7.0, warm_run=True).hard_timeout() == 7.0


def _kernel_has_populate() -> bool:
    try:
        major, minor = (int(x) for x in os.uname().release.split(".")[:2])
    except ValueError:
        return False
    return sys.platform.startswith("linux") and (major, minor) >= (5, 14)


@pytest.mark.skipif(not _kernel_has_populate(), reason="skipped, because MADV_POPULATE needs Linux 5.14 or later")
def test_prefault_takes_a_forked_childs_own_pages_before_the_clock(monkeypatch):
    """A forked child pre-faults its parent's resident pages (then writing to them costs no
    copy-on-write fault); PLANARMP_BENCH_PREFAULT=0 turns it off."""
    monkeypatch.delenv("PLANARMP_BENCH_PREFAULT", raising=False)
    import numpy as np

    from planarmp.bench.prefault import prefault
    big = np.ones(8 << 20, np.uint8)  # 8 MB, resident in the parent
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report what it populated and whether the parent's data survived
        try:
            n = prefault()
            os.write(w, f"{n} {int(big.sum())}".encode())
        finally:
            os._exit(0)
    os.close(w)
    out = os.read(r, 100).decode().split()
    os.waitpid(pid, 0)
    assert int(out[0]) >= big.nbytes and int(out[1]) == big.nbytes
    monkeypatch.setenv("PLANARMP_BENCH_PREFAULT", "0")
    assert prefault() == 0
