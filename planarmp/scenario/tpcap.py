"""TPCAP parking cases (`CaseN.csv`, the Trajectory Planning Competition for Automated Parking)
as planarmp scenarios.

A case is one CSV row: start x, y, heading (rad), goal x, y, heading, the obstacle count n, n
vertex counts, then every obstacle's vertices as x, y pairs.  Poses are the rear axle's middle.
TPCAP's car: wheelbase 2.8, front overhang 0.96, rear overhang 0.929, width 1.942, steering at
most 0.75 rad; so length 4.689, the rear axle 1.4155 behind the centre (`pose_point`), turning
radius 2.8 / tan 0.75, forward and reverse (Reeds-Shepp); |v| <= 2.5 m/s, |a| <= 1 m/s^2,
|steering rate| <= 0.5 rad/s (`[robot.limits]`).  The workspace is drawn as TPCAP's own
reader draws it: the poses' bounding box grown by 8 m.

Real cases are messy, and the importer says what it changed: a case far from the origin (cases
13-15 sit near 4e9 to 9e9) is moved to a local frame with the start at the origin, computed in
decimal so that no precision is lost; consecutive repeated vertices (and a closing copy of the
first) are dropped; a vertex on the line through its neighbours is dropped; slivers (1 cm thick
obstacles) are kept: they are obstacles.
"""
from __future__ import annotations

import math
import os
from decimal import Decimal, InvalidOperation

import numpy as np

from ..errors import ScenarioError
from .polygons import drop_flat

WHEELBASE, FRONT_OVERHANG, REAR_OVERHANG, WIDTH, MAX_STEER = 2.8, 0.96, 0.929, 1.942, 0.75
LENGTH = FRONT_OVERHANG + WHEELBASE + REAR_OVERHANG
#: the rear axle's middle, from the body's centre (forward positive)
POSE_POINT = -(LENGTH / 2 - REAR_OVERHANG)
TURNING_RADIUS = WHEELBASE / math.tan(MAX_STEER)
#: TPCAP's drive limits: |v| [m/s], |a| [m/s^2], |steering rate| [rad/s]
SPEED, ACCEL, STEER_RATE = 2.5, 1.0, 0.5
MARGIN = 8.0
#: coordinates beyond this magnitude move the case to a local frame
LOCAL_FRAME_ABOVE = 1e6


def _numbers(text: str, where: str) -> list[Decimal]:
    rows = [r for r in text.replace("\r", "").split("\n") if r.strip()]
    if len(rows) != 1:
        raise ScenarioError(f"{where}: expected one CSV row, got {len(rows)}")
    out = []
    for i, cell in enumerate(rows[0].split(",")):
        try:
            v = Decimal(cell.strip())
        except InvalidOperation:
            raise ScenarioError(f"{where}: value {i + 1} is not a number: {cell.strip()!r}") from None
        if not v.is_finite():
            raise ScenarioError(f"{where}: value {i + 1} is not finite: {cell.strip()!r}")
        out.append(v)
    return out


def _clean(P: np.ndarray, tol: float) -> tuple[np.ndarray, int, int]:
    """P without consecutive repeats (closing copy included) and without collinear middle vertices."""
    repeats = 0
    pts = []
    for p in P:
        if pts and np.hypot(*(p - pts[-1])) <= tol:
            repeats += 1
            continue
        pts.append(p)
    while len(pts) > 1 and np.hypot(*(pts[0] - pts[-1])) <= tol:
        pts.pop()
        repeats += 1
    P = np.array(pts)
    Q = drop_flat(P) if len(P) > 3 else P
    return Q, repeats, len(P) - len(Q)


def read_case(text: str, where: str = "<case>") -> tuple[dict, str]:
    """Parse a TPCAP case: ({start, goal, bounds, obstacles, offset}, a one-line report)."""
    v = _numbers(text, where)
    if len(v) < 7:
        raise ScenarioError(f"{where}: too short: {len(v)} values, a case needs at least 7 (two poses and a count)")
    n = v[6]
    if n != n.to_integral_value() or n < 0:
        raise ScenarioError(f"{where}: the obstacle count (value 7) must be a non-negative integer, got {n}")
    n = int(n)
    if len(v) < 7 + n:
        raise ScenarioError(f"{where}: {n} obstacles need {n} vertex counts after value 7, the row ends first")
    counts = v[7:7 + n]
    for i, c in enumerate(counts):
        if c != c.to_integral_value() or c < 3:
            raise ScenarioError(f"{where}: obstacle {i}'s vertex count must be an integer >= 3, got {c}")
    counts = [int(c) for c in counts]
    want = 7 + n + 2 * sum(counts)
    if len(v) != want:
        raise ScenarioError(f"{where}: the vertex counts say {want} values, the row has {len(v)}")
    xs = [v[0], v[3]] + v[7 + n::2]
    ys = [v[1], v[4]] + v[8 + n::2]
    big = max(abs(x) for x in xs + ys) > LOCAL_FRAME_ABOVE
    ox, oy = (v[0], v[1]) if big else (Decimal(0), Decimal(0))
    start = [float(v[0] - ox), float(v[1] - oy), float(v[2])]
    goal = [float(v[3] - ox), float(v[4] - oy), float(v[5])]
    obstacles, k = [], 7 + n
    repeats = collinear = 0
    for c in counts:
        P = np.array([[float(v[k + 2 * j] - ox), float(v[k + 2 * j + 1] - oy)] for j in range(c)])
        k += 2 * c
        scale = max(float(np.ptp(P, axis=0).max()), 1.0)
        P, r, cl = _clean(P, 1e-9 * scale)
        repeats, collinear = repeats + r, collinear + cl
        obstacles.append(P)
    x0, x1 = min(start[0], goal[0]) - MARGIN, max(start[0], goal[0]) + MARGIN
    y0, y1 = min(start[1], goal[1]) - MARGIN, max(start[1], goal[1]) + MARGIN
    notes = [f"{n} obstacles"]
    if big:
        notes.append(f"moved to a local frame: the start ({v[0]}, {v[1]}) is the origin")
    if repeats:
        notes.append(f"dropped {repeats} repeated vertices")
    if collinear:
        notes.append(f"dropped {collinear} collinear vertices")
    return ({"start": start, "goal": goal, "bounds": [[x0, x1], [y0, y1]], "obstacles": obstacles,
             "offset": (str(ox), str(oy)) if big else None}, "; ".join(notes))


def _num(x: float) -> str:
    return repr(float(x))


def to_toml(case: dict, name: str, source: str) -> str:
    """The scenario text of a parsed case."""
    desc = f"TPCAP parking case {source}: rear-axle poses, TPCAP's car, Reeds-Shepp"
    if case["offset"] is not None:
        desc += f"; local frame: add ({case['offset'][0]}, {case['offset'][1]}) for the case's own coordinates"
    (x0, x1), (y0, y1) = case["bounds"]
    lines = ["format = 1", f'name = "{name}"', f'description = "{desc}"', "", "[workspace]",
             f"bounds = [[{_num(x0)}, {_num(x1)}], [{_num(y0)}, {_num(y1)}]]", ""]
    for i, P in enumerate(case["obstacles"]):
        pts = ", ".join(f"[{_num(x)}, {_num(y)}]" for x, y in P)
        lines += ["[[obstacle]]", f'name = "obstacle {i}"', f"vertices = [{pts}]", ""]
    lines += ["[robot]", 'type = "car"', f"length = {_num(LENGTH)}", f"width = {_num(WIDTH)}",
              'steering = "reeds-shepp"', f"turning_radius = {_num(TURNING_RADIUS)}",
              f"pose_point = {_num(POSE_POINT)}", f"wheelbase = {_num(WHEELBASE)}", "",
              "[robot.limits]", f"speed = {_num(SPEED)}", f"accel = {_num(ACCEL)}", f"steer_rate = {_num(STEER_RATE)}",
              ""]
    s, g = case["start"], case["goal"]
    lines += ["[start]", f"pose = [{_num(s[0])}, {_num(s[1])}, {_num(math.degrees(s[2]))}]", "",
              "[[goal]]", f"pose = [{_num(g[0])}, {_num(g[1])}, {_num(math.degrees(g[2]))}]", ""]
    return "\n".join(lines)


def import_case(path: str) -> tuple[str, str]:
    """(scenario TOML, one-line report) for the TPCAP case file `path`; the scenario is
    checked by loading it (a start or goal in collision is an error naming the case)."""
    from .scene import parse_scenario
    if not os.path.isfile(path):
        raise ScenarioError(f"{path}: no such case file")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    case, report = read_case(text, path)
    name = os.path.splitext(os.path.basename(path))[0]
    toml = to_toml(case, name, os.path.basename(path))
    parse_scenario(toml, path)
    return toml, report
