"""Shortest Dubins (forward only) and Reeds-Shepp (forward and reverse) curves, compiled.

A curve between two poses of a car whose pose point turns with radius at least R is a word of
at most five segments, each a left turn (L), a straight (S) or a right turn (R) of signed length
(negative: driven in reverse), in units of R for turns (radians) and of R for straights.  Dubins
(1957): the six words LSL, RSR, LSR, RSL, RLR, LRL with non-negative lengths.  Reeds and Shepp
(1990): the families CSC, CCC, CCCC, CCSC and CCSCC of their paper (formulas 8.1-8.11), each
completed by the symmetries "timeflip" (x, y, phi) -> (-x, y, -phi), which reverses every
segment, "reflect" (x, y, phi) -> (x, -y, -phi), which swaps L and R, and "backwards", which
reads the word from its end.  The shortest word is the curve, as in OMPL's DubinsStateSpace and
ReedsSheppStateSpace (the tests compare both on 10,000 random pairs).

Everything here is in the start pose's frame scaled by 1/R until `curve` turns it into a
`Curve` in world units: `length` (R x the sum of |segment|), `pose_at` (interpolation by arc
length), the cusps (where the driving direction changes) and `travel_bound` (how far any point
of a body within rho of the pose point can move along a stretch of the curve: |ds| on straights,
|ds| (1 + rho / R) on turns), which the certified motion check uses.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit.compiled import njit, on_warm_up
from .angle_kernels import wrap_angle as _wrap
from .base import TWO_PI

PI = math.pi
HALF_PI = 0.5 * math.pi
L_, S_, R_, N_ = 0, 1, 2, 3  # segment kinds: left, straight, right, none
INF = math.inf
#: words shorter than this (in units of R) are "already there"
_EPS = 1e-10
#: a segment at most this many turning radii long is rounding error, not motion (see `Curve.segments`)
NEGLIGIBLE = 1e-9


@njit(cache=True)
def _mod2pi(a):
    """a in [0, 2 pi), with rounding noise read as no turn: a value just below 0 or just
    below 2 pi (within 1e-7 rad) is 0, not a full circle (OMPL reads them the same way)."""
    if -1e-7 < a < 0.0:
        return 0.0
    v = a % TWO_PI
    if TWO_PI - v < 1e-7:
        return 0.0
    return v


# ---- Dubins ------------------------------------------------------------------------------------
@njit(cache=True)
def dubins_word(x, y, phi, kinds, lens):
    """Shortest Dubins word from (0, 0, 0) to (x, y, phi), in units of R.  Fills kinds (3,) and
    lens (3,); returns the total length (inf never: every pair has a Dubins curve)."""
    d = math.hypot(x, y)
    th = math.atan2(y, x) if d > 0 else 0.0
    a = _mod2pi(-th)
    b = _mod2pi(phi - th)
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    cab = math.cos(a - b)
    best = INF
    kinds[0], kinds[1], kinds[2] = N_, N_, N_
    lens[0], lens[1], lens[2] = 0.0, 0.0, 0.0
    if d < _EPS and abs(_wrap(a - b)) < _EPS:
        return 0.0
    # LSL
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
    if p2 >= 0:
        tmp = math.atan2(cb - ca, d + sa - sb)
        t, p, q = _mod2pi(tmp - a), math.sqrt(p2), _mod2pi(b - tmp)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = L_, S_, L_, t, p, q
    # RSR
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
    if p2 >= 0:
        tmp = math.atan2(ca - cb, d - sa + sb)
        t, p, q = _mod2pi(a - tmp), math.sqrt(p2), _mod2pi(tmp - b)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = R_, S_, R_, t, p, q
    # LSR
    p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        t, q = _mod2pi(tmp - a), _mod2pi(tmp - b)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = L_, S_, R_, t, p, q
    # RSL
    p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        t, q = _mod2pi(a - tmp), _mod2pi(b - tmp)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = R_, S_, L_, t, p, q
    # RLR
    tmp = 0.125 * (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb))
    if abs(tmp) < 1.0:
        p = TWO_PI - math.acos(tmp)
        t = _mod2pi(a - math.atan2(ca - cb, d - sa + sb) + 0.5 * p)
        q = _mod2pi(a - b - t + p)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = R_, L_, R_, t, p, q
    # LRL
    tmp = 0.125 * (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa))
    if abs(tmp) < 1.0:
        p = TWO_PI - math.acos(tmp)
        t = _mod2pi(-a + math.atan2(-ca + cb, d + sa - sb) + 0.5 * p)
        q = _mod2pi(b - a - t + p)
        if t + p + q < best:
            best = t + p + q
            kinds[0], kinds[1], kinds[2], lens[0], lens[1], lens[2] = L_, R_, L_, t, p, q
    return best


# ---- Reeds-Shepp -------------------------------------------------------------------------------
@njit(cache=True)
def _polar(x, y):
    return math.hypot(x, y), math.atan2(y, x)


@njit(cache=True)
def _tau_omega(u, v, xi, eta, phi):
    delta = _wrap(u - v)
    A = math.sin(u) - math.sin(delta)
    B = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * A - xi * B, xi * A + eta * B)
    t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
    tau = _wrap(t1 + PI) if t2 < 0 else _wrap(t1)
    return tau, _wrap(tau - u + v - phi)


@njit(cache=True)
def _consider(best, kinds, lens, k0, k1, k2, k3, k4, a, b, c, d, e):
    """Keep the word (k, lengths) when it is shorter than best; returns the new best."""
    L = abs(a) + abs(b) + abs(c) + abs(d) + abs(e)
    if L < best:
        kinds[0], kinds[1], kinds[2], kinds[3], kinds[4] = k0, k1, k2, k3, k4
        lens[0], lens[1], lens[2], lens[3], lens[4] = a, b, c, d, e
        return L
    return best


@njit(cache=True)
def _lpsplp(x, y, phi):  # 8.1
    u, t = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if t >= -_EPS:
        v = _wrap(phi - t)
        if v >= -_EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lpsprp(x, y, phi):  # 8.2
    u1, t1 = _polar(x + math.sin(phi), y - 1.0 - math.cos(phi))
    u1 = u1 * u1
    if u1 >= 4.0:
        u = math.sqrt(u1 - 4.0)
        theta = math.atan2(2.0, u)
        t = _wrap(t1 + theta)
        v = _wrap(t - phi)
        if t >= -_EPS and v >= -_EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprml(x, y, phi):  # 8.3
    xi, eta = x - math.sin(phi), y - 1.0 + math.cos(phi)
    u1, theta = _polar(xi, eta)
    if u1 <= 4.0:
        u = -2.0 * math.asin(0.25 * u1)
        t = _wrap(theta + 0.5 * u + PI)
        v = _wrap(phi - t + u)
        if t >= -_EPS and u <= _EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprupluimrm(x, y, phi):  # 8.7
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = 0.25 * (2.0 + math.sqrt(xi * xi + eta * eta))
    if rho <= 1.0:
        u = math.acos(rho)
        t, v = _tau_omega(u, -u, xi, eta, phi)
        if t >= -_EPS and v <= _EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprumlumrp(x, y, phi):  # 8.8
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = (20.0 - xi * xi - eta * eta) / 16.0
    if 0.0 <= rho <= 1.0:
        u = -math.acos(rho)
        if u >= -HALF_PI:
            t, v = _tau_omega(u, u, xi, eta, phi)
            if t >= -_EPS and v >= -_EPS:
                return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprmsmlm(x, y, phi):  # 8.9
    xi, eta = x - math.sin(phi), y - 1.0 + math.cos(phi)
    rho, theta = _polar(xi, eta)
    if rho >= 2.0:
        r = math.sqrt(rho * rho - 4.0)
        u = 2.0 - r
        t = _wrap(theta + math.atan2(r, -2.0))
        v = _wrap(phi - HALF_PI - t)
        if t >= -_EPS and u <= _EPS and v <= _EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprmsmrm(x, y, phi):  # 8.10
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, theta = _polar(-eta, xi)
    if rho >= 2.0:
        t = theta
        u = 2.0 - rho
        v = _wrap(t + HALF_PI - phi)
        if t >= -_EPS and u <= _EPS and v <= _EPS:
            return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def _lprmslmrp(x, y, phi):  # 8.11
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, theta = _polar(xi, eta)
    if rho >= 2.0:
        u = 4.0 - math.sqrt(rho * rho - 4.0)
        if u <= _EPS:
            t = _wrap(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
            v = _wrap(t - phi)
            if t >= -_EPS and v >= -_EPS:
                return True, t, u, v
    return False, 0.0, 0.0, 0.0


@njit(cache=True, inline="always")  # one word search, split by family
def _rs_csc(x, y, phi, best, kinds, lens):
    """CSC words (8.1, 8.2): turn, straight, turn."""
    N = N_
    ok, t, u, v = _lpsplp(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, L_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lpsplp(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, L_, N, N, -t, -u, -v, 0.0, 0.0)
    ok, t, u, v = _lpsplp(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, R_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lpsplp(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, R_, N, N, -t, -u, -v, 0.0, 0.0)
    ok, t, u, v = _lpsprp(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, R_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lpsprp(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, R_, N, N, -t, -u, -v, 0.0, 0.0)
    ok, t, u, v = _lpsprp(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, L_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lpsprp(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, L_, N, N, -t, -u, -v, 0.0, 0.0)
    return best


@njit(cache=True, inline="always")  # one word search, split by family
def _rs_ccc(x, y, phi, xb, yb, best, kinds, lens):
    """CCC words (8.3, and backwards from the goal): three turns."""
    N = N_
    ok, t, u, v = _lprml(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lprml(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, N, N, -t, -u, -v, 0.0, 0.0)
    ok, t, u, v = _lprml(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, N, N, t, u, v, 0.0, 0.0)
    ok, t, u, v = _lprml(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, N, N, -t, -u, -v, 0.0, 0.0)
    ok, t, u, v = _lprml(xb, yb, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, N, N, v, u, t, 0.0, 0.0)
    ok, t, u, v = _lprml(-xb, yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, N, N, -v, -u, -t, 0.0, 0.0)
    ok, t, u, v = _lprml(xb, -yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, N, N, v, u, t, 0.0, 0.0)
    ok, t, u, v = _lprml(-xb, -yb, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, N, N, -v, -u, -t, 0.0, 0.0)
    return best


@njit(cache=True, inline="always")  # one word search, split by family
def _rs_cccc(x, y, phi, best, kinds, lens):
    """CCCC words (8.7, 8.8): four turns, two of equal length."""
    N = N_
    ok, t, u, v = _lprupluimrm(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, R_, N, t, u, -u, v, 0.0)
    ok, t, u, v = _lprupluimrm(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, R_, N, -t, -u, u, -v, 0.0)
    ok, t, u, v = _lprupluimrm(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, L_, N, t, u, -u, v, 0.0)
    ok, t, u, v = _lprupluimrm(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, L_, N, -t, -u, u, -v, 0.0)
    ok, t, u, v = _lprumlumrp(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, R_, N, t, u, u, v, 0.0)
    ok, t, u, v = _lprumlumrp(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, L_, R_, N, -t, -u, -u, -v, 0.0)
    ok, t, u, v = _lprumlumrp(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, L_, N, t, u, u, v, 0.0)
    ok, t, u, v = _lprumlumrp(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, R_, L_, N, -t, -u, -u, -v, 0.0)
    return best


@njit(cache=True, inline="always")  # one word search, split by family
def _rs_ccsc(x, y, phi, xb, yb, best, kinds, lens):
    """CCSC and CSCC words (8.9, 8.10, and backwards): a quarter turn beside the straight."""
    N = N_
    hp = HALF_PI
    ok, t, u, v = _lprmsmlm(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, L_, N, t, -hp, u, v, 0.0)
    ok, t, u, v = _lprmsmlm(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, L_, N, -t, hp, -u, -v, 0.0)
    ok, t, u, v = _lprmsmlm(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, R_, N, t, -hp, u, v, 0.0)
    ok, t, u, v = _lprmsmlm(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, R_, N, -t, hp, -u, -v, 0.0)
    ok, t, u, v = _lprmsmrm(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, R_, N, t, -hp, u, v, 0.0)
    ok, t, u, v = _lprmsmrm(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, R_, N, -t, hp, -u, -v, 0.0)
    ok, t, u, v = _lprmsmrm(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, L_, N, t, -hp, u, v, 0.0)
    ok, t, u, v = _lprmsmrm(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, L_, N, -t, hp, -u, -v, 0.0)
    ok, t, u, v = _lprmsmlm(xb, yb, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, R_, L_, N, v, u, -hp, t, 0.0)
    ok, t, u, v = _lprmsmlm(-xb, yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, R_, L_, N, -v, -u, hp, -t, 0.0)
    ok, t, u, v = _lprmsmlm(xb, -yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, L_, R_, N, v, u, -hp, t, 0.0)
    ok, t, u, v = _lprmsmlm(-xb, -yb, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, L_, R_, N, -v, -u, hp, -t, 0.0)
    ok, t, u, v = _lprmsmrm(xb, yb, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, R_, L_, N, v, u, -hp, t, 0.0)
    ok, t, u, v = _lprmsmrm(-xb, yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, S_, R_, L_, N, -v, -u, hp, -t, 0.0)
    ok, t, u, v = _lprmsmrm(xb, -yb, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, L_, R_, N, v, u, -hp, t, 0.0)
    ok, t, u, v = _lprmsmrm(-xb, -yb, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, S_, L_, R_, N, -v, -u, hp, -t, 0.0)
    return best


@njit(cache=True, inline="always")  # one word search, split by family
def _rs_ccscc(x, y, phi, best, kinds, lens):
    """CCSCC words (8.11): quarter turns on both sides of the straight."""
    hp = HALF_PI
    ok, t, u, v = _lprmslmrp(x, y, phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, L_, R_, t, -hp, u, -hp, v)
    ok, t, u, v = _lprmslmrp(-x, y, -phi)
    if ok:
        best = _consider(best, kinds, lens, L_, R_, S_, L_, R_, -t, hp, -u, hp, -v)
    ok, t, u, v = _lprmslmrp(x, -y, -phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, R_, L_, t, -hp, u, -hp, v)
    ok, t, u, v = _lprmslmrp(-x, -y, phi)
    if ok:
        best = _consider(best, kinds, lens, R_, L_, S_, R_, L_, -t, hp, -u, hp, -v)
    return best

@njit(cache=True)
def rs_word(x, y, phi, kinds, lens):
    """Shortest Reeds-Shepp word from (0, 0, 0) to (x, y, phi), in units of R: fills kinds (5,)
    and signed lens (5,); returns the total length.  Each `_rs_*` family tries its formulas
    under the symmetries (timeflip: -x, -phi; reflect: -y, -phi; both) and keeps the shorter
    word by its total length."""
    for i in range(5):
        kinds[i], lens[i] = N_, 0.0
    best = INF
    if math.hypot(x, y) < _EPS and abs(_wrap(phi)) < _EPS:
        return 0.0
    xb = x * math.cos(phi) + y * math.sin(phi)  # the goal's frame, for the words read backwards
    yb = x * math.sin(phi) - y * math.cos(phi)
    best = _rs_csc(x, y, phi, best, kinds, lens)
    best = _rs_ccc(x, y, phi, xb, yb, best, kinds, lens)
    best = _rs_cccc(x, y, phi, best, kinds, lens)
    best = _rs_ccsc(x, y, phi, xb, yb, best, kinds, lens)
    return _rs_ccscc(x, y, phi, best, kinds, lens)


# ---- words in the world ------------------------------------------------------------------------
@njit(cache=True)
def word(kind, q0, q1, R, kinds, lens):
    """The shortest word from pose q0 to q1 (kind 0: Dubins, 1: Reeds-Shepp) for radius R;
    fills kinds and lens (5,), returns the length in world units."""
    dx, dy = q1[0] - q0[0], q1[1] - q0[1]
    c, s = math.cos(q0[2]), math.sin(q0[2])
    x, y, phi = (c * dx + s * dy) / R, (-s * dx + c * dy) / R, q1[2] - q0[2]
    if kind == 0:
        kinds[3], kinds[4], lens[3], lens[4] = N_, N_, 0.0, 0.0
        return R * dubins_word(x, y, phi, kinds[:3], lens[:3])
    return R * rs_word(x, y, phi, kinds, lens)


@njit(cache=True)
def _advance(x, y, th, k, v, R, out):
    """Pose after driving v (signed, units of R) of segment kind k from (x, y, th)."""
    if k == L_:
        out[0] = x + R * (math.sin(th + v) - math.sin(th))
        out[1] = y - R * (math.cos(th + v) - math.cos(th))
        out[2] = th + v
    elif k == R_:
        out[0] = x - R * (math.sin(th - v) - math.sin(th))
        out[1] = y + R * (math.cos(th - v) - math.cos(th))
        out[2] = th - v
    else:
        out[0] = x + R * v * math.cos(th)
        out[1] = y + R * v * math.sin(th)
        out[2] = th


@njit(cache=True)
def pose_along_segment(x, y, th, k, seg, R, out):
    """Pose at the end of one whole segment (kind k, signed length seg in units of R)."""
    _advance(x, y, th, k, seg, R, out)
    out[2] = _wrap(out[2])


@njit(cache=True)
def pose_along(q0, kinds, lens, R, s, out):
    """Pose at arc length s (world units, 0 <= s <= length) along the word from q0."""
    x, y, th = q0[0], q0[1], q0[2]
    left = s / R
    for i in range(5):
        k = kinds[i]
        if k == N_ or left <= 0:
            break
        seg = lens[i]
        v = min(abs(seg), left)
        _advance(x, y, th, k, v if seg >= 0 else -v, R, out)
        x, y, th = out[0], out[1], out[2]
        left -= v
    out[0], out[1], out[2] = x, y, _wrap(th)


@njit(cache=True)
def nearest_by_curve(kind, Q, cand, q, R):
    """The row of Q among the indices `cand` whose shortest curve to pose q is shortest (ties:
    the first in `cand`).  A curve is at least as long as the straight line between its ends, so
    a candidate farther from q in the plane than the best curve so far is skipped without its
    curve (~2.5 us for Reeds-Shepp): exact, and most candidates cost a subtraction."""
    kinds = np.empty(5, np.int64)
    lens = np.empty(5)
    best, bi = np.inf, -1
    for t in range(cand.shape[0]):
        i = cand[t]
        dx, dy = Q[i, 0] - q[0], Q[i, 1] - q[1]
        reach = best * (1.0 + 1e-12)  # the margin keeps a curve equal to its chord (rounded) in play
        if dx * dx + dy * dy > reach * reach:
            continue
        d = word(kind, Q[i], q, R, kinds, lens)
        if d < best:
            best, bi = d, i
    return bi


@njit(cache=True)
def distances(kind, A, B, R):
    """Curve lengths between the pose pairs A[i] -> B[i] (m, 3)."""
    out = np.empty(A.shape[0])
    kinds = np.empty(5, np.int64)
    lens = np.empty(5)
    for i in range(A.shape[0]):
        out[i] = word(kind, A[i], B[i], R, kinds, lens)
    return out


@njit(cache=True)
def interpolate(kind, A, B, R, T, out):
    """out[i] = the pose at fraction T[i] of the curve A[i] -> B[i]."""
    kinds = np.empty(5, np.int64)
    lens = np.empty(5)
    p = np.empty(3)
    for i in range(A.shape[0]):
        L = word(kind, A[i], B[i], R, kinds, lens)
        pose_along(A[i], kinds, lens, R, T[i] * L, p)
        out[i, 0], out[i, 1], out[i, 2] = p[0], p[1], p[2]


class Curve:
    """One shortest curve from q0 to q1 in world units."""

    def __init__(self, kind: str, q0, q1, R: float):
        self.kind, self.R = kind, float(R)
        self.q0 = np.asarray(q0, float).copy()
        self.kinds = np.empty(5, np.int64)
        self.lens = np.empty(5)
        self.length = float(word(0 if kind == "dubins" else 1, self.q0, np.asarray(q1, float), self.R,
                                 self.kinds, self.lens))

    @property
    def segments(self) -> list[tuple[str, float]]:
        """[(kind 'L' | 'S' | 'R', signed length in world units), ...], without the segments of
        rounding-error length (at most `NEGLIGIBLE` turning radii): a word may end an arc with
        one of ~1e-16 driven the other way, which is no cusp."""
        return [("LSR"[k], float(v) * self.R) for k, v in zip(self.kinds, self.lens)
                if k != N_ and abs(v) > NEGLIGIBLE]

    def pose_at(self, s: float) -> np.ndarray:
        out = np.empty(3)
        pose_along(self.q0, self.kinds, self.lens, self.R, min(max(float(s), 0.0), self.length), out)
        return out

    def cusps(self) -> list[float]:
        """Arc lengths where the driving direction changes."""
        out, s, prev = [], 0.0, 0.0
        for _, v in self.segments:
            if prev != 0.0 and np.sign(v) != np.sign(prev):
                out.append(s)
            s += abs(v)
            prev = v
        return out

    def sample(self, step: float, dtheta: float) -> np.ndarray:
        """Poses along the curve at most `step` apart in arc length and `dtheta` in heading,
        every segment end (so every cusp) included; first = q0, last = the end pose."""
        ss = [0.0]
        s = 0.0
        for k, v in self.segments:
            n = max(1, int(math.ceil(abs(v) / step)))
            if k != "S":
                n = max(n, int(math.ceil(abs(v) / self.R / dtheta)))
            ss.extend(s + abs(v) * np.arange(1, n + 1) / n)
            s += abs(v)
        ss[-1] = self.length  # the end pose itself, negligible segments included
        return np.array([self.pose_at(t) for t in ss])


@on_warm_up("curves")
def _warm_up(kind: str) -> None:
    A = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.5]])
    B = np.array([[3.0, 1.0, 1.0], [-2.0, 0.0, -2.0]])
    out = np.empty((2, 3))
    for kind in (0, 1):
        distances(kind, A, B, 1.5)
        nearest_by_curve(kind, A, np.arange(2, dtype=np.int64), B[0], 1.5)
        interpolate(kind, A, B, 1.5, np.array([0.3, 0.7]), out)
        c = Curve("dubins" if kind == 0 else "reeds-shepp", A[0], B[0], 1.5)  # word, pose_along from Python
        c.sample(0.5, 0.3)
        p = np.empty(3)
        pose_along_segment(0.0, 0.0, 0.0, L_, 0.5, 1.5, p)
