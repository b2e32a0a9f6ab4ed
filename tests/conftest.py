"""Shared test helpers: the CLI in process, plugin planners, shipped scenarios, the browser; the
independent path check lives in `oracle`."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

# Pre-faulting a forked child's memory (before an OMPL solve in `planarmp.plan`, before a bench
# trial) only makes its timing fair, ~0.07 s a fork; no test asserts a timing, and the one test
# of pre-faulting turns it back on
os.environ.setdefault("PLANARMP_BENCH_PREFAULT", "0")

from planarmp.scenario.scene import load_scenario

#: real plugin modules of test planners (PLANARMP_PLUGINS), beside the tests
PLUGINS = Path(__file__).resolve().parent / "plugins"
#: the repository's root
REPO = Path(__file__).resolve().parent.parent


def plugin_env(*modules: str, **extra: str) -> dict:
    """os.environ with the test plugins importable (PYTHONPATH) and `modules` loaded as planarmp
    plugins (PLANARMP_PLUGINS), plus `extra` variables."""
    return dict(os.environ, PYTHONPATH=f"{PLUGINS}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
                PLANARMP_PLUGINS=",".join(modules), **extra)


def shipped_by_robot() -> list[tuple[str, str, int]]:
    """(scenario, robot kind, goal index) for every goal of every shipped scenario."""
    from planarmp.scenario.scene import shipped_scenarios
    out = []
    for name in shipped_scenarios():
        sc = load_scenario(name)
        out += [(name, sc.robot.kind, g) for g in range(len(sc.goals))]
    return out


@pytest.fixture(scope="session")
def seed_arm():
    return load_scenario("seed-arm")


@pytest.fixture(scope="session")
def seed_car():
    return load_scenario("seed-car")


class CliResult:
    """What a `planarmp` command did: its exit status and what it printed (like CompletedProcess)."""

    def __init__(self, returncode: int, stdout: str, stderr: str):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def cli(*args, env: dict | None = None) -> CliResult:
    """Run `planarmp ARGS...` in this process (the CLI's `main`), capturing stdout, stderr and
    the exit status: every CLI behaviour but signals, real exit codes and the console script
    is tested this way, without paying a process start-up per call.  `env`: variables set for
    the call only."""
    import contextlib
    import io
    import os

    from planarmp.cli import main
    out, err = io.StringIO(), io.StringIO()
    saved = {k: os.environ.get(k) for k in (env or {})}
    os.environ.update(env or {})
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main([str(a) for a in args])
            except SystemExit as exc:  # argparse's usage errors and --help
                rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return CliResult(int(rc or 0), out.getvalue(), err.getvalue())


def cli_process(*args, env: dict | None = None, **kw):
    """Run `python -m planarmp.cli ARGS...` as a real process (exit statuses, signals, fresh
    OMPL seeding): the few tests that need one."""
    import os
    import subprocess
    import sys
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "planarmp.cli", *map(str, args)], capture_output=True, text=True,
                          env=full_env, **kw)


def pytest_configure(config):
    """Compile the kernels once, before the test processes start, when this tree's cache lacks
    them (a fresh machine or an edited kernel): two compiles at once instead of one per test
    process."""
    import os
    import sys
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return
    from planarmp.jit import compiled
    from planarmp.jit import ship as _ship
    if not compiled.all_built():
        sys.stderr.write(f"compiling planarmp's kernels into {compiled.cache_dir()} (once, about 60 s on 2 cores) ...\n")
        if not _ship.build_all():
            raise pytest.UsageError("compiling planarmp's kernels failed")


def pytest_sessionfinish(session, exitstatus):
    session.config._planarmp_exit = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """End the run without Python's teardown once OMPL is loaded, as the CLI does: its nanobind
    bindings otherwise print dozens of "leaked ..." lines at exit, which hide real warnings
    (the summary is written and every file closed by now)."""
    import os
    import sys
    if "ompl" in sys.modules and hasattr(config, "_planarmp_exit"):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(config._planarmp_exit)


def chromium() -> str | None:
    """Debian's Chromium (or PLANARMP_CHROMIUM), for the browser tests; None when missing."""
    import shutil
    for c in (os.environ.get("PLANARMP_CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if c and shutil.which(c):
            return shutil.which(c)
    return None


def playwright_and_chromium():
    """(playwright.sync_api, Chromium's path) for a browser test, or the test skipped saying why."""
    pw_api = pytest.importorskip("playwright.sync_api", reason="skipped, because the Python package playwright is "
                                 "missing (pip install 'planarmp[browser-test]')")
    exe = chromium()
    if exe is None:
        pytest.skip("skipped, because Chromium is not installed (apt-get install chromium; `make test` installs it "
                    "when run as root)")
    return pw_api, exe
