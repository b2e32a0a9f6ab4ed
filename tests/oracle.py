"""The independent check every returned path and trajectory meets: validity from shapely alone
(not planarmp's kernels), states sampled densely along the motions actually driven."""
from __future__ import annotations

import numpy as np
import shapely


def _boxes_overlap(lo_a, hi_a, lo_b, hi_b) -> np.ndarray:
    """Do axis-aligned boxes (..., 2) overlap (touching counts)?  A numpy prefilter: shapely
    decides every pair whose boxes overlap, and no other pair can touch."""
    return ((lo_a <= hi_b) & (lo_b <= hi_a)).all(-1)


def _intersects_where(make, other, mask) -> np.ndarray:
    """shapely.intersects(make(rows), other) for the rows where mask holds (False elsewhere):
    geometries are made only for those rows (making them is most of shapely's cost)."""
    out = np.zeros(len(mask), bool)
    idx = np.flatnonzero(mask)
    if len(idx):
        out[idx] = shapely.intersects(make(idx), other if isinstance(other, shapely.Geometry) else other(idx))
    return out


def shapely_state_valid(robot, scene, Q: np.ndarray) -> np.ndarray:
    """Validity of states Q (m, dim) computed with shapely only (not planarmp's kernels)."""
    Q = np.atleast_2d(Q)
    closed = scene.closed or (True,) * len(scene.outlines)
    # the user's polygons and polyline walls, not planarmp's parts
    obstacles = [shapely.Polygon(P) if c else shapely.LineString(P) for P, c in zip(scene.outlines, closed)]
    for P in obstacles:
        shapely.prepare(P)
    (x0, x1), (y0, y1) = scene.bounds
    ok = np.ones(len(Q), bool)
    if robot.kind == "arm":
        th = np.cumsum(Q, 1)
        pts = np.concatenate([np.zeros((len(Q), 1, 2)),
                              np.cumsum(np.stack([robot.lengths * np.cos(th), robot.lengths * np.sin(th)], -1), 1)], 1)
        pts = pts + robot.base
        inside = pts[:, 1:]

        def body(rows):
            return shapely.linestrings(pts[rows])
        if robot.self_collision:  # links that are not neighbours may not touch
            n = robot.dim
            lo, hi = np.minimum(pts[:, :-1], pts[:, 1:]), np.maximum(pts[:, :-1], pts[:, 1:])
            for i in range(n):
                for j in range(i + 2, n):
                    near = _boxes_overlap(lo[:, i], hi[:, i], lo[:, j], hi[:, j])
                    ok &= ~_intersects_where(lambda rows, i=i: shapely.linestrings(pts[rows, i:i + 2]),
                                             lambda rows, j=j: shapely.linestrings(pts[rows, j:j + 2]), near & ok)
    else:
        c, s = np.cos(Q[:, 2]), np.sin(Q[:, 2])
        if robot.kind in ("car", "carlike") and getattr(robot, "shapes", None) is not None:
            outlines = [np.asarray(P, float) for P in robot.shapes]  # the body as the scenario gives it
        elif robot.kind in ("car", "carlike") and getattr(robot, "shape", None) is not None:
            outlines = [np.asarray(robot.shape, float)]
        elif robot.kind in ("car", "carlike"):
            hl, hw, pp = robot.length / 2, robot.width / 2, getattr(robot, "pose_point", 0.0)
            outlines = [np.array([[hl - pp, -hw], [hl - pp, hw], [-hl - pp, hw], [-hl - pp, -hw]])]
        else:
            outlines = [np.array([[0, 0], [-robot.length, robot.width / 2], [-robot.length, -robot.width / 2]])]
        for local in outlines:
            X = Q[:, None, 0] + c[:, None] * local[:, 0] - s[:, None] * local[:, 1]
            Y = Q[:, None, 1] + s[:, None] * local[:, 0] + c[:, None] * local[:, 1]
            pts = np.stack([X, Y], -1)
            inside = pts if robot.kind in ("car", "carlike") else Q[:, None, :2]
            ok &= ((inside[..., 0] >= x0) & (inside[..., 0] <= x1) & (inside[..., 1] >= y0)
                   & (inside[..., 1] <= y1)).all(1)
            ok = _clear_of(obstacles, pts, lambda rows, pts=pts: shapely.polygons(pts[rows]), ok)
        return ok
    ok &= ((inside[..., 0] >= x0) & (inside[..., 0] <= x1) & (inside[..., 1] >= y0) & (inside[..., 1] <= y1)).all(1)
    return _clear_of(obstacles, pts, body, ok)


def _clear_of(obstacles, pts, body, ok):
    """ok, and False where the body (shapely geometries of rows `body(rows)`, points pts) meets an obstacle."""
    ok = ok.copy()
    body_lo, body_hi = pts.min(1), pts.max(1)
    for P in obstacles:
        b = np.asarray(shapely.bounds(P))
        ok &= ~_intersects_where(body, P, _boxes_overlap(body_lo, body_hi, b[:2], b[2:]) & ok)
    return ok


def dense_states(robot, Q, step: float, controls=None, durations=None) -> np.ndarray:
    """States along the path at most `step` of body travel apart (straight edges, or arcs)."""
    Q = np.asarray(Q, float)
    out = [Q[:1]]
    for i in range(len(Q) - 1):
        if controls is not None:
            om, T = controls[i][1], durations[i]
            M = T * (robot.v + robot.rho * abs(om))
            n = max(2, int(np.ceil(M / step)) + 1)
            t = np.linspace(0, T, n)[1:]
            out.append(robot.propagate(np.repeat(Q[i][None], len(t), 0), om, t))
        else:
            M = float(robot.sweep_bound(Q[i][None], Q[i + 1][None])[0])
            n = max(2, int(np.ceil(M / step)) + 1)
            t = np.linspace(0, 1, n)[1:]
            out.append(robot.interpolate(np.repeat(Q[i][None], len(t), 0), np.repeat(Q[i + 1][None], len(t), 0), t))
    return np.vstack(out)


def assert_trajectory_valid(scenario, goal_index: int, traj, pos_tol: float = 5e-3):
    """The independent check of a car-like trajectory: sample times, rest and exact poses at
    both ends, every limit re-derived from the samples, the kinematic bicycle model integrated
    from each sample's speed and steering to the next sample, and the body clear (shapely) at
    poses integrated every 2 cm along the way."""
    robot, lim = scenario.robot, scenario.robot.limits
    S = np.asarray(traj.samples, float)
    t, X, Y, TH, V, A, D, W = S.T
    dt = np.diff(t)
    assert S.shape[1] == 8 and len(S) >= 1 and (dt > 0).all() and (dt <= 0.1 + 1e-9).all()
    assert V[0] == 0 and V[-1] == 0
    np.testing.assert_allclose(S[0, 1:4], scenario.start, atol=1e-6)
    np.testing.assert_allclose(S[-1, 1:4], scenario.goals[goal_index].state, atol=1e-6)
    max_steer = np.arctan(lim.wheelbase / robot.turning_radius)
    assert (V <= lim.speed + 1e-9).all() and (-V <= lim.reverse + 1e-9).all()
    assert (np.abs(D) <= max_steer + 1e-9).all()
    slack = 1 + 1e-6  # rounding
    assert (np.abs(np.diff(V)) <= lim.accel * dt * slack + 1e-12).all(), "acceleration re-derived from the samples"
    assert (np.abs(np.diff(D)) <= lim.steer_rate * dt * slack + 1e-12).all(), "steering rate re-derived from samples"
    poses = [S[0, 1:4]]
    for k in range(len(S) - 1):
        q = S[k, 1:4].copy()
        n = max(1, int(np.ceil(max(abs(V[k]), abs(V[k + 1])) * dt[k] / 0.02)))
        h = dt[k] / n
        for j in range(n):  # midpoint rule, speed and steering linear in time between samples
            f = (j + 0.5) / n
            v, d = V[k] + f * (V[k + 1] - V[k]), D[k] + f * (D[k + 1] - D[k])
            half = q[2] + 0.5 * h * v * np.tan(d) / lim.wheelbase
            q = q + h * np.array([v * np.cos(half), v * np.sin(half), v * np.tan(d) / lim.wheelbase])
            poses.append(q.copy())
        err = np.hypot(q[0] - X[k + 1], q[1] - Y[k + 1])
        assert err <= pos_tol, f"sample {k}: the bicycle model from it ends {err:.2e} m from the next"
        assert abs(np.angle(np.exp(1j * (q[2] - TH[k + 1])))) <= 10 * pos_tol
    assert shapely_state_valid(robot, scenario.scene, np.array(poses)).all(), "the body meets an obstacle"


def assert_path_valid(problem, result, rel_step: float = 2e-4):
    """The independent dense check every returned path must pass."""
    assert result.success, result.reason
    Q = np.asarray(result.states)
    assert len(Q) >= 2 or problem.robot.distance(Q[0], problem.start) < 1e-9
    assert problem.robot.distance(Q[0], problem.start) < 1e-6
    g = problem.goal
    if g.position is not None:
        assert np.hypot(*(Q[-1, :2] - g.position)) <= g.tolerance + 1e-9
    else:
        assert problem.robot.distance(Q[-1], g.state) < 1e-6
    D = dense_states(problem.robot, Q, rel_step * problem.scene.size, result.controls, result.durations)
    ok = shapely_state_valid(problem.robot, problem.scene, D)
    assert ok.all(), f"{(~ok).sum()} of {len(D)} dense states collide"
