"""OMPL's control-based planners for the needle: RRT, KPIECE1, EST (ompl 2.0.1 cannot build SST
or PDST from Python).

Discrete turn rates are a rounded 1-D control; propagation and validity are compiled (or, with
`checker=fcl`, Python propagation and python-fcl), validity with a clearance margin of half a
propagation step's body sweep, so nothing is clipped between the checked step
ends; the returned controls are re-integrated exactly from the start.  Approximate solutions
are failures.
"""
from __future__ import annotations

import functools

import numpy as np

from .._lazy import lazy_module
from ..errors import PlannerError
from .base import CHECKER_PARAM, Param, Problem, Result
from .needle_common import control_result
from .ompl_errors import failures_as_results
from .registry import register as _register

#: the OMPL adapters, imported when a plan first needs them
O = lazy_module("planarmp.planners.ompl_binding")
#: OMPL's callbacks call the single-state checker; the binding loads before the timer ("ompl")
register = functools.partial(_register, kernels=("state-checker", "ompl"), deterministic=False)

_PARAMS = (
    CHECKER_PARAM,
    Param("step", float, 0.5, "propagation step (time units; the tip moves r*u_phi*step per step)",
          lo=0, lo_open=True, hi=1e6),
    Param("min_steps", int, 1, "fewest propagation steps per control", lo=1, hi=1_000_000),
    Param("max_steps", int, 10, "most propagation steps per control", lo=1, hi=1_000_000),
)


def _make(kind: str, settings: dict | None = None, projected: bool = False):
    """The solve of control planner `kind`; `settings`: its discovered setX/getX defaults, set
    from the parameters of the same (snake_case) names when they differ."""
    @failures_as_results(f"ompl-control:{kind}")
    def solve(problem: Problem, *, time_limit: float, seed: int, step: float, min_steps: int, max_steps: int,
              checker: str, goal_bias: float = 0.05, **values) -> Result:
        name = f"ompl-control:{kind}"
        if step <= 0 or min_steps < 1 or max_steps < min_steps:
            raise PlannerError(f"{name}: need step > 0 and 1 <= min_steps <= max_steps")
        reproducible = O.seed_ompl(seed)
        robot = problem.robot
        chk = problem.single_checker(checker)
        margin = 0.5 * float(robot.arc_sweep_bound(np.abs(robot.turn_rates).max(), step)) + chk.eps
        ss, si, goal, counters = O.control_setup(problem, chk, step, min_steps, max_steps, margin)
        if projected:
            O.register_plane_projection(si.getStateSpace(), robot, problem.scene)
        planner = O.control_planner(kind, si)
        if kind == "RRT":
            planner.setGoalBias(goal_bias)
        if settings:
            O.apply_settings(planner, settings, values)
        ss.setPlanner(planner)
        ptc = O.ob.plannerOrTerminationCondition(O.ptc_time(O.search_budget(time_limit)),
                                                 O.ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
        status = ss.solve(ptc)
        stats = {"propagations": counters["propagations"], "reproducible_seed": reproducible}
        try:
            graph = O.planner_data(robot, si, planner)
            stats["nodes"] = int(graph.pop("count"))
        except Exception:
            graph = None
        if not O.exact_solution(status):
            return Result.failure(name, f"no exact solution ({status}) within {time_limit:g} s", stats=stats,
                                  graph=graph)
        idx, durations = O.control_path(robot, ss)
        return control_result(name, problem, idx, durations, stats, graph)
    return solve


register("ompl-control:RRT", ("needle",),
         _PARAMS + (Param("goal_bias", float, 0.05, "probability of sampling the goal", lo=0, hi=1),),
         "OMPL control RRT over the discrete turn rates")(_make("RRT"))
register("ompl-control:KPIECE1", ("needle",), _PARAMS,
         "OMPL control KPIECE1 (default (x, y) projection)")(_make("KPIECE1"))
register("ompl-control:EST", ("needle",), _PARAMS, "OMPL control EST")(_make("EST"))
