"""Planner registry by name, parameter resolution, and the one `run` every caller uses.

`run` times the planner, optionally shortcuts the path, and re-verifies every returned path
with the certified numpy checker: a path that fails verification is reported as a failure.
"""
from __future__ import annotations

import importlib
import os
import time
from typing import Any

import numpy as np

from .._compiled import units_for, warm_up
from ..errors import PlannerError
from .base import PlannerSpec, Problem, Result

_REGISTRY: dict[str, PlannerSpec] = {}
_MODULES = ("prm", "rrt", "ompl_geometric", "potential_field", "ompl_control", "needle_rrt", "needle_lattice",
            "hybrid_astar", "ompl_discovered")
_loaded = False


def register(name: str, robots, params=(), description: str = "", families=(), refuses=None, kernels=(),
             deterministic: bool = True):
    """Decorator: register `solve(problem, *, time_limit, seed, **params) -> Result` as `name`.
    `refuses`: {steering: reason} for car-like steerings the planner cannot serve; `kernels`:
    the compiled kernel units it calls (see `planarmp._compiled`), loaded before its timer."""
    def deco(fn):
        _REGISTRY[name] = PlannerSpec(name, tuple(robots), tuple(params), fn, description, tuple(families),
                                      dict(refuses or {}), tuple(kernels), bool(deterministic))
        return fn
    return deco


def _load():
    """Import the built-in planner modules, then the modules named in PLANARMP_PLUGINS
    (comma-separated), which register planners of their own with `register`."""
    global _loaded
    if not _loaded:
        _loaded = True
        for mod in _MODULES:  # ompl_discovered last: every planner of the installed OMPL not declared yet
            importlib.import_module(f"{__package__}.{mod}")
        for mod in filter(None, (m.strip() for m in os.environ.get("PLANARMP_PLUGINS", "").split(","))):
            try:
                importlib.import_module(mod)
            except Exception as exc:  # a broken plugin of any kind: one line, not a traceback
                first = (str(exc).splitlines() or [""])[0]
                raise PlannerError(f"PLANARMP_PLUGINS: cannot import {mod!r}: {type(exc).__name__}: {first}") from None


def planners() -> dict[str, PlannerSpec]:
    _load()
    return dict(sorted(_REGISTRY.items()))


def get(name: str) -> PlannerSpec:
    _load()
    if name not in _REGISTRY:
        raise PlannerError(f"unknown planner {name!r} (known: {', '.join(sorted(_REGISTRY))})")
    return _REGISTRY[name]


def validate_params(planner: str, table: dict[str, Any], family_ok: bool = False, where: str = "") -> dict[str, Any]:
    """Check that `planner` exists and every key is one of its parameters; return converted values.

    With `family_ok`, a key may also belong to a planner that reads this table as a family
    (e.g. [planner.prm] may hold keys for prm and ompl:PRM).
    """
    spec = get(planner)
    readers = [spec] + ([s for s in planners().values() if planner in s.families] if family_ok else [])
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
        if pname not in planners():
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


def kernel_units(spec: PlannerSpec, robot) -> list:
    """The compiled kernel units a run of `spec` on `robot` loads before its timer starts."""
    return units_for(spec.kernels, robot.kind)


def run(problem: Problem, planner: str, *, seed: int = 0, time_limit: float = 30.0,
        params: dict[str, Any] | None = None, scenario_params: dict[str, dict] | None = None) -> Result:
    """Solve `problem` with the named planner; the result is verified before it is returned."""
    spec = get(planner)
    check_robot(spec, problem.robot)
    seed, time_limit = check_run_settings(seed, time_limit)
    vals = resolve_params(spec, check_tables(scenario_params, "scenario "), params)
    simplify = vals.pop("simplify")
    if simplify and problem.robot.kind == "needle":
        raise PlannerError("simplify is not available for the needle (its paths are control sequences)")
    load_s = warm_up(kernel_units(spec, problem.robot))  # outside the timer, for every planner alike
    n0, m0 = problem.check_counts()
    t0 = time.perf_counter()
    res = spec.solve(problem, time_limit=float(time_limit), seed=int(seed), **vals)
    if res.success and simplify:
        from .shortcut import shortcut
        res.states = shortcut(problem, res.states, np.random.default_rng(seed))
    res.time_s = time.perf_counter() - t0
    res.planner, res.seed, res.goal_index = planner, seed, problem.goal_index
    n1, m1 = problem.check_counts()
    res.stats["collision_checks"], res.stats["motion_checks"] = n1 - n0, m1 - m0
    res.stats["load_s"] = load_s
    res.stats["params"] = {k: v for k, v in vals.items()}
    if res.success:
        ok, why = verify(problem, res)
        if not ok:
            res.success, res.reason = False, f"returned path failed verification: {why}"
            res.states = np.zeros((0, problem.robot.dim))
        else:
            res.path_length = path_length(problem.robot, res)
            if problem.robot.kind == "carlike":  # the true motion, for anyone to re-check
                res.dense_states = problem.robot.dense(res.states, 0.01 * problem.scene.size, np.radians(3.0))
                res.stats["cusps"] = problem.robot.cusps(res.states)
    return res


def path_length(robot, res: Result) -> float:
    """Arc length for control paths (the needle), else the metric length of the straight edges."""
    if res.controls is not None:
        return float(robot.v * np.sum(res.durations))
    return robot.path_length(res.states)


def verify(problem: Problem, res: Result) -> tuple[bool, str]:
    """Independent of the planner: endpoints, goal, every state and every motion (certified)."""
    from ..validity.batch import NumpyChecker
    Q = np.asarray(res.states, float)
    robot = problem.robot
    if Q.ndim != 2 or len(Q) < 1 or Q.shape[1] != robot.dim:
        return False, "empty or malformed path"
    if robot.distance(Q[0], problem.start) > 1e-6 * max(1.0, float(np.abs(problem.start).max())):
        return False, "path does not begin at the start"
    if not problem.goal.reached(robot, Q[-1]):
        return False, "path does not end in the goal"
    chk = NumpyChecker(robot, problem.scene)  # a fresh checker: does not disturb the planner's counts
    if not chk.valid_mask(Q).all():
        return False, "a state is in collision or out of bounds"
    if res.controls is not None:
        from .needle_common import arcs_valid, controls_reproduce
        if not controls_reproduce(robot, Q, res.controls, res.durations):
            return False, "controls and durations do not reproduce the states"
        if not arcs_valid(chk, Q[:-1], np.asarray(res.controls)[:, 1], np.asarray(res.durations)).all():
            return False, "an arc between states collides"
    elif len(Q) > 1 and not chk.motions_valid(Q[:-1], Q[1:]).all():
        return False, "a motion between states collides"
    return True, ""
