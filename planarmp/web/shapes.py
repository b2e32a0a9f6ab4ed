"""What the browser draws, as plain JSON: a scene's bounds and obstacles, the robot's body at
given states (joint polylines for the arm, polygons for the rigid bodies), a path's animation
frames and a tree or roadmap projected on the workspace.  Every coordinate is in workspace
units; the page only scales and draws, it knows no kinematics."""
from __future__ import annotations

from typing import Any

import numpy as np

from ..scenario.scene import Scenario

#: most animation frames sent for one path (evenly subsampled beyond)
MAX_FRAMES = 400
#: most tree or roadmap edges sent for one result (the first ones, in order of growth)
MAX_EDGES = 20000


def _r(a) -> list:
    """Rounded to 1e-6 workspace units (smaller JSON; far below what a screen shows)."""
    return np.round(np.asarray(a, float), 6).tolist()


def _first(v):
    return None if v is None else v[0]


def bodies(robot, Q) -> list:
    """The robot's outline at each state of Q: an arm's joint polyline (base first) or a rigid
    body's polygon, both as lists of [x, y]."""
    Q = np.atleast_2d(np.asarray(Q, float))
    if len(Q) == 0:
        return []
    if robot.kind == "arm":
        return _r(robot.joints(Q))
    if body_kind(robot) == "polygons":  # several outlines: a list of polygons at each state
        parts = [_r(B) for B in robot.outlines_at(Q)]
        return [[p[i] for p in parts] for i in range(len(Q))]
    from ..viz import outlines
    return _r(outlines(robot, Q)[0])


def body_kind(robot) -> str:
    """How the page draws the robot: "polyline" (the arm), "polygon" or "polygons" (a rigid
    body of several outlines)."""
    if robot.kind == "arm":
        return "polyline"
    return "polygons" if len(getattr(getattr(robot, "rigid_body", None), "outlines", ())) > 1 else "polygon"


def fronts(robot, Q) -> list | None:
    """Where a rigid body's front is at each state (the middle of its foremost local x), so that
    the page can mark which way a car or needle points; None for the arm."""
    if robot.kind == "arm":
        return None
    Q = np.atleast_2d(np.asarray(Q, float))
    x = float(np.max(robot.local_corners[:, 0] if hasattr(robot, "local_corners") else robot.local_polygon[:, 0]))
    return _r(np.stack([Q[:, 0] + x * np.cos(Q[:, 2]), Q[:, 1] + x * np.sin(Q[:, 2])], 1))


def trace(robot, Q) -> list:
    """The workspace point a person follows along states Q (`viz.robot_trace`: end effector,
    or pose position, the needle's tip)."""
    from ..viz import robot_trace
    Q = np.atleast_2d(np.asarray(Q, float))
    return _r(robot_trace(robot, Q)) if len(Q) else []


def scene_json(sc: Scenario) -> dict[str, Any]:
    """Bounds, obstacles, the robot at the start and at each goal, and the robot's description."""
    robot = sc.robot
    (x0, x1), (y0, y1) = sc.scene.bounds
    goals = []
    for i, g in enumerate(sc.goals):
        if g.state is not None:
            goals.append({"index": i, "state": _r(g.state), "body": bodies(robot, g.state)[0],
                          "front": _first(fronts(robot, g.state)), "tolerance": float(g.tolerance)})
        else:
            goals.append({"index": i, "position": _r(g.position), "tolerance": float(g.tolerance)})
    return {
        "name": sc.name, "description": sc.description, "source": sc.source,
        "robot": {"kind": robot.kind, "body": body_kind(robot),
                  **{k: v for k, v in robot.describe().items() if k != "type"}},
        "bounds": [x0, x1, y0, y1],
        "obstacles": [{"name": n, "points": _r(P), "closed": c}
                      for n, P, c in zip(sc.scene.names, sc.scene.outlines, _closed(sc.scene))],
        "start": {"state": _r(sc.start), "body": bodies(robot, sc.start)[0], "front": _first(fronts(robot, sc.start))},
        "goals": goals,
    }


def _closed(scene) -> tuple[bool, ...]:
    return scene.closed or (True,) * len(scene.outlines)


def frames(sc: Scenario, res) -> np.ndarray:
    """States along a result's true motion for the animation: the car-like car's curves, the
    needle's arcs, else straight edges; at most MAX_FRAMES."""
    from ..viz import path_dense
    if not res.success or len(res.states) == 0:
        return np.zeros((0, sc.robot.dim))
    if getattr(res, "trajectory", None) is not None:  # evenly spaced in time: the page plays it in real time
        return trajectory_frames(res.trajectory)[0]
    D = np.asarray(res.dense_states) if res.dense_states is not None else path_dense(sc.robot, res, per_edge=12)
    if len(D) > MAX_FRAMES:
        D = D[np.linspace(0, len(D) - 1, MAX_FRAMES).round().astype(int)]
    return D


def trajectory_frames(traj) -> tuple[np.ndarray, np.ndarray]:
    """Poses and times of a trajectory at MAX_FRAMES even times from start to goal."""
    t = traj.column("t")
    ts = np.linspace(t[0], t[-1], MAX_FRAMES)
    return traj.at(ts, "x", "y", "theta"), ts


def graph_json(robot, graph: dict | None) -> dict[str, Any] | None:
    """A tree or roadmap in the workspace: each vertex at its trace point, each edge as the
    segment between its ends' points (for the arm: the end effector's tree)."""
    if not graph or len(graph.get("vertices", [])) == 0:
        return None
    V = np.asarray(graph["vertices"], float)
    E = np.asarray(graph.get("edges", np.zeros((0, 2))), int).reshape(-1, 2)
    P = np.asarray(trace(robot, V))
    shown = E[:MAX_EDGES]
    return {"vertices": len(V), "edges": len(E), "shown_edges": len(shown),
            "segments": np.round(np.concatenate([P[shown[:, 0]], P[shown[:, 1]]], 1), 6).tolist()}


def draw_json(sc: Scenario, res, graph: bool = True) -> dict[str, Any]:
    """What the page draws of a result: the robot's outline and front along its animation
    frames, the traced path, and (graph) its tree or roadmap."""
    D = frames(sc, res)
    out = {"frames": bodies(sc.robot, D), "fronts": fronts(sc.robot, D), "trace": trace(sc.robot, D),
           "graph": graph_json(sc.robot, res.graph) if graph else None, "clock": None}
    traj = getattr(res, "trajectory", None)
    if traj is not None and res.success:
        _, ts = trajectory_frames(traj)
        v, steer = traj.at(ts, "v", "steer").T
        out["clock"] = {"duration": traj.duration, "t": _r(ts), "v": _r(v), "steer_deg": _r(np.degrees(steer))}
    return out


def result_json(sc: Scenario, res) -> dict[str, Any]:
    """A plan's JSON (as `planarmp plan --json` writes it) with what the page draws beside it."""
    out = res.to_json()
    out["scenario"] = sc.name
    out["draw"] = draw_json(sc, res)
    return out
