"""The independent check of a car-like trajectory, for the benchmarks (the tests have their own in
tests/conftest.py): the kinematic bicycle model integrated from each sample's speed and steering
to the next sample, every limit re-derived from the samples, rest and exact poses at both ends,
and the body clear along the integrated poses (shapely, every 2 cm)."""
from __future__ import annotations

import numpy as np
import shapely


def problems(scenario, traj, goal_index: int = 0, pos_tol: float = 5e-3) -> list[str]:
    """What is wrong with `traj` on `scenario` (an empty list: nothing)."""
    robot, lim = scenario.robot, scenario.robot.limits
    S = np.asarray(traj.samples, float)
    t, X, Y, TH, V, A, D, W = S.T
    dt = np.diff(t)
    out = []
    if not ((dt > 0).all() and (dt <= 0.1 + 1e-9).all()):
        out.append("sample times not increasing by at most 0.1 s")
    if V[0] != 0 or V[-1] != 0:
        out.append("not at rest at both ends")
    if np.abs(S[0, 1:4] - scenario.start).max() > 1e-6 or np.abs(S[-1, 1:4] - scenario.goals[goal_index].state).max() > 1e-6:
        out.append("not exactly at the start and goal poses")
    max_steer = np.arctan(lim.wheelbase / robot.turning_radius)
    if (V > lim.speed + 1e-9).any() or (-V > lim.reverse + 1e-9).any() or (np.abs(D) > max_steer + 1e-9).any():
        out.append("speed or steering beyond its limit")
    if (np.abs(np.diff(V)) > lim.accel * dt * (1 + 1e-6) + 1e-12).any():
        out.append("acceleration beyond its limit")
    if (np.abs(np.diff(D)) > lim.steer_rate * dt * (1 + 1e-6) + 1e-12).any():
        out.append("steering rate beyond its limit")
    poses = [S[0, 1:4]]
    worst = 0.0
    for k in range(len(S) - 1):
        q = S[k, 1:4].copy()
        n = max(1, int(np.ceil(max(abs(V[k]), abs(V[k + 1])) * dt[k] / 0.02)))
        h = dt[k] / n
        for j in range(n):
            f = (j + 0.5) / n
            v, d = V[k] + f * (V[k + 1] - V[k]), D[k] + f * (D[k + 1] - D[k])
            w = v * np.tan(d) / lim.wheelbase
            mid = q[2] + 0.5 * h * w
            q = q + h * np.array([v * np.cos(mid), v * np.sin(mid), w])
            poses.append(q.copy())
        worst = max(worst, float(np.hypot(q[0] - X[k + 1], q[1] - Y[k + 1])))
    if worst > pos_tol:
        out.append(f"the bicycle model drifts {worst:.2e} m from a sample")
    if not _clear(robot, scenario.scene, np.array(poses)):
        out.append("the body meets an obstacle or a wall")
    return out


def _clear(robot, scene, Q: np.ndarray) -> bool:
    (x0, x1), (y0, y1) = scene.bounds
    world = shapely.union_all([shapely.Polygon(P) for P in scene.outlines])
    for P in robot.outlines_at(Q):
        if (P[..., 0] < x0).any() or (P[..., 0] > x1).any() or (P[..., 1] < y0).any() or (P[..., 1] > y1).any():
            return False
        if shapely.intersects(shapely.polygons(P), world).any():
            return False
    return True
