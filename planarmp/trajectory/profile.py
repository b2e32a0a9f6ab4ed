"""The time-optimal speed profile along a driven curve, and its samples in time.

Along each stretch (driven in one direction, at rest at both ends) the curve is sampled at arc
lengths s_i with steering angles delta_i, linear in s between samples.  Three limits bound the
speed: |v| <= the limit of the stretch's direction; |dv/dt| <= accel; and the steering rate
|d delta/ds| |v| <= steer_rate, which within a sample interval caps |v| by
steer_rate * ds / |d delta|.  The largest speed under the caps and the acceleration bound is the
pointwise minimum of a forward pass (from rest, accelerating at the bound) and a backward pass
(braking at the bound into rest): the time-optimal profile for the curve under these limits
(acceleration constant within each interval).  Two samples at the same s with different
steering are a change of steering at rest, taking |d delta| / steer_rate."""
from __future__ import annotations

import math

import numpy as np

#: index of each column in a trajectory sample
T, X, Y, TH, V, A, STEER, RATE = range(8)


def _split_rests(s, P, delta):
    """Insert a midpoint in every interval of positive length whose both ends must be at rest
    (the profile accelerates and brakes inside it); repeated samples dropped first."""
    s = np.maximum.accumulate(s)
    tiny = np.r_[False, np.diff(s) <= 1e-9 * max(1.0, float(s[-1]))]  # a junction's two samples, to rounding
    for i in np.flatnonzero(tiny):
        s[i] = s[i - 1]
    keep = np.r_[True, (np.diff(s) > 0) | (np.diff(delta) != 0)]
    s, P, delta = s[keep], P[keep], delta[keep]
    rest = np.zeros(len(s), bool)
    rest[[0, -1]] = True
    jump = (np.diff(s) <= 0) & (np.diff(delta) != 0)
    rest[:-1] |= jump
    rest[1:] |= jump
    bad = np.flatnonzero(rest[:-1] & rest[1:] & (np.diff(s) > 0))
    if not len(bad):
        return s, P, delta
    mid_s = 0.5 * (s[bad] + s[bad + 1])
    mid_P = 0.5 * (P[bad] + P[bad + 1])
    mid_P[:, 2] = P[bad, 2] + 0.5 * (np.angle(np.exp(1j * (P[bad + 1, 2] - P[bad, 2]))))
    mid_d = 0.5 * (delta[bad] + delta[bad + 1])
    at = bad + 1
    return np.insert(s, at, mid_s), np.insert(P, at, mid_P, axis=0), np.insert(delta, at, mid_d)


def speeds(s: np.ndarray, delta: np.ndarray, vmax: float, accel: float, rate: float) -> np.ndarray:
    """|v| at each sample: the time-optimal profile from rest to rest."""
    ds, dd = np.diff(s), np.abs(np.diff(delta))
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(dd > 0, rate * ds / dd, np.inf)  # the steering rate's cap within each interval
    cap = np.full(len(s), vmax)
    cap[:-1] = np.minimum(cap[:-1], u)
    cap[1:] = np.minimum(cap[1:], u)
    cap[[0, -1]] = 0.0
    v = cap.copy()
    for i in range(len(s) - 1):
        v[i + 1] = min(v[i + 1], math.sqrt(v[i] ** 2 + 2 * accel * ds[i]))
    for i in range(len(s) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * accel * ds[i]))
    return v


def timeline(curves, lim, dt: float):
    """Samples (k, 8) every dt and at each cusp, and the cusp times, for the stretches
    `curves` [(direction, s, poses, steering), ...] driven one after another."""
    knots = []  # per interval: t0, t1, s0, s1, v0, v1, delta0, delta1, pose0, pose1, d
    t = 0.0
    cusps = []
    prev_delta = None
    for d, s, P, delta in curves:
        s, P, delta = _split_rests(np.asarray(s, float), np.asarray(P, float), np.asarray(delta, float))
        P = P.copy()
        P[:, 2] = np.unwrap(P[:, 2])
        if prev_delta is not None:  # at the cusp: the wheels turn at rest to the next stretch's angle
            cusps.append(t)
            turn = abs(delta[0] - prev_delta) / lim.steer_rate
            if turn > 0:
                knots.append((t, t + turn, s[0], s[0], 0.0, 0.0, prev_delta, delta[0], P[0], P[0], d))
                t += turn
        v = speeds(s, delta, lim.speed if d > 0 else lim.reverse, lim.accel, lim.steer_rate)
        for i in range(len(s) - 1):
            L = s[i + 1] - s[i]
            if L <= 0:
                step = abs(delta[i + 1] - delta[i]) / lim.steer_rate
            else:
                step = 2 * L / (v[i] + v[i + 1])
            if step > 0:
                knots.append((t, t + step, s[i], s[i + 1], v[i], v[i + 1], delta[i], delta[i + 1], P[i], P[i + 1], d))
            t += step
        prev_delta = delta[-1]
    if not knots:
        d, s, P, delta = curves[0]
        return np.array([[0.0, *P[0], 0.0, 0.0, delta[0], 0.0]]), []
    end = t
    times = np.union1d(np.arange(0.0, end, dt), np.array(cusps + [end]))
    times = times[np.concatenate([[True], np.diff(times) > 1e-9])]
    starts = np.array([k[0] for k in knots])
    out = np.empty((len(times), 8))
    for r, tt in enumerate(times):
        i = min(max(int(np.searchsorted(starts, tt, side="right")) - 1, 0), len(knots) - 1)
        out[r] = _state(knots[i], tt, lim.steer_rate)
    out[np.isin(times, cusps + [end]), V] = 0.0  # at rest there, exactly (not to rounding)
    return out, cusps


def _state(knot, t: float, rate: float) -> np.ndarray:
    t0, t1, s0, s1, v0, v1, d0, d1, p0, p1, d = knot
    tau = min(max(t - t0, 0.0), t1 - t0)
    L = s1 - s0
    if L <= 0:  # steering at rest
        frac = tau / (t1 - t0) if t1 > t0 else 1.0
        return np.array([t, *p0, 0.0, 0.0, d0 + frac * (d1 - d0), math.copysign(rate, d1 - d0)])
    a = (v1 * v1 - v0 * v0) / (2 * L)
    sig = min(v0 * tau + 0.5 * a * tau * tau, L)
    speed = v0 + a * tau
    f = sig / L
    pose = p0 + f * (p1 - p0)
    return np.array([t, *pose, d * speed, d * a, d0 + f * (d1 - d0), (d1 - d0) / L * speed])
