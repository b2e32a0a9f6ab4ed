"""From a car-like path to a trajectory: the curve the car drives, then its speed profile.

The path's curves (Reeds-Shepp or Dubins words) are arcs of the smallest turning radius and
straight lines: the steering angle jumps where they meet, which a car can only do at a standstill.
Within each stretch driven in one direction (between cusps), the curve is rebuilt through
waypoints on the path (every junction, and along long pieces) as G2 clothoid triples (continuous
curvature, so continuous steering; `pyclothoids`), each accepted only if it stays within the
steering bound and every pose along it is free (the batch checker, and certified motions between
poses 1/50 of a turning radius apart).  A stretch that does not fit is halved at the path's own
pose and fitted again; what still does not fit keeps the path's own curve, and its steering jumps
are steered at a standstill (timed).  The car starts at rest at the start pose and stops at rest at
every cusp and at the goal pose, exactly.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import PlannerError
from .estimate import pieces
from .profile import timeline
from .samples import Trajectory

#: halvings of a stretch before it keeps the path's own curve
MAX_DEPTH = 7


class TrajectoryError(PlannerError):
    """A trajectory that cannot be made (no drive limits, not a car-like car, no path)."""


@dataclass
class _Piece:
    curve: object   # spaces.curves.Curve
    s0: float       # where the piece starts along its curve [m]
    length: float   # [m], > 0
    d: int          # +1 forward, -1 reverse
    kappa: float    # d heading / d travelled arc [1/m]


@dataclass
class _Waypoint:
    s: float        # along its stretch [m]
    pose: np.ndarray
    kappa: float


#: wider turning radii tried between consecutive path states (times the car's own), widest first:
#: arcs below full lock leave the clothoids room to change steering on the move
WIDER = (1.6, 1.3)


def _wider_curves(robot, scene, Q: np.ndarray, own: list) -> list:
    """The curves `own` between consecutive states, each replaced by the shortest one of a wider
    turning radius where that is clear (certified), no longer than 1.3 times the car's own and
    with no more cusps."""
    from ..validity.batch import BatchChecker
    out = list(own)
    todo = np.ones(len(own), bool)
    for f in WIDER:
        wide = robot.twin(steering=robot.steering, turning_radius=robot.turning_radius * f)
        idx = np.flatnonzero(todo)
        if not len(idx):
            break
        ok = BatchChecker(wide, scene).motions_valid(Q[idx], Q[idx + 1])
        for i in idx[ok]:
            c = wide.curve(Q[i], Q[i + 1])
            if c.length <= 1.3 * own[i].length + 1e-9 and len(c.cusps()) <= len(own[i].cusps()):
                out[i], todo[i] = c, False
    return out


def _pieces(curves) -> list[_Piece]:
    """The curves' segments in order; an arc's heading turns left (L) or right (R) when driven
    forward, the other way in reverse."""
    out = []
    for c in curves:
        s0 = 0.0
        for length, d, kappa in pieces(c):
            out.append(_Piece(c, s0, float(length), int(d), float(kappa)))
            s0 += float(length)
    return out


class _Stretch:
    """Pieces driven in one direction, one after another: the path's own curve along arc s."""

    def __init__(self, pieces: list[_Piece]):
        self.pieces, self.d = pieces, pieces[0].d
        self.starts = np.cumsum([0.0] + [p.length for p in pieces])
        self.length = float(self.starts[-1])

    def _at(self, s: float) -> tuple[int, float]:
        i = int(np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0, len(self.pieces) - 1))
        return i, min(max(s - self.starts[i], 0.0), self.pieces[i].length)

    def pose(self, s: float) -> np.ndarray:
        i, u = self._at(s)
        p = self.pieces[i]
        return p.curve.pose_at(p.s0 + u)

    def kappa(self, s: float) -> float:
        """The path's curvature at s; at a junction, the mean of the two pieces'."""
        i, _ = self._at(s)
        k = np.flatnonzero(np.abs(self.starts[1:-1] - s) <= 1e-9 * max(1.0, self.length))
        if len(k):
            j = int(k[0])
            return 0.5 * (self.pieces[j].kappa + self.pieces[j + 1].kappa)
        return self.pieces[i].kappa

    def waypoints(self, spacing: float) -> list[_Waypoint]:
        """The stretch's ends, and points inside its pieces (at most `spacing` apart, none at a
        junction, so that a clothoid may bridge each junction off the path's own corner), each
        with its piece's curvature."""
        ss, ks = [0.0], [self.pieces[0].kappa]
        for i, p in enumerate(self.pieces):
            n = max(1, int(math.ceil(p.length / spacing)))
            u = (np.arange(n) + 0.5) / n * p.length  # the middles of n equal parts
            ss += list(self.starts[i] + u)
            ks += [p.kappa] * n
        ss.append(self.length)
        ks.append(self.pieces[-1].kappa)
        out = [_Waypoint(s, self.pose(s), k) for s, k in zip(ss, ks)]
        out[-1].pose = self.pieces[-1].curve.pose_at(self.pieces[-1].s0 + self.pieces[-1].length)
        return out

    def own(self, s0: float, s1: float, ds: float) -> list[tuple[float, np.ndarray, float]]:
        """The path's own curve from s0 to s1 as (s, pose, curvature) samples, each junction
        given twice (the curvature before it and after), so the jump is steered at rest."""
        out = []
        for i, p in enumerate(self.pieces):
            a, b = max(s0, self.starts[i]), min(s1, self.starts[i + 1])
            if b <= a:
                continue
            n = max(1, int(math.ceil((b - a) / ds)))
            out += [(float(s), self.pose(float(s)), p.kappa) for s in np.linspace(a, b, n + 1)]
        return out


class _Fitter:
    """Clothoid fits between waypoints, each checked against the steering bound and the scene."""

    def __init__(self, robot, scene, ds: float):
        from ..validity.batch import BatchChecker
        self.kmax = 1.0 / robot.turning_radius
        self.ds = ds
        self.checker = BatchChecker(robot.twin(), scene)
        self.smoothed = self.kept = 0

    def fit(self, w0: _Waypoint, w1: _Waypoint, d: int):
        """(s, poses, curvatures) after w0 up to w1 along a G2 clothoid triple, or None."""
        import pyclothoids
        flip = 0.0 if d > 0 else np.pi
        x0, y0, t0 = w0.pose
        x1, y1, t1 = w1.pose
        try:
            parts = pyclothoids.SolveG2(x0, y0, t0 + flip, w0.kappa, x1, y1, t1 + flip, w1.kappa)
        except Exception:  # no solution between these poses
            return None
        if not parts or sum(c.length for c in parts) > 3.0 * max(w1.s - w0.s, 1e-12) + 1e-9:
            return None
        S, P, K, base = [], [], [], w0.s
        for c in parts:
            _, _, th0, k0, kd, L = c.Parameters
            if max(abs(k0), abs(k0 + kd * L)) > self.kmax * (1 + 1e-9):
                return None
            n = max(1, int(math.ceil(L / self.ds)))
            u = np.linspace(0.0, L, n + 1)[1:]
            X, Y = c.SampleXY(n + 1)
            S.append(base + u)
            P.append(np.c_[X[1:], Y[1:], th0 + k0 * u + 0.5 * kd * u * u - flip])
            K.append(k0 + kd * u)
            base += L
        S, P, K = np.concatenate(S), np.concatenate(P), np.concatenate(K)
        P[-1] = w1.pose
        if not self.certified(np.vstack([w0.pose[None], P])):
            return None
        return S, P, K

    def certified(self, path: np.ndarray) -> bool:
        """Every pose of `path` (k, 3) free and every straight motion between consecutive ones
        certified (the poses are at most 1/50 of a turning radius apart)."""
        return bool(self.checker.valid_mask(path).all() and self.checker.motions_valid(path[:-1], path[1:]).all())

    def stretch(self, st: _Stretch, spacing: float):
        """The driven curve of one stretch: arrays s, poses (k, 3), curvature."""
        w = st.waypoints(spacing)
        S, P, K = [np.array([0.0])], [w[0].pose[None]], [np.array([w[0].kappa])]

        def go(a: _Waypoint, b: _Waypoint, depth: int):
            r = self.fit(a, b, st.d)
            if r is not None:
                self.smoothed += 1
                s, p, k = r
                S.append(s - a.s + S_end[0])
                P.append(p)
                K.append(k)
                S_end[0] = S[-1][-1]
                return
            if depth < MAX_DEPTH and b.s - a.s > 4 * self.ds:
                m = 0.5 * (a.s + b.s)
                mid = _Waypoint(m, st.pose(m), st.kappa(m))
                go(a, mid, depth + 1)
                go(mid, b, depth + 1)
                return
            self.kept += 1
            own = st.own(a.s, b.s, self.ds)
            pts = [(a.s, a.pose, own[0][2])] + own[1:] + [(b.s, b.pose, b.kappa)]
            S.append(np.array([q[0] - a.s for q in pts]) + S_end[0])
            P.append(np.array([q[1] for q in pts]))
            K.append(np.array([q[2] for q in pts]))
            S_end[0] = S[-1][-1]
        S_end = [0.0]
        for a, b in zip(w[:-1], w[1:]):
            go(a, b, 0)
        return np.concatenate(S), np.vstack(P), np.concatenate(K)


def check_drivable(robot, dt: float = 0.05, where: str = "") -> None:
    """One-line TrajectoryError unless a trajectory can be made for `robot` at sample step dt."""
    if getattr(robot, "kind", None) != "carlike":
        raise TrajectoryError(f"{where}a trajectory needs a car-like car (steering = \"dubins\" or \"reeds-shepp\"), "
                              f"not the {getattr(robot, 'kind', robot)}")
    if robot.limits is None:
        raise TrajectoryError(f"{where}a trajectory needs the car's drive limits: give robot.wheelbase and a "
                              f"[robot.limits] table (speed, accel, steer_rate) in the scenario")
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not 0 < dt <= 0.1:
        raise TrajectoryError(f"{where}dt must be in (0, 0.1] s, got {dt!r}")


def trajectory(robot, scene, states, *, dt: float = 0.05, smooth: bool = True) -> Trajectory:
    """The trajectory of a car-like car along the path through `states` (k, 3): samples every
    `dt` s (<= 0.1) and at each cusp.  `smooth`: also try the clothoid-smoothed curve and keep
    whichever of it and the path's own curve is faster; False: the path's own curve, every
    steering jump steered at rest (the stop-and-steer baseline).  Raises TrajectoryError when the
    robot has no drive limits or is not car-like."""
    t0 = time.perf_counter()
    check_drivable(robot, dt)
    lim = robot.limits
    Q = np.asarray(states, float)
    if Q.ndim != 2 or len(Q) < 1 or Q.shape[1] != 3:
        raise TrajectoryError("no path to drive")
    R = robot.turning_radius
    ds = min(0.05 * scene.size / 20, R / 50)

    def stretches_of(curves):
        groups = []
        for p in _pieces(curves):
            if groups and groups[-1][-1].d == p.d:
                groups[-1].append(p)
            else:
                groups.append([p])
        return [_Stretch(g) for g in groups]
    curves = [robot.curve(a, b) for a, b in zip(Q[:-1], Q[1:])]
    own_st = stretches_of(curves)
    own = _timed(Q, lim, dt, [(st.d, *_own_curve(st, ds)) for st in own_st])
    best, smoothed, kept = own, 0, sum(len(st.pieces) for st in own_st)
    if smooth and own_st:
        fitter = _Fitter(robot, scene, ds)
        for st_list in (own_st, stretches_of(_wider_curves(robot, scene, Q, curves))):
            fitter.smoothed = fitter.kept = 0
            fitted = _timed(Q, lim, dt, [(st.d, *fitter.stretch(st, spacing=max(R, 4 * ds))) for st in st_list])
            if fitted.duration < best.duration:
                best, smoothed, kept = fitted, fitter.smoothed, fitter.kept
        optimised = _optimised(robot, own_st, ds, fitter)
        if optimised is not None:
            timed = _timed(Q, lim, dt, optimised)
            if timed.duration < best.duration:
                best, smoothed, kept = timed, len(optimised), 0
    best.stats.update(trajectory_s=time.perf_counter() - t0, stop_and_steer_s=own.duration,
                      stretches_smoothed=smoothed, stretches_kept=kept, max_steer=lim.max_steer(R))
    best.path, best.dt = Q.copy(), dt
    return best


def _optimised(robot, stretches: list[_Stretch], ds: float, fitter: _Fitter):
    """Every stretch reshaped for time (`optimize.optimise_stretch`), each certified along the
    curve driven; a stretch that cannot be keeps its own curve.  None when none could."""
    from .optimize import optimise_stretch
    out, kappa0, gained = [], None, False
    margin = 0.02 * robot.width
    for st in stretches:
        s, P, K = _own_curve(st, ds)
        keep = np.r_[True, np.diff(s) > 1e-12]
        r = optimise_stretch(s[keep], P[keep], K[keep], st.d, kappa0, robot, fitter.checker, margin)
        if r is not None and fitter.certified(r[1]):
            out.append((st.d, *r))
            kappa0 = -r[2][-1]  # the steering kept through the cusp: the curvature's sign turns with the direction
            gained = True
        else:
            out.append((st.d, s, P, K))
            kappa0 = None
    return out if gained else None


def _own_curve(st: _Stretch, ds: float):
    own = st.own(0.0, st.length, ds)
    return np.array([q[0] for q in own]), np.array([q[1] for q in own]), np.array([q[2] for q in own])


def _timed(Q: np.ndarray, lim, dt: float, curves) -> Trajectory:
    """The trajectory along curves [(direction, s, poses, curvature), ...]."""
    curves = [(d, s, P, np.arctan(d * lim.wheelbase * K)) for d, s, P, K in curves]
    if not curves:  # start == goal: at rest
        curves = [(1, np.array([0.0]), Q[:1].copy(), np.array([0.0]))]
    samples, cusps = timeline(curves, lim, dt)
    samples[0, 1:4], samples[-1, 1:4] = Q[0], Q[-1]
    return Trajectory(samples, cusps, {"curve_length": float(sum(c[1][-1] for c in curves))})
