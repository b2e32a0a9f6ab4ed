"""Planners by name: registration, their parameters and the checks of a run's settings.

Running a planner (`prepare`, `run`, `verify`) is `pipeline`'s job.
"""
from __future__ import annotations

import importlib
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PlannerError
from .base import PlannerSpec

_REGISTRY: dict[str, PlannerSpec] = {}
_loaded = False
_discovered = False


_REGISTERS = re.compile(r"^@?register\(", re.M)


def planner_modules() -> list[str]:
    """This package's modules that register planners: those whose source has a line starting
    `register(` or `@register(`, found by reading rather than importing (importing every module
    would load kernel modules that register nothing).  OMPL's discovered planners load on their
    own (`_load`)."""
    here = Path(__file__).parent
    return sorted(p.stem for p in here.glob("*.py")
                  if p.stem != "ompl_discovered" and _REGISTERS.search(p.read_text(encoding="utf-8")))


def register(name: str, robots, params=(), description: str = "", families=(), refuses=None, kernels=(),
             deterministic: bool = True, interruptible: bool | None = None, check=None):
    """Decorator: register `solve(problem, *, time_limit, seed, **params) -> Result` as `name`.
    `refuses`: {steering: reason} for car-like steerings the planner cannot serve; `kernels`:
    the compiled kernel units it calls (see `planarmp.jit.compiled`), loaded before its timer;
    `interruptible`: whether its solve returns when its time is up (default: unless it runs in
    OMPL, kernel unit "ompl"), else planarmp stops it from outside; `check(values)`: raises
    PlannerError for a combination of parameter values it cannot run."""
    from ..jit.compiled import check_unit_entry
    for entry in kernels:
        check_unit_entry(entry)

    def deco(fn):
        stops = ("ompl" not in kernels) if interruptible is None else bool(interruptible)
        _REGISTRY[name] = PlannerSpec(name, tuple(robots), tuple(params), fn, description, tuple(families),
                                      dict(refuses or {}), tuple(kernels), bool(deterministic), stops, check)
        return fn
    return deco


def _load(discovered: bool = False):
    """Import the built-in planner modules, then the modules named in PLANARMP_PLUGINS
    (comma-separated), which register planners of their own with `register`; with `discovered`,
    also every planner of the installed OMPL not declared by them (the binding's import and its
    planners' settings: a run of a declared planner does without)."""
    global _loaded, _discovered
    if not _loaded:
        _loaded = True
        for mod in planner_modules():
            importlib.import_module(f"{__package__}.{mod}")
        for mod in filter(None, (m.strip() for m in os.environ.get("PLANARMP_PLUGINS", "").split(","))):
            try:
                importlib.import_module(mod)
            except Exception as exc:  # a broken plugin of any kind: one line, not a traceback
                first = (str(exc).splitlines() or [""])[0]
                raise PlannerError(f"PLANARMP_PLUGINS: cannot import {mod!r}: {type(exc).__name__}: {first}") from None
    if discovered and not _discovered:
        _discovered = True
        importlib.import_module(f"{__package__}.ompl_discovered")


def planners() -> dict[str, PlannerSpec]:
    _load(discovered=True)
    return dict(sorted(_REGISTRY.items()))


def known(name: str) -> bool:
    """True when `name` is a registered planner (discovering OMPL's only when it is no declared one)."""
    _load()
    if name not in _REGISTRY:
        _load(discovered=True)
    return name in _REGISTRY


def get(name: str) -> PlannerSpec:
    if not known(name):
        raise PlannerError(f"unknown planner {name!r} (known: {', '.join(sorted(_REGISTRY))})")
    return _REGISTRY[name]


def _family_readers(planner: str) -> list[PlannerSpec]:
    """The planners reading `planner`'s table as a family (only declared planners name families)."""
    _load()
    return [s for s in _REGISTRY.values() if planner in s.families]


def validate_params(planner: str, table: dict[str, Any], family_ok: bool = False, where: str = "") -> dict[str, Any]:
    """Check that `planner` exists and every key is one of its parameters; return converted values.

    With `family_ok`, a key may also belong to a planner that reads this table as a family
    (e.g. [planner.prm] may hold keys for prm and ompl:PRM).
    """
    spec = get(planner)
    readers = [spec] + (_family_readers(planner) if family_ok else [])
    out = {}
    for k, v in table.items():
        p = next((s.param(k) for s in readers if s.param(k) is not None), None)
        if p is None:
            known = sorted({q.name for s in readers for q in s.all_params})
            raise PlannerError(f"{where}unknown parameter {k!r} for planner {planner!r} (known: {', '.join(known)})")
        out[k] = p.convert(v, where)
    return out


def check_tables(tables: dict[str, dict] | None, where: str = "") -> dict[str, dict[str, Any]]:
    """A scenario's [planner.NAME] tables checked against the registry (planner known, every key
    one of its parameters or of a planner reading the table as a family) and converted; errors
    are one line starting with `where` (e.g. "FILE: ")."""
    out = {}
    for pname, tbl in (tables or {}).items():
        if not known(pname):
            raise PlannerError(f"{where}planner.{pname}: unknown planner {pname!r} "
                               f"(known: {', '.join(sorted(_REGISTRY))})")
        out[pname] = validate_params(pname, tbl, family_ok=True, where=f"{where}planner.{pname}: ")
    return out


def resolve_params(spec: PlannerSpec, scenario_params: dict[str, dict] | None,
                   overrides: dict[str, Any] | None) -> dict[str, Any]:
    """Defaults <- scenario family tables (shared keys) <- the planner's own table <- overrides."""
    vals = {p.name: p.default for p in spec.all_params}
    scenario_params = scenario_params or {}
    for fam in spec.families:
        for k, v in scenario_params.get(fam, {}).items():
            if k in vals:
                vals[k] = spec.param(k).convert(v)
    for k, v in scenario_params.get(spec.name, {}).items():
        vals[k] = spec.param(k).convert(v)
    for k, v in (overrides or {}).items():
        p = spec.param(k)
        if p is None:
            raise PlannerError(f"unknown parameter {k!r} for planner {spec.name!r} "
                               f"(known: {', '.join(q.name for q in spec.all_params)})")
        vals[k] = p.convert(v)
    return vals


#: seeds are unsigned 32-bit integers (OMPL's and numpy's common range)
MAX_SEED = 2**32 - 1
#: the longest time limit accepted [s] (11.6 days; far below where OMPL's clock would overflow)
MAX_TIME_LIMIT = 1e6


def check_run_settings(seed, time_limit, where: str = "") -> tuple[int, float]:
    """(seed, time limit) checked: an integer seed in [0, 2^32 - 1], a finite time limit in
    (0, 1e6] seconds; otherwise one-line PlannerError."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= MAX_SEED:
        raise PlannerError(f"{where}seed must be an integer in [0, {MAX_SEED}], got {seed!r}")
    try:
        t = float(time_limit)
    except (TypeError, ValueError):
        raise PlannerError(f"{where}time limit must be a number of seconds, got {time_limit!r}") from None
    if not (0 < t <= MAX_TIME_LIMIT):
        raise PlannerError(f"{where}time limit must be in (0, {MAX_TIME_LIMIT:g}] seconds, got {time_limit!r}")
    return int(seed), t


def robot_label(robot) -> str:
    """How an error names a robot: 'arm', 'car', 'needle', or 'car-like car (steering = ...)'."""
    if robot.kind == "carlike":
        return f"car-like car (steering = {robot.steering!r})"
    return robot.kind


def check_robot(spec: PlannerSpec, robot) -> None:
    """One-line PlannerError unless `spec` plans for `robot` (car-like cars: for its steering)."""
    if robot.kind not in spec.robots:
        if robot.kind in spec.refuses:
            raise PlannerError(f"planner {spec.name!r} does not plan for the {robot_label(robot)}: "
                               f"{spec.refuses[robot.kind]}")
        why = ""
        if robot.kind == "carlike" and "car" in spec.robots:
            why = "; it moves the car's body freely, which a car-like car cannot (it never slides sideways)"
        kinds = ", ".join("car-like car" if k == "carlike" else k for k in spec.robots)
        raise PlannerError(f"planner {spec.name!r} does not plan for the {robot_label(robot)}{why} "
                           f"(it plans for: {kinds})")
    if robot.kind == "carlike" and robot.steering in spec.refuses:
        raise PlannerError(f"planner {spec.name!r} refuses steering = {robot.steering!r}: "
                           f"{spec.refuses[robot.steering]}")
