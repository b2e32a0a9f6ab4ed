"""One exception family: the CLI prints the message of any PlanarmpError and exits with status 2."""


class PlanarmpError(Exception):
    """Base of every error planarmp raises on purpose (bad input, impossible request)."""


class ScenarioError(PlanarmpError):
    """A scenario file is malformed or describes an impossible problem."""


class InvalidStartError(ScenarioError):
    """The start (or a goal) is outside the workspace or in collision."""


class IKError(ScenarioError):
    """No collision-free inverse-kinematics solution exists (or none was found) for a target."""


class PlannerError(PlanarmpError):
    """Unknown planner, unknown parameter, or a parameter value of the wrong type."""


class OutputError(PlanarmpError):
    """An output file could not be created or written (a full disk, a read-only place)."""


class GridError(PlanarmpError):
    """A malformed grid map, or a blocked / out-of-grid start or goal."""
