"""Workspaces, convex obstacles and scenario files (TOML, format version 1).

`load_scenario` validates a file completely: every problem raises a ScenarioError (or a
subclass) whose message names the file, the key or obstacle, and the reason.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry as geo
from ..errors import IKError, InvalidStartError, ScenarioError
from ..spaces import Arm, Car, CarLike, Needle, Robot, wrap
from ..spaces.car import STEERING
from .polygons import convex_parts, drop_flat, polyline, simple_ccw

FORMAT_VERSION = 1
IK_SEED = 20240601  # IK is seeded independently of planners: every planner gets the same problem


@dataclass(frozen=True)
class Scene:
    """Axis-aligned workspace bounds ((xmin, xmax), (ymin, ymax)) and obstacles.

    `obstacles` are convex CCW polygons, what the kernels read: a non-convex obstacle is stored
    as its convex parts, a polyline wall (`segments`) as its segments (two-vertex parts).
    `outlines` are the obstacles as the user gave them (polygons CCW, polylines in order),
    `names` their names, `closed[i]` False for a polyline, and `part_of[i]` the obstacle that
    part i belongs to.
    """

    bounds: tuple[tuple[float, float], tuple[float, float]]
    obstacles: tuple[np.ndarray, ...] = ()
    part_names: tuple[str, ...] = ()
    outlines: tuple[np.ndarray, ...] = ()
    names: tuple[str, ...] = ()
    part_of: tuple[int, ...] = ()
    closed: tuple[bool, ...] = ()

    @classmethod
    def build(cls, bounds, obstacles=(), names=None) -> "Scene":
        """A scene of simple polygons (convex or not); ValueError names a bad polygon."""
        (x0, x1), (y0, y1) = [(float(a), float(b)) for a, b in bounds]
        if not all(map(math.isfinite, (x0, x1, y0, y1))) or not (x0 < x1 and y0 < y1):
            raise ScenarioError(f"invalid workspace bounds {bounds!r}")
        if max(abs(x0), abs(x1), abs(y0), abs(y1)) > geo.MAX_COORD:
            raise ScenarioError(f"workspace bounds must lie within +-{geo.MAX_COORD:g}, got {bounds!r}")
        outlines = [simple_ccw(p) for p in obstacles]
        names = list(names) if names is not None else [f"obstacle {i}" for i in range(len(outlines))]
        return cls.from_outlines(((x0, x1), (y0, y1)), outlines, names)

    @classmethod
    def from_outlines(cls, bounds, outlines, names, closed=None) -> "Scene":
        """A scene of checked simple CCW polygons, each split into its convex parts, and (where
        `closed[i]` is False) checked polylines, each split into its segments."""
        closed = [True] * len(outlines) if closed is None else [bool(c) for c in closed]
        parts, part_of = [], []
        for i, P in enumerate(outlines):
            pieces = convex_parts(P) if closed[i] else [np.array(P[j:j + 2], float) for j in range(len(P) - 1)]
            for Q in pieces:
                parts.append(Q)
                part_of.append(i)
        return cls(bounds, tuple(parts), tuple(names[i] for i in part_of), tuple(outlines), tuple(names),
                   tuple(part_of), tuple(closed))

    @property
    def size(self) -> float:
        """The larger side of the workspace (workspace units): the scale for tolerances."""
        (x0, x1), (y0, y1) = self.bounds
        return max(x1 - x0, y1 - y0)


@dataclass
class Goal:
    """A goal configuration (arm, car) or a tip position with a tolerance (needle)."""

    state: np.ndarray | None = None
    position: np.ndarray | None = None
    tolerance: float = 0.0

    def reached(self, robot: Robot, q: np.ndarray) -> bool:
        """Within the tolerance, with a rounding slack relative to the coordinates' magnitude
        (1e-9 of it: a workspace of 1e5 units gets 1e-4, one of 10 units 1e-8)."""
        if self.position is not None:
            slack = 1e-9 * max(1.0, float(np.abs(self.position).max()), self.tolerance)
            return float(np.hypot(*(np.asarray(q)[:2] - self.position))) <= self.tolerance + slack
        slack = 1e-9 * max(1.0, float(np.abs(self.state).max()))
        return bool(robot.distance(np.asarray(q), self.state) <= max(self.tolerance, slack))


@dataclass(eq=False)
class Scenario:
    """A planning problem: the scene, the robot, its start and goals, planner defaults.  Load
    one (`load_scenario`), or build one in code (`Scenario.arm`, `Scenario.car`, `Scenario.needle`)."""

    name: str
    description: str
    source: str
    scene: Scene
    robot: Robot
    start: np.ndarray
    goals: list[Goal]
    planner_params: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: the TOML it was read from ("" when built otherwise)
    text: str = ""

    @staticmethod
    def arm(links, **kw) -> "Scenario":
        """An n-link planar arm: see `scenario_code.arm` for the arguments.  ScenarioError names
        the argument that is wrong."""
        return _built("arm", links, **kw)

    @staticmethod
    def car(**kw) -> "Scenario":
        """A car (rectangle, or any shape: one polygon or several; holonomic, Dubins or Reeds-Shepp): see
        `scenario_code.car`.  ScenarioError names the argument that is wrong."""
        return _built("car", **kw)

    @staticmethod
    def needle(**kw) -> "Scenario":
        """A steerable needle: see `scenario_code.needle`.  ScenarioError names the argument."""
        return _built("needle", **kw)

    def to_toml(self) -> str:
        """The scenario as TOML: parsing it gives an equal scenario."""
        if not self.text:
            raise ScenarioError(f"{self.source}: this scenario was not made from TOML, so it has none to give")
        return self.text

    def __eq__(self, other) -> bool:
        """Scenarios are equal when they were made from the same TOML."""
        if not isinstance(other, Scenario):
            return NotImplemented
        return self is other or (bool(self.text) and self.text == other.text)

    __hash__ = None

    def _repr_png_(self) -> bytes:
        """The scene with the robot at its start and goals, for notebooks."""
        from ..viz import png_of_problem
        return png_of_problem(self)


def _built(kind: str, *args, **kw) -> Scenario:
    from . import code as scenario_code
    text = getattr(scenario_code, kind)(*args, **kw)
    try:
        return parse_scenario(text, f"Scenario.{kind}")
    except ScenarioError as exc:
        raise scenario_code.argument_error(exc, kind) from None


# ---------------------------------------------------------------------------------------------
class _Reader:
    """Typed access to a TOML table with errors that name the file and the key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, reason: str, cls=ScenarioError):
        raise cls(f"{self.source}: {where}: {reason}")

    def has(self, data, key: str, full: str, required: bool, what: str = "key") -> bool:
        """True when `key` is in `data`; a missing required one fails, naming `full`."""
        if key in data:
            return True
        if required:
            self.fail(full, f"missing required {what}")
        return False

    def table(self, data, key, where="", required=True) -> dict:
        full = f"{where}{key}"
        if not self.has(data, key, full, required, "table"):
            return {}
        v = data[key]
        if not isinstance(v, dict):
            self.fail(full, f"expected a table, got {type(v).__name__}")
        return v

    def keys(self, data: dict, allowed: set[str], where: str):
        for k in data:
            if k not in allowed:
                self.fail(f"{where}{k}" if where else k,
                          f"unknown key (allowed: {', '.join(sorted(allowed))})")

    def number(self, data, key, where, required=True, default=None, positive=False) -> float:
        full = f"{where}{key}"
        if not self.has(data, key, full, required):
            return default
        v = data[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(full, f"expected a number, got {type(v).__name__} {v!r}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(full, "must be finite (no NaN or inf)")
        if positive and v <= 0:
            self.fail(full, f"must be positive, got {v}")
        if abs(v) > geo.MAX_COORD:
            self.fail(full, f"must lie within +-{geo.MAX_COORD:g} (planarmp's magnitude limit), got {v:g}")
        return v

    def string(self, data, key, where, required=True, default=None) -> str:
        full = f"{where}{key}"
        if not self.has(data, key, full, required):
            return default
        v = data[key]
        if not isinstance(v, str):
            self.fail(full, f"expected a string, got {type(v).__name__}")
        return v

    def boolean(self, data, key, where, default: bool) -> bool:
        if key not in data:
            return default
        v = data[key]
        if not isinstance(v, bool):
            self.fail(f"{where}{key}", f"expected true or false, got {v!r}")
        return v

    def vector(self, data, key, where, n=None, required=True, min_len=None) -> np.ndarray:
        full = f"{where}{key}"
        if not self.has(data, key, full, required):
            return None
        v = data[key]
        if not isinstance(v, list) or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v):
            self.fail(full, f"expected a list of numbers, got {v!r}")
        if n is not None and len(v) != n:
            self.fail(full, f"expected {n} numbers, got {len(v)}")
        if min_len is not None and len(v) < min_len:
            self.fail(full, f"expected at least {min_len} numbers, got {len(v)}")
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)):
            self.fail(full, "must be finite (no NaN or inf)")
        if len(a) and np.abs(a).max() > geo.MAX_COORD:
            self.fail(full, f"must lie within +-{geo.MAX_COORD:g} (planarmp's magnitude limit)")
        return a


def shipped_scenarios() -> list[str]:
    """Names of the scenarios shipped as package data."""
    root = resources.files("planarmp") / "scenarios"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def resolve_scenario(ref: str | Path) -> tuple[str, str]:
    """-> (source label, TOML text) for a shipped name or a file path."""
    ref = str(ref)
    p = Path(ref)
    if p.suffix == ".toml" or "/" in ref or p.exists():
        try:
            return str(p), p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ScenarioError(f"{ref}: no such scenario file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"{ref}: cannot read: {exc}") from None
    names = shipped_scenarios()
    if ref not in names:
        raise ScenarioError(f"{ref}: unknown scenario (shipped: {', '.join(names)}; or give a path to a .toml file)")
    return ref, (resources.files("planarmp") / "scenarios" / f"{ref}.toml").read_text(encoding="utf-8")


def load_scenario(ref: str | Path) -> Scenario:
    """A shipped scenario by name, a TOML file by path, or TOML text itself."""
    if isinstance(ref, str) and "\n" in ref:  # no name or path holds a line break
        return parse_scenario(ref, "<text>")
    source, text = resolve_scenario(ref)
    return parse_scenario(text, source)


def parse_scenario(text: str, source: str = "<string>", *, max_vertices: int | None = None) -> Scenario:
    """The scenario in TOML `text`; `source` names it in errors.  `max_vertices`: refuse more
    obstacle vertices than this in all (a server's cap on what one request may make it check)."""
    rd = _Reader(source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: malformed TOML: {exc}") from None
    rd.keys(data, {"format", "name", "description", "workspace", "obstacle", "robot", "start", "goal", "planner"}, "")
    if "format" not in data:
        rd.fail("format", "missing required key (format = 1)")
    if data["format"] != FORMAT_VERSION or isinstance(data["format"], bool):
        rd.fail("format", f"unsupported format {data['format']!r} (this version reads format = 1)")
    name = rd.string(data, "name", "")
    if not name.strip():
        rd.fail("name", "must not be empty")
    description = rd.string(data, "description", "", required=False, default="")

    ws = rd.table(data, "workspace")
    rd.keys(ws, {"bounds"}, "workspace.")
    b = ws.get("bounds")
    if (not isinstance(b, list) or len(b) != 2 or any(not isinstance(r, list) or len(r) != 2 for r in b)
            or any(isinstance(x, bool) or not isinstance(x, (int, float)) for r in b for x in r)):
        rd.fail("workspace.bounds", f"expected [[xmin, xmax], [ymin, ymax]], got {b!r}")
    bounds = np.asarray(b, float)
    if not np.all(np.isfinite(bounds)):
        rd.fail("workspace.bounds", "must be finite (no NaN or inf)")
    if np.abs(bounds).max() > geo.MAX_COORD:
        rd.fail("workspace.bounds", f"must lie within +-{geo.MAX_COORD:g} (planarmp's magnitude limit)")
    for axis, (lo, hi) in zip("xy", bounds):
        if not lo < hi:
            rd.fail("workspace.bounds", f"{axis} bounds are inverted or empty: [{lo}, {hi}]")

    obstacles, names, closed = [], [], []
    raw_obs = data.get("obstacle", [])
    if not isinstance(raw_obs, list):
        rd.fail("obstacle", "expected an array of tables [[obstacle]]")
    if max_vertices is not None:
        total = sum(len(v) for ob in raw_obs if isinstance(ob, dict)
                    for v in (ob.get("vertices"), ob.get("segments")) if isinstance(v, list))
        if total > max_vertices:
            rd.fail("obstacle", f"{total} vertices in all, more than the {max_vertices} allowed here")
    for i, ob in enumerate(raw_obs):
        label = f"obstacle {i}"
        if not isinstance(ob, dict):
            rd.fail(label, "expected a table")
        if isinstance(ob.get("name"), str):
            label = f"obstacle {i} ({ob['name']!r})"
        rd.keys(ob, {"name", "vertices", "segments"}, f"{label} ")
        oname = rd.string(ob, "name", f"{label} ", required=False, default=f"obstacle {i}")
        if ("vertices" in ob) == ("segments" in ob):
            rd.fail(label, "give exactly one of vertices (a polygon) or segments (a polyline wall)")
        key = "vertices" if "vertices" in ob else "segments"
        verts = ob[key]
        if (not isinstance(verts, list) or any(not isinstance(v, list) or len(v) != 2 for v in verts)
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for v in verts for x in v)):
            rd.fail(f"{label} {key}", "expected a list of [x, y] pairs")
        try:
            P = simple_ccw(verts) if key == "vertices" else polyline(verts)
        except ValueError as exc:
            rd.fail(f"{label} {key}", str(exc))
        obstacles.append(P)
        names.append(oname)
        closed.append(key == "vertices")
    try:
        scene = Scene.from_outlines(((bounds[0, 0], bounds[0, 1]), (bounds[1, 0], bounds[1, 1])), obstacles, names,
                                    closed)
    except ValueError as exc:  # a split that cannot be made exact (never expected): say so, in one line
        rd.fail("obstacle", f"cannot split a non-convex obstacle into convex parts: {exc}")

    rob = rd.table(data, "robot")
    rtype = rob.get("type")
    if "type" not in rob:
        stray = [k for k in rob if k in ("kind", "robot", "name", "model")]
        if stray:
            rd.fail(f"robot.{stray[0]}", "unknown key; robot.type is missing (arm, car or needle)")
        rd.fail("robot.type", "missing required key (arm, car or needle)")
    if rtype not in ("arm", "car", "needle"):
        rd.fail("robot.type", f"unknown robot type {rtype!r} (known: arm, car, needle)")
    if rtype == "arm":
        robot, start, goals = _parse_arm(rd, data, rob, scene)
    elif rtype == "car":
        robot, start, goals = _parse_car(rd, data, rob, scene)
    else:
        robot, start, goals = _parse_needle(rd, data, rob, scene)

    params = _parse_planner_tables(rd, data)
    return Scenario(name, description, source, scene, robot, start, goals, params, text)


def _goal_tables(rd, data):
    gl = data.get("goal")
    if gl is None:
        rd.fail("goal", "missing: give at least one [[goal]]")
    if not isinstance(gl, list) or not gl or any(not isinstance(g, dict) for g in gl):
        rd.fail("goal", "expected one or more [[goal]] tables")
    return gl


def _checker(robot, scene):
    from ..validity.reference import ReferenceChecker
    return ReferenceChecker(robot, scene)  # numpy only: loading a scenario compiles nothing


def _check_state(rd, chk, q, where):
    (x0, x1), (y0, y1) = chk.scene.bounds
    P = chk.robot.bound_points(q[None])[0]
    if np.any(P[:, 0] < x0) or np.any(P[:, 0] > x1) or np.any(P[:, 1] < y0) or np.any(P[:, 1] > y1):
        rd.fail(where, "is outside the workspace bounds", InvalidStartError)
    if not chk.is_valid(q):
        hit = _first_hit(chk, q)
        rd.fail(where, f"is in collision with {hit}", InvalidStartError)


def _first_hit(chk, q):
    idx = np.flatnonzero(chk.obstacle_hits(q[None])[0])
    if len(idx):
        return repr(chk.scene.part_names[idx[0]])
    return "itself (two links that are not neighbours touch)" if chk.self_hits(q[None])[0] else "an obstacle"


#: smallest body dimension accepted, relative to the workspace's size: below it a body is
#: smaller than the checkers' certification margin (1e-6 of the workspace)
MIN_RELATIVE_SIZE = 1e-5


def _check_sizes(rd, scene, sizes: dict[str, float]) -> None:
    """Every robot dimension at least MIN_RELATIVE_SIZE of the workspace (the relative half of
    planarmp's magnitude limit; the absolute half is geometry.MAX_COORD)."""
    least = MIN_RELATIVE_SIZE * scene.size
    for where, v in sizes.items():
        if v < least:
            rd.fail(where, f"{v:g} is below {MIN_RELATIVE_SIZE:g} of the workspace's size ({least:g}): too small "
                           f"to check against a workspace this large")


def _parse_arm(rd, data, rob, scene):
    rd.keys(rob, {"type", "base", "link_lengths", "self_collision"}, "robot.")
    base = rd.vector(rob, "base", "robot.", n=2, required=False)
    base = np.zeros(2) if base is None else base
    L = rd.vector(rob, "link_lengths", "robot.", min_len=2)
    if np.any(L <= 0):
        rd.fail("robot.link_lengths", "every link length must be positive")
    _check_sizes(rd, scene, {"robot.link_lengths": float(L.min())})
    (x0, x1), (y0, y1) = scene.bounds
    if not (x0 <= base[0] <= x1 and y0 <= base[1] <= y1):
        rd.fail("robot.base", "is outside the workspace bounds")
    robot = Arm(L, base, self_collision=rd.boolean(rob, "self_collision", "robot.", False))
    chk = _checker(robot, scene)

    def config(tbl, where):
        if not isinstance(tbl, dict):
            rd.fail(where, "expected a table")
        rd.keys(tbl, {"end_effector", "joints_deg"}, f"{where}.")
        if ("end_effector" in tbl) == ("joints_deg" in tbl):
            rd.fail(where, "give exactly one of end_effector or joints_deg")
        if "joints_deg" in tbl:
            q = wrap(np.radians(rd.vector(tbl, "joints_deg", f"{where}.", n=robot.dim)))
            _check_state(rd, chk, q, f"{where}.joints_deg")
            return q
        target = rd.vector(tbl, "end_effector", f"{where}.", n=2)
        if not (x0 <= target[0] <= x1 and y0 <= target[1] <= y1):
            rd.fail(f"{where}.end_effector", "is outside the workspace bounds", InvalidStartError)
        try:
            return robot.ik(target, chk.is_valid, np.random.default_rng(IK_SEED))
        except IKError as exc:
            rd.fail(f"{where}.end_effector", str(exc), IKError)

    start = config(rd.table(data, "start"), "start")
    goals = [Goal(state=config(g, f"goal {i}")) for i, g in enumerate(_goal_tables(rd, data))]
    return robot, start, goals


def _pose(rd, tbl, where):
    p = rd.vector(tbl, "pose", f"{where}.", n=3)
    return np.array([p[0], p[1], wrap(math.radians(p[2]))])


def _parse_car(rd, data, rob, scene):
    rd.keys(rob, {"type", "length", "width", "steering", "turning_radius", "pose_point", "wheelbase", "limits",
                  "shape", "shapes"}, "robot.")
    steering = rd.string(rob, "steering", "robot.", required=False, default="holonomic")
    if steering not in STEERING:
        rd.fail("robot.steering", f"must be one of {', '.join(repr(x) for x in STEERING)}, got {steering!r}")
    body = _car_shape(rd, rob)
    shape = {} if body is None else {body[0]: body[1]}
    if body is not None:
        V = np.vstack([body[1]] if body[0] == "shape" else body[1])
        length, width, pose_point = float(np.ptp(V[:, 0])), float(np.ptp(V[:, 1])), 0.0
    else:
        length = rd.number(rob, "length", "robot.", positive=True)
        width = rd.number(rob, "width", "robot.", positive=True)
        pose_point = rd.number(rob, "pose_point", "robot.", required=False, default=0.0)
        if not -length / 2 <= pose_point <= length / 2:
            rd.fail("robot.pose_point", f"must lie on the body's long axis, in [{-length / 2:g}, {length / 2:g}] "
                                        f"(from the centre, forward positive), got {pose_point:g}")
    if steering == "holonomic":
        for key in ("wheelbase", "limits"):
            if key in rob:
                rd.fail(f"robot.{key}", "only for a car-like car (steering = \"dubins\" or \"reeds-shepp\")")
        if "turning_radius" in rob:
            rd.fail("robot.turning_radius", "only for steering = \"dubins\" or \"reeds-shepp\" (a holonomic car "
                                            "turns in place)")
        robot = Car(length, width, pose_point, **shape)
    else:
        if "turning_radius" not in rob:
            rd.fail("robot.turning_radius", f"missing required key (steering = {steering!r} needs it)")
        R = rd.number(rob, "turning_radius", "robot.", positive=True)
        _check_sizes(rd, scene, {"robot.turning_radius": R})
        robot = CarLike(length, width, steering, R, pose_point, limits=_drive_limits(rd, rob, length), **shape)
    _check_sizes(rd, scene, {"robot.length": robot.length, "robot.width": robot.width})
    chk = _checker(robot, scene)
    st = rd.table(data, "start")
    rd.keys(st, {"pose"}, "start.")
    start = _pose(rd, st, "start")
    _check_state(rd, chk, start, "start.pose")
    goals = []
    for i, g in enumerate(_goal_tables(rd, data)):
        rd.keys(g, {"pose"}, f"goal {i}.")
        q = _pose(rd, g, f"goal {i}")
        _check_state(rd, chk, q, f"goal {i}.pose")
        goals.append(Goal(state=q))
    return robot, start, goals


def _car_shape(rd, rob):
    """The car's body: ("shape", polygon) or ("shapes", [polygon, ...]) in the pose's frame
    (x forward, the origin at the pose; simple polygons, convex or not), or None for the
    rectangle of `length` and `width`."""
    given = [k for k in ("shape", "shapes") if k in rob]
    if not given:
        return None
    if len(given) == 2:
        rd.fail("robot.shapes", "give either shape (one polygon) or shapes (several), not both")
    key = given[0]
    for other in ("length", "width", "pose_point"):
        if other in rob:
            rd.fail(f"robot.{other}", f"give either {key} (the body in the pose's frame) or length and width")

    def polygon(verts, where):
        if (not isinstance(verts, list) or any(not isinstance(v, list) or len(v) != 2 for v in verts)
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for v in verts for x in v)):
            rd.fail(where, "expected a list of [x, y] pairs")
        try:
            return drop_flat(simple_ccw(verts))
        except ValueError as exc:
            rd.fail(where, str(exc))
    if key == "shape":
        out = [polygon(rob["shape"], "robot.shape")]
    else:
        polys = rob["shapes"]
        if not isinstance(polys, list) or not polys:
            rd.fail("robot.shapes", "expected a non-empty list of polygons (each a list of [x, y] pairs)")
        out = [polygon(P, f"robot.shapes[{i}]") for i, P in enumerate(polys)]
    for i, P in enumerate(out):
        try:
            convex_parts(P)
        except ValueError as exc:
            rd.fail("robot.shape" if key == "shape" else f"robot.shapes[{i}]", str(exc))
    return (key, out[0]) if key == "shape" else (key, out)


def _drive_limits(rd, rob, length: float):
    """A car-like car's `wheelbase` and `[robot.limits]` table, or None when it gives neither."""
    from ..spaces.limits import DriveLimits
    if "wheelbase" not in rob and "limits" not in rob:
        return None
    if "wheelbase" not in rob:
        rd.fail("robot.wheelbase", "missing required key ([robot.limits] needs the wheelbase)")
    if "limits" not in rob:
        rd.fail("robot.limits", "missing required table (speed, accel, steer_rate; a wheelbase alone drives nothing)")
    lim = rd.table(rob, "limits", "robot.")
    rd.keys(lim, {"speed", "accel", "steer_rate", "reverse_speed", "jerk"}, "robot.limits.")
    vals = {k: rd.number(lim, k, "robot.limits.", required=k in ("speed", "accel", "steer_rate"), positive=True)
            for k in ("speed", "accel", "steer_rate", "reverse_speed", "jerk")}
    wheelbase = rd.number(rob, "wheelbase", "robot.", positive=True)
    if wheelbase > length:
        rd.fail("robot.wheelbase", f"must not exceed the car's length ({length:g}), got {wheelbase:g}")
    return DriveLimits(wheelbase, **vals)


def _parse_needle(rd, data, rob, scene):
    rd.keys(rob, {"type", "length", "width", "wheel_radius", "speed", "turn_rates_deg"}, "robot.")
    rates = rd.vector(rob, "turn_rates_deg", "robot.", min_len=1)
    robot = Needle(rd.number(rob, "length", "robot.", positive=True), rd.number(rob, "width", "robot.", positive=True),
                   rd.number(rob, "wheel_radius", "robot.", positive=True),
                   rd.number(rob, "speed", "robot.", positive=True),
                   np.radians(rates))
    _check_sizes(rd, scene, {"robot.length": robot.length, "robot.width": robot.width,
                             "robot.wheel_radius": robot.wheel_radius})
    chk = _checker(robot, scene)
    st = rd.table(data, "start")
    rd.keys(st, {"pose"}, "start.")
    start = _pose(rd, st, "start")
    _check_state(rd, chk, start, "start.pose")
    goals = []
    (x0, x1), (y0, y1) = scene.bounds
    for i, g in enumerate(_goal_tables(rd, data)):
        rd.keys(g, {"position", "tolerance"}, f"goal {i}.")
        p = rd.vector(g, "position", f"goal {i}.", n=2)
        tol = rd.number(g, "tolerance", f"goal {i}.", required=False, default=1.0, positive=True)
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            rd.fail(f"goal {i}.position", "is outside the workspace bounds", InvalidStartError)
        for P, nm in zip(scene.obstacles, scene.part_names):
            d, _ = geo.point_polygon_signed_distance(p[None], P)
            if d[0] < -tol:
                rd.fail(f"goal {i}.position", f"the whole goal disc (radius {tol}) lies inside {nm!r}",
                        InvalidStartError)
        goals.append(Goal(position=p, tolerance=tol))
    return robot, start, goals


def _parse_planner_tables(rd, data) -> dict[str, dict[str, Any]]:
    """The [planner.NAME] tables as they are (tables of scalars): which planners exist and what
    they accept is the planners' business (`planners.registry.check_tables`)."""
    pl = data.get("planner", {})
    if not isinstance(pl, dict):
        rd.fail("planner", "expected tables [planner.NAME]")
    out = {}
    for pname, tbl in pl.items():
        if not isinstance(tbl, dict):
            rd.fail(f"planner.{pname}", "expected a table of parameters")
        for k, v in tbl.items():
            if isinstance(v, (dict, list)):
                rd.fail(f"planner.{pname}.{k}", "expected a single value")
        out[pname] = dict(tbl)
    return out


def as_scenario(scenario: Scenario | str) -> Scenario:
    """A loaded Scenario, a shipped name, a path to a TOML file, or TOML text."""
    if isinstance(scenario, Scenario):
        return scenario
    text = str(scenario)
    if "\n" in text or "=" in text:  # no name or path holds either
        return parse_scenario(text, "<text>")
    return load_scenario(text)
