"""planarmp: motion planning for planar robots, OMPL and hand-written planners under one contract."""
from .errors import GridError, IKError, InvalidStartError, PlanarmpError, PlannerError, ScenarioError
from .jit import target as _target  # noqa: F401  (numba's compile target, before anything imports numba)

__version__ = "0.1.0"
__all__ = ["PlanarmpError", "ScenarioError", "InvalidStartError", "IKError", "PlannerError", "GridError", "plan",
           "bench", "load_bench", "Scenario"]


def plan(scenario, planner: str = "prm", *, seed: int = 0, goal: int = 0, time_limit: float = 30.0,
         trajectory: bool | None = None, dt: float = 0.05, **params):
    """Plan one goal of a scenario (a shipped name, a path, TOML text or a loaded Scenario) with a
    named planner, as `planarmp plan` does: the scenario's own [planner.*] tables apply, `params`
    override them; the path is verified before it is returned.  The Result can draw itself
    (`result.plot()`, `result.animate("path.mp4")`).  `trajectory`: also make `result.trajectory`
    (samples every `dt` s); None: when the robot is a car-like car with drive limits; True for any
    other robot is a one-line error.  `time_limit` is in seconds (a planner that does not return
    within it plus max(1 s, 10%) is stopped and reported failed); `seed` an integer in
    [0, 2^32 - 1].  Raises ScenarioError for a bad scenario and PlannerError for a bad planner,
    parameter, seed, time limit or goal, each one line naming what is wrong; a plan that fails is
    a Result with `success` False and a `reason`."""
    from .planners.pipeline import prepare
    req = prepare(scenario, planner, params=params, seed=seed, time_limit=time_limit, goal=goal)
    if trajectory is None:
        trajectory = getattr(req.scenario.robot, "limits", None) is not None
    if trajectory:
        from .trajectory.build import check_drivable
        check_drivable(req.scenario.robot, dt)
    res = req.run_goal(req.goals[0])
    if trajectory and res.success:
        res.make_trajectory(dt=dt)
    return res


def load_bench(directory: str):
    """A `planarmp bench` directory's runs as a pandas DataFrame; see `planarmp.bench.frame.load_bench`."""
    from .bench.frame import load_bench as _load
    return _load(directory)


def __getattr__(name: str):
    if name == "bench":  # the callable package: planarmp.bench(scenarios, planners, ...) -> DataFrame
        import importlib
        return importlib.import_module(".bench", __name__)
    if name == "Scenario":
        from .scenario.scene import Scenario
        return Scenario
    raise AttributeError(f"module 'planarmp' has no attribute {name!r}")
