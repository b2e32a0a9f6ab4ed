"""The TOML of scenarios built in Python (`Scenario.arm(...)`, `Scenario.car(...)`,
`Scenario.needle(...)` in `scene`): each builder here writes the scenario's TOML
(docs/scenario-format.md), which `scene` parses with the same parser as a file, so a scenario made
in code is checked exactly as one loaded from disk; `argument_error` names the builder's argument
(`links`, `obstacles[2]`, `goal[0]`) instead of the TOML key.  The TOML is kept:
`scenario.to_toml()` gives it back, and parsing it gives an equal scenario.
"""
from __future__ import annotations

import json
import math
import re
from typing import Any, Sequence

from ..errors import ScenarioError

Bounds = tuple[tuple[float, float], tuple[float, float]]


def _value(v: Any) -> str:
    """A TOML value: strings, booleans, numbers and (nested) arrays."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (int, float)) or hasattr(v, "__float__") and not hasattr(v, "__len__"):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(int(v)) if isinstance(v, int) else repr(f)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    try:
        return "[" + ", ".join(_value(x) for x in v) + "]"
    except TypeError:
        raise TypeError(f"cannot write {v!r} as a scenario value") from None


def _table(lines: list[str], header: str, items: dict) -> None:
    lines.append(header)
    lines += [f"{k} = {_value(v)}" for k, v in items.items() if v is not None]
    lines.append("")


#: TOML keys as the builders' arguments name them
_ARGS = [(r"^workspace\.bounds", "bounds"), (r"^robot\.link_lengths", "links"), (r"^robot\.base", "base"),
         (r"^robot\.self_collision", "self_collision"), (r"^obstacle (\d+)( \('[^']*'\))?", r"obstacles[\1]"),
         (r"^goal (\d+)", r"goal[\1]"), (r"^goal\b", "goal"), (r"^start", "start"), (r"^robot\.limits\.", "limits."),
         (r"^robot\.", ""), (r"^name$", "name")]


def _argument(key: str) -> str:
    for pattern, arg in _ARGS:
        if re.match(pattern, key):
            return re.sub(pattern, arg, key, count=1)
    return key


def argument_error(exc: ScenarioError, builder: str) -> ScenarioError:
    """A parse error of a builder's TOML (source `Scenario.<builder>`), in the builder's words."""
    source = f"Scenario.{builder}"
    msg, head = str(exc), f"{source}: "
    if msg.startswith(head) and ": " in msg[len(head):]:
        key, reason = msg[len(head):].split(": ", 1)
        return type(exc)(f"{source}(): argument {_argument(key)}: {reason}")
    return exc


def _common(lines: list[str], name: str, description: str, bounds: Bounds, obstacles: Sequence) -> None:
    lines += ["format = 1", f"name = {_value(name)}", f"description = {_value(description)}", ""]
    _table(lines, "[workspace]", {"bounds": [list(b) for b in bounds]})
    for i, ob in enumerate(obstacles or ()):
        if isinstance(ob, dict):
            unknown = set(ob) - {"vertices", "segments", "name"}
            if unknown:
                raise ScenarioError(f"Scenario(): argument obstacles[{i}]: unknown key {sorted(unknown)[0]!r} "
                                    f"(a vertex list, or {{'vertices' | 'segments': [...], 'name': ...}})")
            _table(lines, "[[obstacle]]", {k: ob[k] for k in ("name", "vertices", "segments") if k in ob})
        else:
            _table(lines, "[[obstacle]]", {"vertices": [list(p) for p in ob]})


def _goals(goal) -> list:
    return list(goal) if isinstance(goal, (list, tuple)) and goal and isinstance(goal[0], dict) else [goal]


def arm(links: Sequence[float], *, start: dict, goal, base: tuple[float, float] = (0.0, 0.0), obstacles=(),
        self_collision: bool = False, bounds: Bounds = ((-10, 10), (-10, 10)), name: str = "arm",
        description: str = ""):
    """An n-link planar arm (link lengths in workspace units) at `base`; `start` and each goal
    as the TOML tables are: {"joints_deg": [...]} or {"end_effector": [x, y]}; `goal` one such
    table or a list of them; `obstacles` vertex lists (any simple polygon) or {"segments": [...]}
    walls.  Returns the TOML."""
    lines: list[str] = []
    _common(lines, name, description, bounds, obstacles)
    _table(lines, "[robot]", {"type": "arm", "base": list(base), "link_lengths": list(links),
                              "self_collision": bool(self_collision)})
    _table(lines, "[start]", dict(start))
    for g in _goals(goal):
        _table(lines, "[[goal]]", dict(g))
    return "\n".join(lines)


def _pose(p, what: str) -> dict:
    if isinstance(p, dict):
        return dict(p)
    p = list(p)
    if len(p) != 3:
        raise ScenarioError(f"Scenario.car(): argument {what}: a pose is (x, y, theta_deg), got {p!r}")
    return {"pose": p}


def car(*, start, goal, length: float | None = None, width: float | None = None, shape=None, shapes=None,
        steering: str | None = None, turning_radius: float | None = None,
        pose_point: float | None = None, wheelbase: float | None = None, limits: dict | None = None, obstacles=(),
        bounds: Bounds = ((0, 10), (0, 10)), name: str = "car", description: str = ""):
    """A car: a rectangle (`length` x `width`, workspace units), a simple polygon `shape`
    ([[x, y], ...] in the pose's frame, x forward, convex or not) or a body of several polygons
    `shapes` ([polygon, ...]); holonomic (`steering` None), or
    "dubins" / "reeds-shepp" with `turning_radius`, optionally `wheelbase` and `limits`
    ({"speed", "accel", "steer_rate", ...}) for trajectories.  `start` and each goal: (x, y,
    theta_deg) or {"pose": [...]}; `goal` may be a list of them.  Returns the TOML."""
    lines: list[str] = []
    _common(lines, name, description, bounds, obstacles)
    _table(lines, "[robot]", {"type": "car", "length": length, "width": width,
                              "shape": None if shape is None else [list(p) for p in shape],
                              "shapes": None if shapes is None else [[list(p) for p in P] for P in shapes],
                              "steering": steering,
                              "turning_radius": turning_radius, "pose_point": pose_point, "wheelbase": wheelbase})
    if limits is not None:
        _table(lines, "[robot.limits]", dict(limits))
    _table(lines, "[start]", _pose(start, "start"))
    goals = goal if isinstance(goal, list) else [goal]
    for i, g in enumerate(goals):
        _table(lines, "[[goal]]", _pose(g, f"goal[{i}]"))
    return "\n".join(lines)


def needle(*, length: float, width: float, wheel_radius: float, speed: float, turn_rates_deg: Sequence[float],
           start, goal, obstacles=(), bounds: Bounds = ((0, 10), (0, 10)), name: str = "needle",
           description: str = ""):
    """A steerable needle (unicycle, forward only): `start` (x, y, theta_deg) or {"pose": ...};
    each goal {"position": [x, y], "tolerance": r}.  Returns the TOML."""
    lines: list[str] = []
    _common(lines, name, description, bounds, obstacles)
    _table(lines, "[robot]", {"type": "needle", "length": length, "width": width, "wheel_radius": wheel_radius,
                              "speed": speed, "turn_rates_deg": list(turn_rates_deg)})
    _table(lines, "[start]", _pose(start, "start"))
    for g in _goals(goal):
        _table(lines, "[[goal]]", dict(g))
    return "\n".join(lines)
