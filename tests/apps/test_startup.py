"""Start-up: light commands load no compiled code, kernels compile per robot and planner, the
kernel cache is keyed on every kernel module's source, and a compile is announced."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import cli

import planarmp
from planarmp.jit import compiled

PACKAGE = Path(planarmp.__file__).resolve().parent


def _python(code: str, env: dict | None = None, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, **(env or {})},
                          cwd=cwd)


@pytest.mark.parametrize("argv", [["--help"], ["scenarios"], ["planners"], ["grid", "--help"], ["bench", "--help"]])
def test_light_commands_import_no_compiled_code(argv):
    code = ("import sys\nfrom planarmp.cli import main\ntry:\n    main(%r)\nexcept SystemExit:\n    pass\n"
            "print('LOADED', sorted(m for m in ('numba', 'scipy', 'matplotlib') if m in sys.modules))" % argv)
    p = _python(code)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == "LOADED []"


def test_a_warm_plan_loads_machine_code_without_numbas_compiler_or_ompl():
    """A cached kernel loads without numba's compile context (its typing and lowering
    registries: most of a warm command's time) and a hand planner's run without OMPL's binding."""
    assert cli("warmup", "--robot", "arm", "--planner", "rrt-connect").returncode == 0
    heavy = ("ompl", "numba.np.arraymath", "numba.np.linalg", "numba.cpython.setobj", "numba.typed.typeddict",
             "scipy.linalg")
    code = ("import sys\nfrom planarmp.cli import main\n"
            "rc = main(['plan', 'seed-arm', '--planner', 'rrt-connect'])\n"
            f"print('LOADED', rc, sorted(m for m in {heavy!r} if m in sys.modules))")
    p = _python(code)
    assert p.returncode == 0, p.stderr
    assert "seed-arm goal 0 rrt-connect: ok" in p.stdout
    assert p.stdout.strip().splitlines()[-1] == "LOADED 0 []"


def test_the_command_runs_exit_handlers_and_keeps_its_status():
    code = ("import atexit, sys\natexit.register(lambda: print('EXIT HANDLER RAN'))\n"
            "from planarmp.cli import entry\nsys.argv = ['planarmp'] + sys.argv[1:]\nentry()")
    ok = subprocess.run([sys.executable, "-c", code, "scenarios"], capture_output=True, text=True)
    assert ok.returncode == 0 and ok.stdout.rstrip().endswith("EXIT HANDLER RAN"), ok.stderr
    failed = subprocess.run([sys.executable, "-c", code, "plan", "seed-arm", "--planner", "nope"], capture_output=True,
                            text=True)
    assert failed.returncode == 2 and "unknown planner 'nope'" in failed.stderr
    assert failed.stdout.rstrip().endswith("EXIT HANDLER RAN")


def test_the_command_waits_for_its_threads_as_the_interpreter_would():
    # the thread outlives the command's own work (~0.2 s): an exit that did not wait would cut it off
    code = ("import sys, threading, time\n"
            "threading.Thread(target=lambda: (time.sleep(1.0), print('THREAD DONE', flush=True))).start()\n"
            "from planarmp.cli import entry\nsys.argv = ['planarmp', 'scenarios']\nentry()")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0 and "THREAD DONE" in p.stdout.splitlines(), p.stderr


def test_a_closed_pipe_ends_the_command_quietly():
    p = subprocess.run(f"{sys.executable} -m planarmp planners | head -c 1", shell=True, capture_output=True, text=True)
    assert p.returncode == 0 and "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr


def test_the_two_compile_processes_share_no_kernel():
    """`jit.ship.build_all` compiles `FIRST` and the other units in two processes at once: no kernel
    (and so no cache index file) may be called by both, or one process's entries would be lost;
    neither needs OMPL, which the wheel's build environment lacks."""
    code = ("import sys\nimport planarmp\nfrom numba.core import dispatcher\nfrom planarmp.jit import compiled, ship as _ship\n"
            "seen = set()\norig = dispatcher.Dispatcher.compile\n"
            "def spy(self, sig):\n    seen.add(self.py_func.__module__ + '.' + self.py_func.__qualname__)\n"
            "    return orig(self, sig)\n"
            "dispatcher.Dispatcher.compile = spy\n"
            "compiled.warm_up([u for u in compiled.all_units() if (u[0] in _ship.FIRST) == (sys.argv[1] == 'first')])\n"
            "print(' '.join(sorted(seen)))\nprint('ompl' in sys.modules, 'scipy.spatial' in sys.modules)")
    procs = [subprocess.Popen([sys.executable, "-c", code, group], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for group in ("first", "second")]
    outs = [p.communicate() for p in procs]
    assert all(p.returncode == 0 for p in procs), [err for _, err in outs]
    first, second = (set(out.splitlines()[0].split()) for out, _ in outs)
    assert "planarmp.grid.jps.jps" in first and "planarmp.planners.tree_kernels.clearance" in second
    assert not first & second
    # the wheel's build compiles where only numba, numpy and scipy are installed: no OMPL import,
    # and no unit that only imports (those run in the process that plans)
    assert [out.splitlines()[1] for out, _ in outs] == ["False False", "False False"]


def test_a_process_that_loaded_kernels_without_numbas_refresh_still_compiles_new_ones(tmp_path):
    """Cached kernels load without numba's compile-context refresh; a kernel missing from the
    cache in the same process still compiles (numba's compiler refreshes itself) and runs right."""
    env = {"PLANARMP_CACHE_DIR": str(tmp_path)}
    code = ("import sys\nimport numpy as np\nfrom planarmp.jit import compiled\n"
            "from planarmp.spaces.metric_kernels import nearest\n"
            "compiled.warm_up([(u, 'any') for u in sys.argv[1:]])\n"
            "T = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 0.5]])\n"
            "print(nearest(T, 3, np.array([2.6, 0.4]), np.zeros(2, np.bool_), np.ones(2), 2), "
            "'numba.np.arraymath' in sys.modules)")
    first = subprocess.run([sys.executable, "-c", code, "metric"], capture_output=True, text=True,
                           env={**os.environ, **env})
    assert first.returncode == 0, first.stderr
    assert first.stdout.split() == ["2", "True"]  # compiled: numba's compile context was prepared
    mixed = subprocess.run([sys.executable, "-c", code, "metric", "walk"], capture_output=True, text=True,
                           env={**os.environ, **env})
    assert mixed.returncode == 0, mixed.stderr
    assert mixed.stdout.split() == ["2", "True"]  # metric loaded, walk compiled after it
    loaded = subprocess.run([sys.executable, "-c", code, "metric", "walk"], capture_output=True, text=True,
                            env={**os.environ, **env})
    assert loaded.returncode == 0, loaded.stderr
    assert loaded.stdout.split() == ["2", "False"]  # both loaded, without the compile context


def test_a_command_warms_only_its_robots_and_planners_units():
    from planarmp.planners.pipeline import get, kernel_units
    from planarmp.scenario.scene import load_scenario
    car = load_scenario("seed-car").robot
    units = kernel_units(get("rrt-connect"), car)
    assert ("trees.connect", "car") in units and ("batch-checker", "car") in units
    assert not any(k in ("arm", "needle", "carlike") for _, k in units)
    assert not any(u in ("curves", "potential", "navigation", "trees.rrt", "state-checker") for u, _ in units)
    assert ("state-checker", "car") in kernel_units(get("ompl:RRTConnect"), car)
    rs = load_scenario("parking-parallel").robot
    assert ("curves", "any") in kernel_units(get("prm"), rs)
    # a unit for some kinds only ("state-checker@carlike"): the car-like rrt checks one state at a time
    assert ("state-checker", "carlike") in kernel_units(get("rrt"), rs)
    assert ("state-checker", "car") not in kernel_units(get("rrt"), car)


def test_compile_notice_then_silence(monkeypatch, capsys, tmp_path):
    from planarmp import cli as planarmp_cli
    calls = []
    monkeypatch.setitem(compiled._UNITS, "test-notice", (lambda kind: calls.append(kind), ("any",)))
    monkeypatch.setattr(compiled, "_cache_dir", tmp_path)
    planarmp_cli.load_kernels([("test-notice", "any")])
    err = capsys.readouterr().err
    assert err.splitlines()[0] == "planarmp: compiling kernels for this machine, once (~3 s)"
    assert calls == ["any"] and compiled.is_built(("test-notice", "any"))
    compiled._done.discard(("test-notice", "any"))  # a new process: built, so it loads silently
    planarmp_cli.load_kernels([("test-notice", "any")])
    assert capsys.readouterr().err == "" and calls == ["any", "any"]
    compiled._done.discard(("test-notice", "any"))


def test_warmup_command_reports_what_it_built():
    p = cli("warmup", "--robot", "car", "--planner", "rrt-connect")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].startswith("kernel cache: ")
    assert any("trees.connect" in x and "car" in x for x in lines[1:-1])
    assert any("batch-checker" in x for x in lines[1:-1]) and not any(" arm " in x for x in lines[1:-1])
    assert lines[-1].endswith(" s") and "kernel units ready" in lines[-1]
    p = cli("warmup", "--planner", "nope")
    assert p.returncode == 2 and "unknown planner 'nope'" in p.stderr


def test_the_cache_lives_outside_the_package_and_falls_back_when_unwritable(tmp_path):
    code = "from planarmp.jit import compiled; print(compiled.cache_dir())"
    p = _python(code, {"PLANARMP_CACHE_DIR": "", "XDG_CACHE_HOME": str(tmp_path / "xdg")})
    d = Path(p.stdout.strip())
    assert d.parent == tmp_path / "xdg" / "planarmp" and d.name == f"kernels-{compiled.cache_key()}"
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    p = _python(code, {"PLANARMP_CACHE_DIR": str(blocker / "cache")})
    d = Path(p.stdout.strip())
    assert p.returncode == 0 and d.is_dir() and PACKAGE not in d.parents and blocker not in d.parents


def test_a_changed_callee_in_another_file_recompiles(tmp_path):
    """numba keys a cached kernel on its own file: a kernel whose callee (another file) changed
    would run stale machine code.  planarmp's cache key covers every kernel module."""
    pkg = tmp_path / "src" / "planarmp"
    shutil.copytree(PACKAGE, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    (pkg / "_scratch_caller.py").write_text(
        "from .jit.compiled import njit\nfrom ._scratch_callee import g\n\n\n@njit\ndef f(x):\n    return g(x) + 1.0\n")
    callee = pkg / "_scratch_callee.py"
    callee.write_text("from .jit.compiled import njit\n\n\n@njit\ndef g(x):\n    return 10.0 * x\n")
    env = {"PLANARMP_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path / "src")}
    code = "from planarmp._scratch_caller import f; print(f(2.0))"
    assert _python(code, env, cwd=tmp_path).stdout.strip() == "21.0"
    assert _python(code, env, cwd=tmp_path).stdout.strip() == "21.0"  # cached: the same key
    assert len(list((tmp_path / "cache").iterdir())) == 1
    callee.write_text("from .jit.compiled import njit\n\n\n@njit\ndef g(x):\n    return 100.0 * x\n")
    p = _python(code, env, cwd=tmp_path)
    assert p.stdout.strip() == "201.0", p.stderr
    assert len(list((tmp_path / "cache").iterdir())) == 2  # a new key, compiled anew


def test_a_new_key_prunes_all_but_the_most_recent_other_keys(tmp_path):
    base = tmp_path / "cache"
    for i in range(7):
        d = base / f"kernels-old-{i}"
        d.mkdir(parents=True)
        os.utime(d, (1_000_000 + i, 1_000_000 + i))
    (base / ".adopting-cut-short").mkdir()  # a copy of shipped kernels killed half-way, long ago
    os.utime(base / ".adopting-cut-short", (1_000_000, 1_000_000))
    (base / ".adopting-now").mkdir()  # another process's copy, under way
    p = _python("from planarmp.jit import compiled; print(compiled.cache_dir())", {"PLANARMP_CACHE_DIR": str(base)})
    assert p.returncode == 0, p.stderr
    left = sorted(d.name for d in base.iterdir() if not d.name.startswith("."))
    assert len(left) == compiled.KEEP_OTHER_KEYS + 1 and Path(p.stdout.strip()).name in left
    assert {f"kernels-old-{i}" for i in range(3, 7)} <= set(left)  # the most recent ones stay
    assert not (base / ".adopting-cut-short").exists() and (base / ".adopting-now").exists()


def _scratch_package(tmp_path: Path, name: str) -> Path:
    src = tmp_path / name
    shutil.copytree(PACKAGE, src / "planarmp", ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "_kernels"))
    (src / "planarmp" / "_scratch_kernel.py").write_text(
        "from .jit.compiled import njit\n\n\n@njit\ndef triple(x):\n    return 3.0 * x\n")
    return src


_SCRATCH = "from planarmp._scratch_kernel import triple; print(triple(2.0))"


@pytest.mark.skipif(compiled.TARGET is None, reason="skipped, because this machine has no portable compile target")
def test_kernels_shipped_in_the_package_load_in_a_fresh_cache_without_compiling(tmp_path):
    """A wheel carries its kernels (planarmp/_kernels/kernels-KEY/); a first run copies them into
    the user's cache and loads them, wherever the package is installed and whatever the files'
    times; kernels built for another target are not taken."""
    build = _scratch_package(tmp_path, "build")
    p = _python(_SCRATCH, {"PLANARMP_CACHE_DIR": str(tmp_path / "c0"), "PYTHONPATH": str(build)}, cwd=tmp_path)
    assert p.stdout.strip() == "6.0", p.stderr
    (built,) = (tmp_path / "c0").iterdir()
    site = tmp_path / "site"  # "installed" elsewhere, every file newer than the cache
    shutil.copytree(build, site)
    for f in (site / "planarmp").rglob("*.py"):
        os.utime(f, (f.stat().st_mtime + 1000, f.stat().st_mtime + 1000))
    shipped = site / "planarmp" / "_kernels" / built.name
    shutil.copytree(built, shipped)
    (shipped / "TARGET").write_text(compiled.target_tag() + "\n")
    env = {"PLANARMP_CACHE_DIR": str(tmp_path / "c1"), "PYTHONPATH": str(site), "NUMBA_DEBUG_CACHE": "1"}
    p = _python(_SCRATCH, env, cwd=tmp_path)
    assert p.stdout.splitlines()[-1] == "6.0", p.stderr
    assert "data loaded" in p.stdout and "_scratch_kernel.triple" in p.stdout
    assert "data saved" not in p.stdout  # nothing compiled
    assert (tmp_path / "c1" / built.name / "TARGET").exists() is False
    (shipped / "TARGET").write_text("another-cpu-py311\n")
    env["PLANARMP_CACHE_DIR"] = str(tmp_path / "c2")
    p = _python(_SCRATCH, env, cwd=tmp_path)
    assert p.stdout.splitlines()[-1] == "6.0", p.stderr
    assert "data saved" in p.stdout  # compiled: the shipped kernels were for another target


@pytest.mark.skipif(compiled.TARGET is None, reason="skipped, because this machine has no portable compile target")
def test_kernels_compile_for_the_portable_target_unless_the_user_chose_one():
    code = "import planarmp, numba; from planarmp.jit import compiled; print(compiled.TARGET, numba.config.CPU_NAME, repr(numba.config.CPU_FEATURES))"
    clean = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU")}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean)
    assert p.stdout.split() == ["x86-64-v2", "x86-64-v2", "''"], p.stderr
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**clean, "NUMBA_CPU_NAME": "generic"})
    assert p.stdout.split() == ["None", "generic", "''"], p.stderr
    p = subprocess.run([sys.executable, "-c", "import numba; " + code], capture_output=True, text=True, env=clean)
    assert p.stdout.split()[:2] == ["None", "None"], p.stderr  # numba came first: the host's CPU


def test_a_cpu_without_the_portable_instructions_compiles_for_itself(monkeypatch):
    """x86-64-v2 code on a CPU without SSE4.2 or POPCNT would die of an illegal instruction:
    such a host (or another CPU family) keeps numba's own host target."""
    import builtins
    import io
    import types

    from planarmp.jit import target as _target
    real_open = builtins.open
    flags = "fpu sse sse2 pni ssse3 cx16 lahf_lm sse4_1"  # no sse4_2, no popcnt

    def fake_open(path, *a, **k):
        return io.StringIO(f"processor\t: 0\nflags\t\t: {flags}\n") if path == "/proc/cpuinfo" else real_open(path, *a, **k)

    monkeypatch.setattr(builtins, "open", fake_open)
    monkeypatch.setattr(os, "uname", lambda: types.SimpleNamespace(machine="x86_64"))
    monkeypatch.setattr(sys, "platform", "linux")
    assert _target.host_runs_portable() is False
    flags += " sse4_2 popcnt"
    assert _target.host_runs_portable() is True
    monkeypatch.setattr(os, "uname", lambda: types.SimpleNamespace(machine="aarch64"))
    assert _target.host_runs_portable() is False


def test_kernel_units_are_declared_once_and_a_typo_fails_when_a_planner_registers():
    """Every planner's kernel entries name declared units and robot kinds (checked as it
    registers); a misspelt unit, an unknown kind, or a unit registered by another module than
    the one that declares it is an error at import, not at the first run."""
    from planarmp.planners.registry import planners, register
    for spec in planners().values():
        for entry in spec.kernels:
            compiled.check_unit_entry(entry)
    for name in compiled.UNIT_MODULES:  # each declared unit is registered by its module
        assert compiled.unit_kinds(name)
    with pytest.raises(ValueError, match="unknown kernel unit 'trees.conect'"):
        register("typo-planner", ("arm",), kernels=("trees.conect",))
    with pytest.raises(ValueError, match="unknown robot kinds"):
        register("typo-planner", ("arm",), kernels=("state-checker@carlke",))
    with pytest.raises(ValueError, match="declared in planarmp.planners.sst"):
        compiled.on_warm_up("sst", ("needle",))(lambda kind: None)
    assert "typo-planner" not in planners()
