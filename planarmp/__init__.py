"""planarmp: motion planning for planar robots, OMPL and hand-written planners under one contract."""
from .errors import GridError, IKError, InvalidStartError, PlanarmpError, PlannerError, ScenarioError

__version__ = "0.1.0"
__all__ = ["PlanarmpError", "ScenarioError", "InvalidStartError", "IKError", "PlannerError", "GridError"]
