"""The one request path: `prepare` resolves a request (scenario, planner, parameters, seed, time
limit, goals) with every check made before anything runs; `run` solves one problem (kernels
loaded outside the timer, the path shortcut on request) and `verify` re-checks every returned
path independently: a path that fails is reported as a failure.  The CLI, `planarmp.plan`,
`planarmp bench` and the web app all come in through `prepare`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import PlannerError
from ..jit.compiled import units_for, warm_up
from .base import PlannerSpec, Problem, Result
from .registry import check_robot, check_run_settings, check_tables, get, resolve_params

if TYPE_CHECKING:
    from ..scenario.scene import Scenario


@dataclass(frozen=True)
class PlanRequest:
    """A checked request: run it goal by goal (`run_goal`) or all at once (`run_all`)."""

    scenario: Scenario
    spec: PlannerSpec
    params: dict[str, Any] = field(default_factory=dict)  # the caller's values, over the scenario's tables
    seed: int = 0
    time_limit: float = 30.0
    goals: tuple[int, ...] = (0,)

    @property
    def units(self) -> list:
        """The compiled kernel units the runs load before their timers start."""
        return kernel_units(self.spec, self.scenario.robot)

    def problem(self, goal: int) -> Problem:
        return Problem.from_scenario(self.scenario, goal)

    def run_goal(self, goal: int) -> Result:
        res = run(self.problem(goal), self.spec.name, seed=self.seed, time_limit=self.time_limit,
                  params=self.params, scenario_params=self.scenario.planner_params)
        res.scenario = self.scenario
        return res

    def run_all(self) -> list[Result]:
        return [self.run_goal(g) for g in self.goals]


def prepare(scenario: Scenario | str, planner: str, *, params: dict[str, Any] | None = None, seed: int = 0,
            time_limit: float = 30.0, goal: int | None = None, where: str = "") -> PlanRequest:
    """Resolve and check a request; `goal` None means every goal.  Raises a one-line
    PlannerError (or ScenarioError) naming what is wrong; `where` prefixes the settings' errors
    (e.g. the CLI's flag names)."""
    from ..scenario.scene import as_scenario
    sc = as_scenario(scenario)
    check_tables(sc.planner_params, f"{sc.source}: ")
    spec = get(planner)
    seed, time_limit = check_run_settings(seed, time_limit, where)
    check_robot(spec, sc.robot)
    params = dict(params or {})
    _check_values(spec, sc.robot, resolve_params(spec, sc.planner_params, params))
    if goal is None:
        goals = tuple(range(len(sc.goals)))
    else:
        if isinstance(goal, bool) or not isinstance(goal, (int, np.integer)) or not 0 <= int(goal) < len(sc.goals):
            raise PlannerError(f"goal {goal!r} out of range ({sc.name} has {len(sc.goals)} goals)")
        goals = (int(goal),)
    return PlanRequest(sc, spec, params, seed, time_limit, goals)


def _check_values(spec: PlannerSpec, robot, vals: dict[str, Any]) -> None:
    if vals.get("simplify") and robot.kind == "needle":
        raise PlannerError("simplify is not available for the needle (its paths are control sequences)")
    if spec.check is not None:
        try:
            spec.check(vals)
        except PlannerError as exc:
            raise PlannerError(f"{spec.name}: {exc}") from None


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
    _check_values(spec, problem.robot, vals)
    simplify = vals.pop("simplify")
    load_s = warm_up(kernel_units(spec, problem.robot))  # outside the timer, for every planner alike
    res, (n, m), solve_s = _solve(spec, problem, float(time_limit), int(seed), vals)
    if res.success and simplify:
        from .shortcut import shortcut
        n0, m0 = problem.check_counts()
        t0 = time.perf_counter()
        res.states = shortcut(problem, res.states, np.random.default_rng(seed))
        solve_s += time.perf_counter() - t0
        n1, m1 = problem.check_counts()
        n, m = n + n1 - n0, m + m1 - m0
    res.time_s = solve_s
    res.planner, res.seed, res.goal_index = planner, seed, problem.goal_index
    res.stats["collision_checks"], res.stats["motion_checks"] = n, m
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


def _solve(spec: PlannerSpec, problem: Problem, time_limit: float, seed: int,
           vals: dict[str, Any]) -> tuple[Result, tuple[int, int], float]:
    """The planner's solve: (result, (state checks, motion checks) it made, seconds).  A planner
    that cannot be interrupted runs under `bounded.call_bounded`: one that does not return in
    time gives a failed result saying so."""
    def solve():
        n0, m0 = problem.check_counts()
        res = spec.solve(problem, time_limit=time_limit, seed=seed, **vals)
        n1, m1 = problem.check_counts()  # counted where it ran (a child process, maybe)
        return res, (n1 - n0, m1 - m0)
    if spec.interruptible:
        t0 = time.perf_counter()
        res, counts = solve()
        return res, counts, time.perf_counter() - t0
    from . import bounded
    t0 = time.perf_counter()
    try:
        (res, counts), seconds = bounded.call_bounded(solve, time_limit)
    except bounded.Overrun:
        res = Result.failure(spec.name, bounded.overrun_reason(spec.name, time_limit), stats={"overrun": True})
        return res, (0, 0), time.perf_counter() - t0
    return res, counts, seconds


def path_length(robot, res: Result) -> float:
    """Arc length for control paths (the needle), else the metric length of the straight edges."""
    if res.controls is not None:
        return float(robot.v * np.sum(res.durations))
    return robot.path_length(res.states)


def verify(problem: Problem, res: Result) -> tuple[bool, str]:
    """Independent of the planner: endpoints, goal, every state and every motion (certified)."""
    from ..validity.batch import BatchChecker
    Q = np.asarray(res.states, float)
    robot = problem.robot
    if Q.ndim != 2 or len(Q) < 1 or Q.shape[1] != robot.dim:
        return False, "empty or malformed path"
    if robot.distance(Q[0], problem.start) > 1e-6 * max(1.0, float(np.abs(problem.start).max())):
        return False, "path does not begin at the start"
    if not problem.goal.reached(robot, Q[-1]):
        return False, "path does not end in the goal"
    chk = BatchChecker(robot, problem.scene)  # a fresh checker: does not disturb the planner's counts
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
