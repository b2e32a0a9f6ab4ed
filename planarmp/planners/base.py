"""The planner contract: Problem in, Result out; parameters declared; one registry by name."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .. import jsonable
from ..errors import PlannerError
from ..scenario.scene import Goal, Scenario, Scene
from ..spaces.base import Robot

if TYPE_CHECKING:
    from ..validity.batch import BatchChecker


@dataclass
class Problem:
    """One planning query: a robot in a scene, a start configuration and one goal."""

    scene: Scene
    robot: Robot
    start: np.ndarray
    goal: Goal
    name: str = "problem"
    goal_index: int = 0
    checker: BatchChecker | None = None
    #: single-state checkers made for this problem (`single_checker`); `run` sums their counts
    single_checkers: list = field(default_factory=list, repr=False)

    def __post_init__(self):
        self.start = np.asarray(self.start, float)
        if self.checker is None:
            from ..validity.batch import BatchChecker
            self.checker = BatchChecker(self.robot, self.scene)

    def single_checker(self, kind: str = "compiled"):
        """A new one-state-at-a-time checker, counted with the problem's batch checker:
        'compiled' (numba; OMPL's callbacks and sequential planners) or 'fcl' (python-fcl)."""
        if kind == "compiled":
            from ..validity.state import StateChecker
            chk = StateChecker(self.robot, self.scene)
        elif kind == "fcl":
            from ..validity.fcl_checker import FclChecker
            chk = FclChecker(self.robot, self.scene)
        else:
            raise PlannerError(f"unknown checker {kind!r} (known: {', '.join(CHECKERS)})")
        self.single_checkers.append(chk)
        return chk

    def check_counts(self) -> tuple[int, int]:
        """(state evaluations, motion checks) so far, over every checker of this problem: the one
        place where `collision_checks` and `motion_checks` are counted for every planner."""
        chks = [self.checker, *self.single_checkers]
        return sum(c.state_checks for c in chks), sum(c.motion_checks for c in chks)

    @classmethod
    def from_scenario(cls, sc: Scenario, goal_index: int = 0) -> "Problem":
        return cls(sc.scene, sc.robot, sc.start, sc.goals[goal_index], sc.name, goal_index)


@dataclass
class Result:
    """What a planner returns.  `states` (k, dim) in radians for angles; empty on failure."""

    planner: str
    success: bool
    states: np.ndarray
    time_s: float = 0.0
    path_length: float = math.nan
    stats: dict[str, Any] = field(default_factory=dict)
    reason: str | None = None
    controls: np.ndarray | None = None
    durations: np.ndarray | None = None
    seed: int | None = None
    goal_index: int = 0
    #: roadmap or tree for plotting: {"vertices": (V, dim), "edges": (E, 2) int}; not serialised
    graph: dict[str, np.ndarray] | None = None
    #: the scenario planned in (set by `planarmp.plan`; needed by `plot` and `animate`)
    scenario: Scenario | None = None
    #: car-like cars: poses along the true motion (the curves between `states`), cusps included
    dense_states: np.ndarray | None = None
    #: car-like cars with drive limits: what the car drives (`planarmp.trajectory.Trajectory`)
    trajectory: Any = None

    def _scenario(self) -> Scenario:
        if self.scenario is None:
            raise PlannerError("this result does not know its scenario: set result.scenario, or plan with "
                               "planarmp.plan(...)")
        return self.scenario

    def _repr_png_(self) -> bytes | None:
        """The path on its scene, for notebooks (None when the result does not know its scene)."""
        if self.scenario is None:
            return None
        from ..viz import png_of_result
        return png_of_result(self)

    def make_trajectory(self, dt: float = 0.05):
        """The time-stamped trajectory along this path (a car-like car with drive limits), kept
        in `self.trajectory`; TrajectoryError (one line) for any other robot."""
        from ..trajectory import trajectory
        sc = self._scenario()
        if not self.success:
            raise PlannerError("no path: a failed plan has no trajectory")
        t0 = time.perf_counter()
        if self.trajectory is None or not self.trajectory.drives(self.states, dt):  # else the planner's own,
            self.trajectory = trajectory(sc.robot, sc.scene, self.states, dt=dt)  # its time in the planner's
        self.stats["trajectory_s"] = time.perf_counter() - t0
        return self.trajectory

    def plot(self, ax=None):
        """Draw the scene, the robot at the start and the goal and ghosted along the path on `ax`
        (a new figure when None); returns the axes."""
        import matplotlib.pyplot as plt

        from ..viz import draw_result
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 6))
        draw_result(ax, self._scenario(), self)
        return ax

    def animate(self, path: str) -> str:
        """Write an MP4 (or GIF, by the suffix) of the robot moving along the path; returns the
        file written (a GIF beside it when MP4 encoding is unavailable)."""
        from ..viz import animate_result
        return animate_result(self._scenario(), self, path)

    @classmethod
    def failure(cls, planner: str, reason: str, **kw) -> "Result":
        return cls(planner=planner, success=False, states=np.zeros((0, 0)), reason=reason, **kw)

    def to_json(self) -> dict:
        out = {
            "goal_index": self.goal_index,
            "planner": self.planner,
            "seed": self.seed,
            "success": bool(self.success),
            "time_s": float(self.time_s),
            "path_length": float(self.path_length) if self.success else None,
            "states": np.asarray(self.states).tolist() if self.success else [],
            "controls": None if self.controls is None or not self.success else np.asarray(self.controls).tolist(),
            "durations": None if self.durations is None or not self.success else np.asarray(self.durations).tolist(),
            "stats": jsonable.plain(self.stats),
        }
        if self.dense_states is not None and self.success:
            out["dense_states"] = np.asarray(self.dense_states).tolist()
        if self.trajectory is not None and self.success:
            out["trajectory"] = self.trajectory.to_json()
        if not self.success:
            out["reason"] = self.reason or "failed"
        return out


@dataclass(frozen=True)
class Param:
    """A declared planner parameter: name, type, default, meaning (with units)."""

    name: str
    type: type
    default: Any
    help: str
    choices: tuple | None = None
    #: valid range: lo (exclusive with lo_open) .. hi; None: unbounded on that side
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False

    def range_text(self) -> str:
        """The valid range as an interval, e.g. '(0, inf)' or '[1, 1000000]'; '' when any."""
        if self.lo is None and self.hi is None:
            return ""
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{'(' if self.lo_open or self.lo is None else '['}{lo}, {hi}{')' if self.hi is None else ']'}"

    def convert(self, value: Any, where: str = "") -> Any:
        """Coerce a TOML value or a command-line string to the declared type."""
        t = self.type
        try:
            if isinstance(value, str):
                if t is bool:
                    low = value.strip().lower()
                    if low not in ("true", "false", "1", "0", "yes", "no"):
                        raise ValueError
                    value = low in ("true", "1", "yes")
                elif t is int:
                    value = int(value)
                elif t is float:
                    value = float(value)
            elif t is float and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = float(value)
            if t is int and isinstance(value, float) and value.is_integer():
                value = int(value)
            if not isinstance(value, t) or (t is not bool and isinstance(value, bool)):
                raise ValueError
        except ValueError:
            raise PlannerError(f"{where}parameter {self.name!r} expects {t.__name__}, got {value!r}") from None
        if t is float and not math.isfinite(value):
            raise PlannerError(f"{where}parameter {self.name!r} must be finite, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise PlannerError(f"{where}parameter {self.name!r} must be one of {list(self.choices)}, got {value!r}")
        if t in (int, float):
            low_bad = self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo)
            if low_bad or (self.hi is not None and value > self.hi):
                raise PlannerError(f"{where}parameter {self.name!r} must be in {self.range_text()}, got {value!r}")
        return value


SolveFn = Callable[..., Result]

#: the single-state checkers a planner can run on (`checker` parameter of OMPL's planners)
CHECKERS = ("compiled", "fcl")
CHECKER_PARAM = Param("checker", str, "compiled", "collision checker of the callbacks: compiled (numba kernels, "
                      "the same as the hand-written planners') or fcl (python-fcl)", choices=CHECKERS)

#: parameters every planner accepts; handled by `run`
COMMON_PARAMS = (
    Param("simplify", bool, False, "shortcut the returned path (every shortcut motion-checked)"),
)


#: a tree planner's default extension step, as a fraction of the space's extent in the robot's
#: metric: OMPL's rule for its planners' range (`ompl::tools::SelfConfig`), so both sides agree
DEFAULT_RANGE = 0.2


def extension_step(problem: Problem, step: float, step_deg: float = 0.0, unset: float | None = None) -> float:
    """A tree planner's extension step in the robot's metric: `step` when given (> 0), else
    radians(step_deg) for the arm, else `unset` when given (OMPL's planners: 0, which lets OMPL
    apply the same rule itself), else DEFAULT_RANGE times the space's extent."""
    if step > 0:
        return step
    if problem.robot.metric_in_radians and step_deg > 0:
        return math.radians(step_deg)
    if unset is not None:
        return unset
    return DEFAULT_RANGE * problem.robot.extent(problem.scene.bounds)


@dataclass(frozen=True)
class PlannerSpec:
    name: str
    robots: tuple[str, ...]
    params: tuple[Param, ...]
    solve: SolveFn
    description: str
    #: scenario tables whose shared keys this planner also reads (e.g. ompl:PRM reads [planner.prm])
    families: tuple[str, ...] = ()
    #: car-like steerings this planner refuses, with the reason
    refuses: dict = field(default_factory=dict)
    #: the compiled kernel units it calls (`compiled.units_for` adds the checker every run uses)
    kernels: tuple[str, ...] = ()
    #: the same seed gives the same path in one process (OMPL's planners: only in a fresh process,
    #: their RNG being process-global)
    deterministic: bool = True
    #: its solve returns to Python when asked to stop; False for OMPL's C++ loops, whose time
    #: limit planarmp holds from outside (`planners.bounded`)
    interruptible: bool = True
    #: check(values): raises PlannerError (one line) for a combination of values the planner
    #: cannot run, before any work starts
    check: Callable[[dict], None] | None = None

    @property
    def all_params(self) -> tuple[Param, ...]:
        return self.params + COMMON_PARAMS

    def param(self, name: str) -> Param | None:
        return next((p for p in self.all_params if p.name == name), None)


def lattice_search_failure(name: str, heap, expansions: int, max_expansions: int, deadline: float, stats: dict,
                           graph: dict) -> Result:
    """The failed Result of a lattice search (needle-lattice, hybrid-astar): with an empty open
    list inside the budget every reachable cell was searched, else the budget ran out."""
    import time
    if not heap and expansions <= max_expansions and time.perf_counter() <= deadline:
        why = "the lattice search exhausted every reachable cell: the goal is unreachable at this resolution"
    else:
        why = f"search budget exhausted after {expansions} expansions"
    return Result.failure(name, why, stats=stats, graph=graph)


def tree_graph(states, parent) -> dict:
    """{"vertices", "edges"} of a search tree given as states and parent indices (-1: root first)."""
    return {"vertices": np.array(states), "edges": np.c_[parent[1:], np.arange(1, len(states))].astype(int)}


def with_closest(problem: Problem, vertices: np.ndarray, why: str, stats: dict) -> str:
    """A failed single tree's reason, with its closest approach to the goal (kept in stats as
    `closest_to_goal`, in the robot's metric): a distance that stops shrinking as the tree grows
    says the goal lies beyond a passage the tree does not find, which more time rarely fixes."""
    d = float(np.min(problem.robot.distance(vertices, problem.goal.state[None])))
    stats["closest_to_goal"] = d
    return f"{why}; its closest node is {d:.3g} {problem.robot.metric_unit} from the goal"
