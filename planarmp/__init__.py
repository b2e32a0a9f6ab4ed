"""planarmp: motion planning for planar robots, OMPL and hand-written planners under one contract."""
from . import _target  # noqa: F401  (numba's compile target, before anything imports numba)
from .errors import GridError, IKError, InvalidStartError, PlanarmpError, PlannerError, ScenarioError

__version__ = "0.1.0"
__all__ = ["PlanarmpError", "ScenarioError", "InvalidStartError", "IKError", "PlannerError", "GridError", "plan",
           "bench", "load_bench", "Scenario"]


def plan(scenario, planner: str = "prm", *, seed: int = 0, goal: int = 0, time_limit: float = 30.0, **params):
    """Plan one goal of a scenario (a shipped name, a path, TOML text or a loaded Scenario) with a
    named planner; see `planarmp.api.plan` (also `trajectory=`, `dt=` for car-like cars)."""
    from .api import plan as _plan
    return _plan(scenario, planner, seed=seed, goal=goal, time_limit=time_limit, **params)


def load_bench(directory: str):
    """A `planarmp bench` directory's runs as a pandas DataFrame; see `planarmp.bench.frame.load_bench`."""
    from .bench.frame import load_bench as _load
    return _load(directory)


def __getattr__(name: str):
    if name == "bench":  # the callable package: planarmp.bench(scenarios, planners, ...) -> DataFrame
        import importlib
        return importlib.import_module(".bench", __name__)
    if name == "Scenario":
        from .scene import Scenario
        return Scenario
    raise AttributeError(f"module 'planarmp' has no attribute {name!r}")
