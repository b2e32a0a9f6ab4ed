"""Compile every kernel unit for the portable target and store the cache in a package tree
(`planarmp/_kernels/kernels-<key>/`), for a wheel to carry.  Run by the build (setup.py):

    python -m planarmp.jit.ship BUILD_LIB/planarmp

Two processes compile disjoint sets of units (`FIRST` and the rest), whose kernels have disjoint cache files.
Where no portable target applies (another CPU family) or numba is missing from the build
environment, the wheel ships no kernels, says so, and the build goes on.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the units compiled in the first of the two processes (the rest in the second), ~50 s of compile
#: each on a 2-core machine (`planarmp warmup --all` prints every unit's).  Units that call one
#: dispatcher (the tree units share `tree_kernels`; a unit's robot kinds share its kernels) must be
#: in the same process: two processes writing one cache index would each keep only their own entries.
FIRST = ("grid", "state-checker", "curves", "curve-aox", "potential", "navigation", "walk", "metric")
_COMPILE = ("import sys; from planarmp.jit import compiled, ship as _ship; "
            "compiled.warm_up([u for u in compiled.all_units() if (u[0] in _ship.FIRST) == (sys.argv[1] == 'first')])")


def build_all(cache_dir: str | None = None) -> bool:
    """Compile every unit into the kernel cache (`cache_dir`: a `PLANARMP_CACHE_DIR`; default the
    user's), in two processes at once (`FIRST` and the rest); True on success."""
    env = dict(os.environ, **({"PLANARMP_CACHE_DIR": cache_dir} if cache_dir else {}))
    procs = [subprocess.Popen([sys.executable, "-c", _COMPILE, group], env=env) for group in ("first", "second")]
    ok = all([p.wait() == 0 for p in procs])
    if ok:
        subprocess.run([sys.executable, "-c", "from planarmp.jit import compiled; compiled.mark_all_built()"], env=env,
                       check=True)
    return ok


def main(argv: list[str]) -> int:
    package = Path(argv[0]).resolve()
    try:
        import numba  # noqa: F401
    except ImportError:
        print("planarmp: numba is not in the build environment: the wheel ships no compiled kernels")
        return 0
    from planarmp.jit import compiled
    if compiled.TARGET is None:
        print("planarmp: no portable CPU target on this machine: the wheel ships no compiled kernels")
        return 0
    key = compiled.cache_key()
    with tempfile.TemporaryDirectory(prefix="planarmp-ship-") as tmp:
        t0 = time.perf_counter()
        print(f"planarmp: compiling every kernel for {compiled.TARGET} (about 75 s on 2 cores) ...", flush=True)
        if not build_all(tmp):
            print("planarmp: compiling the kernels failed", file=sys.stderr)
            return 1
        src = Path(tmp) / f"kernels-{key}"
        dest = package / "_kernels" / f"kernels-{key}"
        shutil.rmtree(package / "_kernels", ignore_errors=True)
        shutil.copytree(src, dest, ignore=shutil.ignore_patterns("*.json", "*.tmp"))
        (dest / "TARGET").write_text(compiled.target_tag() + "\n")
    n = sum(1 for p in dest.rglob("*") if p.is_file())
    print(f"planarmp: {n} kernel cache files for {compiled.target_tag()} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
