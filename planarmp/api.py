"""One call from Python: `planarmp.plan(scenario, planner=..., seed=..., **params) -> Result`."""
from __future__ import annotations

from typing import Any

from .scene import Scenario, load_scenario, parse_scenario


def as_scenario(scenario: "Scenario | str") -> Scenario:
    """A loaded Scenario, a shipped name, a path to a TOML file, or TOML text."""
    if isinstance(scenario, Scenario):
        return scenario
    text = str(scenario)
    if "\n" in text or "=" in text:  # no name or path holds either
        return parse_scenario(text, "<text>")
    return load_scenario(text)


def plan(scenario: "Scenario | str", planner: str = "prm", *, seed: int = 0, goal: int = 0,
         time_limit: float = 30.0, **params: Any):
    """Plan one goal of a scenario with a named planner, as `planarmp plan` does: the scenario's
    own [planner.*] tables apply, `params` override them; the path is verified before it is
    returned.  The Result can draw itself (`result.plot()`, `result.animate("path.mp4")`)."""
    from .errors import PlannerError
    from .planners import Problem, run
    from .planners.registry import check_tables
    sc = as_scenario(scenario)
    check_tables(sc.planner_params, f"{sc.source}: ")
    if not 0 <= int(goal) < len(sc.goals):
        raise PlannerError(f"goal {goal} out of range ({sc.name} has {len(sc.goals)} goals)")
    res = run(Problem.from_scenario(sc, int(goal)), planner, seed=int(seed), time_limit=float(time_limit),
              params=params, scenario_params=sc.planner_params)
    res.scenario = sc
    return res
