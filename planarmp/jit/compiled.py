"""Compiled (numba) kernels: where their machine code is cached, and loading it before a timer starts.

**The cache.**  numba keys a cached kernel on its own source file only, so a kernel that calls
code in another file would run stale machine code after that file changed.  planarmp's kernels
are cached instead in one directory per *key*: the package version, numba's version and a hash
of every kernel module's source.  An edit, a pull or an upgrade changes the key, and every
kernel is compiled anew; an unchanged tree finds its kernels again.  The directory lives in the
user's cache (`$PLANARMP_CACHE_DIR`, else `$XDG_CACHE_HOME/planarmp` or `~/.cache/planarmp`),
never in the package, so a read-only site-packages works.

**A portable target and shipped kernels.**  On x86-64 machines that have its instructions (every
x86-64 CPU since about 2009), kernels are compiled for the portable `x86-64-v2` target instead of
this machine's exact CPU (same paths and no measurable loss of speed on planarmp's scalar loops),
so that machine code built once serves every such machine.  A wheel built from this tree carries
its kernels for that target (`planarmp/_kernels/`, written at build time); a first run on a
matching machine copies them into the user's cache instead of compiling.  Elsewhere (another CPU
family, `NUMBA_CPU_NAME` set by the user, numba imported before planarmp) kernels are compiled
for the host.

**Warm-up units.**  numba compiles (or loads from the cache) a kernel on its first call.  Each
kernel module registers *units*: a function that calls its kernels once on a tiny input for one
robot kind; a few units do a planner's other one-time work instead (`ompl` imports OMPL's
binding, `roadmap` and `curve-rrt` scipy's k-d tree and graphs).  `warm_up(units)` runs the units
a planner needs for a robot (see `units_for`), outside any timer, so that a command loads only
what it uses and every planner of a comparison starts warm.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterable

from .. import __version__
from . import target as _target

_PACKAGE = Path(__file__).resolve().parent.parent  # planarmp/
#: kernels built into a wheel, one directory per cache key (see `_shipped`)
SHIPPED = _PACKAGE / "_kernels"
#: a unit name and the robot kind it is warmed for ("any" for kind-free units)
Unit = tuple[str, str]
_UNITS: dict[str, tuple[Callable[[str], None], tuple[str, ...]]] = {}
_done: set[Unit] = set()
_installed = False

#: measured compile seconds of each unit on a 2-core machine (the compile notice's estimate)
ESTIMATE_S: dict[str, float] = {
    "batch-checker": 9.0, "state-checker": 8.0, "curves": 12.0, "trees.rrt": 8.0, "trees.connect": 9.0,
    "trees.aox": 6.0, "metric": 0.6, "potential": 6.0, "navigation": 2.5, "walk": 3.0, "grid": 60.0, "sst": 5.0,
    "curve-aox": 12.0,
}


# ---- the compile target (pinned in `jit.target`, which the package imports first) ----------------
TARGET = _target.TARGET


def target_tag() -> str:
    """What a shipped cache must match: the compile target and the Python it was built by."""
    import sys
    return f"{TARGET}-py{sys.version_info[0]}{sys.version_info[1]}"


# ---- the cache ------------------------------------------------------------------------------
def _kernel_sources() -> list[Path]:
    """Every module of the package that defines compiled kernels (they import `njit` from here)."""
    out = []
    for path in sorted(_PACKAGE.rglob("*.py")):
        text = path.read_bytes()
        if b"compiled import" in text and b"njit" in text or path.name == "compiled.py":
            out.append(path)
    return out


def cache_key() -> str:
    """The package version, numba's, and a hash of every kernel module's source (computed once)."""
    global _key
    if _key is None:
        _key = _compute_key()
    return _key


_key: str | None = None


def _compute_key() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        numba_version = version("numba")  # without importing numba (half a second)
    except PackageNotFoundError:
        import numba
        numba_version = numba.__version__
    h = hashlib.sha256()
    for path in _kernel_sources():
        h.update(str(path.relative_to(_PACKAGE)).encode() + b"\0" + path.read_bytes() + b"\0")
    return f"{__version__}-numba{numba_version}-{h.hexdigest()[:16]}"


def _cache_base() -> Path:
    env = os.environ.get("PLANARMP_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) / "planarmp" if xdg else Path.home() / ".cache" / "planarmp"


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
        return True
    except OSError:
        return False


def cache_dir() -> Path:
    """This tree's kernel cache directory (created; a temporary one when no cache is writable)."""
    global _cache_dir
    if _cache_dir is None:
        d = _cache_base() / f"kernels-{cache_key()}"
        if not d.exists():
            _prune(d.parent)
            _adopt_shipped(d)
        if not _writable(d):
            d = Path(tempfile.gettempdir()) / f"planarmp-{os.getuid() if hasattr(os, 'getuid') else 0}" / d.name
            if not d.exists():
                _adopt_shipped(d)
            _writable(d)
        _cache_dir = d
    return _cache_dir


def _shipped() -> Path | None:
    """The kernels this installed package carries for this tree's key and target, if any."""
    d = SHIPPED / f"kernels-{cache_key()}"
    try:
        ok = TARGET is not None and (d / "TARGET").read_text().strip() == target_tag()
    except OSError:
        return None
    return d if ok else None


def _adopt_shipped(dest: Path) -> None:
    """Copy the package's shipped kernels into a new cache directory (a first run after installing
    a wheel loads them instead of compiling)."""
    import shutil
    src = _shipped()
    if src is None:
        return
    tmp = None
    try:  # copied beside it, then renamed: a process starting at the same time sees all or nothing
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=dest.parent, prefix=".adopting-"))
        shutil.copytree(src, tmp, dirs_exist_ok=True, ignore=shutil.ignore_patterns("TARGET"))
        os.rename(tmp, dest)
        tmp = None
    except OSError:
        pass  # another process adopted first, or no space: a compile, never a wrong result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


_cache_dir: Path | None = None
#: kernel directories of other keys kept beside a new one (older trees, other versions)
KEEP_OTHER_KEYS = 4


def _prune(base: Path) -> None:
    """Before a new key's directory is made: remove all but the KEEP_OTHER_KEYS most recently
    modified directories of other keys (each edit of a kernel module makes a new key)."""
    import shutil
    try:
        old = sorted((p for p in base.glob("kernels-*") if p.is_dir()), key=lambda p: p.stat().st_mtime,
                     reverse=True)
    except OSError:
        return
    for p in old[KEEP_OTHER_KEYS:]:
        shutil.rmtree(p, ignore_errors=True)
    for p in base.glob(".adopting-*"):  # a copy of shipped kernels cut short an hour ago or more
        try:
            if time.time() - p.stat().st_mtime > 3600:
                shutil.rmtree(p, ignore_errors=True)
        except OSError:
            pass


def _install_locator() -> None:
    """Put planarmp's kernels (and only them) into `cache_dir()`, before numba's own locators."""
    global _installed
    if _installed:
        return
    _installed = True
    from numba.core import caching

    class KeyedLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            rel = Path(py_file).resolve().parent.relative_to(_PACKAGE)
            self._cache_path = str(cache_dir() / (str(rel).replace(os.sep, "_") if str(rel) != "." else "_root"))

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            # the key already hashes every kernel source; a file's mtime would differ per install
            return cache_key()

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                Path(py_file).resolve().relative_to(_PACKAGE)
            except ValueError:
                return None  # not planarmp's: numba's own locators decide
            return super().from_function(py_func, py_file)

    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # renamed in numba 0.62
    impl._locator_classes = [KeyedLocator, *impl._locator_classes]


def _loads_without_refresh(disp) -> None:
    """Let `disp` load its cached machine code without numba's context refresh.

    numba refreshes its compile context before every cache lookup: on a process's first lookup
    that imports and registers every typing and lowering implementation it has (0.3-0.6 s on a
    2-core machine: half of a warm command), which only *compiling* needs; numba's compiler
    refreshes on its own when a lookup misses.  Loaded machine code needs only the runtime's
    symbols (the NRT, set up here, and the C helpers and math functions numba registers with its
    context when it is made)."""
    global _FastLoadCache
    from numba.core import caching
    cache = getattr(disp, "_cache", None)
    # numba's own cache class, with the two methods the override calls (else numba's path as is)
    if type(cache) is caching.FunctionCache and all(
            hasattr(cache, m) for m in ("_load_overload", "_guard_against_spurious_io_errors")):
        if _FastLoadCache is None:
            _FastLoadCache = _fast_load_cache_class()
        cache.__class__ = _FastLoadCache


_FastLoadCache = None


def _fast_load_cache_class():
    from numba.core import caching
    from numba.core.runtime import nrt

    class FastLoadCache(caching.FunctionCache):
        def load_overload(self, sig, target_context):
            nrt.rtsys.initialize(target_context)
            with self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)

    return FastLoadCache


def njit(*args, **kwargs):
    """numba.njit with planarmp's cache (`cache=True` unless said otherwise).

    A kernel called from another kernel is compiled as part of its caller (an overload), not as
    a dispatcher of its own with its own machine code and cache entry: numba would otherwise
    optimise and generate code again for every callee, each with all of its own callees linked
    in, which made most of a first run's compile time.  Python callers get the dispatcher."""
    import numba
    _install_locator()
    kwargs.setdefault("cache", True)
    if kwargs.get("inline") == "always":  # numba inlines these into their callers itself
        return numba.njit(*args, **kwargs)
    if args and callable(args[0]):
        return _kernel(args[0], kwargs)
    return lambda fn: _kernel(fn, kwargs)


class _Entry:
    """A compiled kernel as Python calls it: its numba dispatcher (`dispatcher`, made on first
    use: a command defines about ninety kernels and calls a handful from Python), called through
    the class's static `__call__` (no Python frame in between).  Compiled callers see an
    overload instead, which numba compiles as part of the caller (see `njit`)."""

    def __getattr__(self, name: str):
        if name != "dispatcher":
            raise AttributeError(name)
        import numba
        disp = numba.njit(**self._jit_options)(self.__wrapped__)
        _loads_without_refresh(disp)
        self.dispatcher = disp
        type(self).__call__ = staticmethod(disp)
        return disp


def _kernel(fn, kwargs):
    import functools
    import inspect

    from numba.extending import overload

    def first_call(*args, **kws):
        return entry.dispatcher(*args, **kws)

    entry = type(fn.__name__, (_Entry,), {"__call__": staticmethod(first_call), "_jit_options": dict(kwargs)})()
    functools.update_wrapper(entry, fn)

    def typer(*args, **kws):
        return fn

    typer.__signature__ = inspect.signature(fn)
    overload(entry, jit_options={k: v for k, v in kwargs.items() if k != "cache"})(typer)
    return entry


def direct(module):
    """`module`'s compiled kernels as their numba dispatchers (a Python caller then skips the
    entry object's `__call__`: ~30 ns less a call, for OMPL's per-state callbacks)."""
    return _Direct(module)


class _Direct:
    def __init__(self, module):
        self._module = module

    def __getattr__(self, name: str):
        value = getattr(self._module, name)
        value = getattr(value, "dispatcher", value)
        setattr(self, name, value)
        return value


# ---- warm-up units --------------------------------------------------------------------------
#: every built-in unit, declared once: name -> the module that registers it (imported when the
#: unit is first needed).  A planner's `kernels` entry or an `on_warm_up` of another name or
#: module is an error at import (plugins declare theirs with `on_warm_up` alone).
UNIT_MODULES = {
    "batch-checker": "planarmp.jit.warm", "state-checker": "planarmp.jit.warm",
    "curves": "planarmp.spaces.curves", "trees.rrt": "planarmp.planners.tree_planning",
    "trees.connect": "planarmp.planners.tree_planning", "trees.aox": "planarmp.planners.tree_planning",
    "trees.kpiece": "planarmp.planners.kpiece",
    "metric": "planarmp.spaces.metric_kernels",
    "potential": "planarmp.fields.potential", "navigation": "planarmp.fields.navigation",
    "walk": "planarmp.fields.walk_kernels",
    "sst": "planarmp.planners.sst", "curve-aox": "planarmp.planners.curve_aorrtc",
    "grid": "planarmp.grid.search",
}
#: units that compile nothing: a planner's other one-time work in a process (imports), done
#: before its timer like the kernel units but cached nowhere, so never built ahead of time
IMPORT_UNITS = {
    "ompl": "planarmp.planners.ompl_binding", "roadmap": "planarmp.planners.prm",
    "curve-rrt": "planarmp.planners.curve_rrt",
}
#: the robot kinds a unit can be warmed for
KINDS = ("arm", "car", "carlike", "needle")


def on_warm_up(unit: str, kinds: Iterable[str] = ("any",)):
    """Decorator: `fn(kind)` calls the kernels of `unit` once for a robot kind of `kinds`."""
    kinds = tuple(kinds)
    if not set(kinds) <= set(KINDS) | {"any"}:
        raise ValueError(f"kernel unit {unit!r}: unknown robot kinds {kinds} (known: {', '.join(KINDS)}, any)")

    def deco(fn: Callable[[str], None]) -> Callable[[str], None]:
        home = UNIT_MODULES.get(unit) or IMPORT_UNITS.get(unit)
        if home is not None and home != fn.__module__:
            raise ValueError(f"kernel unit {unit!r} is declared in {home}, not {fn.__module__}")
        _UNITS[unit] = (fn, kinds)
        return fn
    return deco


def check_unit_entry(entry: str) -> None:
    """ValueError unless `entry` ("unit" or "unit@kind,...") names a declared (or already
    registered) unit and known robot kinds: a planner's typo fails when it registers."""
    name, _, only = entry.partition("@")
    if name not in UNIT_MODULES and name not in IMPORT_UNITS and name not in _UNITS:
        raise ValueError(f"unknown kernel unit {name!r} (declared: "
                         f"{', '.join(sorted({*UNIT_MODULES, *IMPORT_UNITS}))})")
    bad = [k for k in only.split(",") if k] if only else []
    bad = [k for k in bad if k not in KINDS]
    if bad:
        raise ValueError(f"kernel unit entry {entry!r}: unknown robot kinds {bad} (known: {', '.join(KINDS)})")


def units_for(kernels: Iterable[str], kind: str) -> list[Unit]:
    """The units a planner declaring `kernels` needs for a robot of `kind` (arm, car, carlike,
    needle): every run also verifies its path with the batch checker, and a car-like car's path
    is sampled along its curves.  An entry "unit@kind1,kind2" is needed for those kinds only."""
    names = ["batch-checker", *kernels]
    if kind == "carlike":
        names.insert(0, "curves")
    out: list[Unit] = []
    for entry in dict.fromkeys(names):
        name, _, only = entry.partition("@")  # "unit@kind1,kind2": for those robot kinds only
        if only and kind not in only.split(","):
            continue
        fn_kinds = unit_kinds(name)
        k = "any" if fn_kinds == ("any",) else kind
        if k == "any" or k in fn_kinds:
            out.append((name, k))
    return out


def unit_kinds(name: str) -> tuple[str, ...]:
    if name not in _UNITS:
        import importlib
        module = UNIT_MODULES.get(name) or IMPORT_UNITS.get(name)
        if module is None:
            raise KeyError(f"unknown kernel unit {name!r}")
        importlib.import_module(module)
    return _UNITS[name][1]


def all_units() -> list[Unit]:
    """Every kernel unit (one that compiles) for every robot kind it serves."""
    out = []
    for name in UNIT_MODULES:
        out += [(name, k) for k in unit_kinds(name)]
    return out


def _marker(unit: Unit) -> Path:
    return cache_dir() / "built" / f"{unit[0]}.{unit[1]}"


def is_built(unit: Unit) -> bool:
    """True when this unit's kernels were compiled into this tree's cache on this machine (a unit
    that compiles nothing always is)."""
    return unit[0] in IMPORT_UNITS or _marker(unit).exists()


def mark_all_built() -> None:
    """Record that every unit of this tree is in the cache (`warmup --all`, the wheel's build)."""
    _marker(("all", "units")).parent.mkdir(parents=True, exist_ok=True)
    _marker(("all", "units")).touch()


def all_built() -> bool:
    """True when every unit of this tree was compiled into this cache (no numba import needed)."""
    return _marker(("all", "units")).exists()


def pending(units: Iterable[Unit]) -> list[Unit]:
    """The units not yet loaded in this process."""
    return [u for u in units if u not in _done]


def estimate_s(units: Iterable[Unit]) -> float:
    """Seconds a compile of these units takes (measured estimates), 0 for those already built."""
    return sum(ESTIMATE_S.get(u[0], 3.0) for u in units if not is_built(u))


def warm_up(units: Iterable[Unit] | None = None, report: Callable[[Unit, float, bool], None] | None = None) -> float:
    """Load (compiling where needed) the kernels of `units` (default: every unit already
    registered) not yet loaded in this process; return the seconds spent.  `report(unit,
    seconds, compiled)` is called after each unit."""
    if units is None:
        units = [(name, k) for name, (_, kinds) in list(_UNITS.items()) for k in kinds]
    t0 = time.perf_counter()
    for unit in pending(units):
        unit_kinds(unit[0])
        built = is_built(unit)
        t = time.perf_counter()
        _UNITS[unit[0]][0](unit[1])
        _done.add(unit)
        if not built:
            try:
                _marker(unit).parent.mkdir(parents=True, exist_ok=True)
                _marker(unit).touch()
            except OSError:
                pass
        if report is not None:
            report(unit, time.perf_counter() - t, not built)
    return time.perf_counter() - t0

