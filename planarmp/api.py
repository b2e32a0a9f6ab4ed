"""One call from Python: `planarmp.plan(scenario, planner=..., seed=..., **params) -> Result`."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .scene import Scenario


def plan(scenario: Scenario | str, planner: str = "prm", *, seed: int = 0, goal: int = 0,
         time_limit: float = 30.0, trajectory: bool | None = None, dt: float = 0.05, **params: Any):
    """Plan one goal of a scenario with a named planner, as `planarmp plan` does: the scenario's
    own [planner.*] tables apply, `params` override them; the path is verified before it is
    returned.  The Result can draw itself (`result.plot()`, `result.animate("path.mp4")`).
    `trajectory`: also make `result.trajectory` (samples every `dt` s); None: when the robot is
    a car-like car with drive limits; True for any other robot is a one-line error.
    `time_limit` is in seconds (a planner that does not return within it plus max(1 s, 10%) is
    stopped and reported failed); `seed` an integer in [0, 2^32 - 1].  Raises ScenarioError for a
    bad scenario and PlannerError for a bad planner, parameter, seed, time limit or goal, each one
    line naming what is wrong; a plan that fails is a Result with `success` False and a `reason`."""
    from .planners.pipeline import prepare
    req = prepare(scenario, planner, params=params, seed=seed, time_limit=time_limit, goal=goal)
    robot = req.scenario.robot
    if trajectory is None:
        trajectory = getattr(robot, "limits", None) is not None
    if trajectory:
        from .trajectory.build import check_drivable
        check_drivable(robot, dt)
    res = req.run_goal(req.goals[0])
    if trajectory and res.success:
        res.make_trajectory(dt=dt)
    return res
