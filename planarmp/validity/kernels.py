"""Compiled (numba) kernels for ONE state or ONE motion: what OMPL's callbacks call.

Same geometry and contact rule as `geometry.py` (numpy): a body touching an obstacle collides.
The batch kernels (`batch_kernels.py`) loop over these per-state functions.  Each entry point is one
compiled call with no allocation:
the caller owns the work arrays (`P` body points, `parts` per-link clearances, `stack` the
bisection cover's gaps) and an int64 counter array `cnt` = [state evaluations, motions].

Motions are certified by the bisection cover: a state with (per-part) clearance c certifies
every state of the motion within (c - eps) / M of it, M bounding how far any point of that
part travels over the whole motion; midpoints of uncovered gaps are evaluated until none
is left, and a motion the budget `max_evals` cannot certify is rejected (conservative).
"""
from __future__ import annotations

import math

import numpy as np

from ..jit.compiled import njit
from ..spaces.angle_kernels import wrap_angle as _wrap
from ..spaces.base import TWO_PI
from ..spaces.curves import pose_along_segment, word
from .primitives import (
    _aabb_gap,
    _links_dist,
    _poly_dist,
    _poly_hit,
    _seg_dist,
    _seg_hit,
    _self_hit,
)

#: clearance evaluations one motion check may spend before it is rejected (conservative)
MAX_EVALS = 100_000


# ---- the arm: links are segments from the base ------------------------------------------------
@njit(cache=True)
def _arm_joints(q, base, L, P):
    """Joint positions into P (n+1, 2): base, ..., end effector."""
    x, y, th = base[0], base[1], 0.0
    P[0, 0], P[0, 1] = x, y
    for i in range(q.shape[0]):
        th += q[i]
        x += L[i] * math.cos(th)
        y += L[i] * math.sin(th)
        P[i + 1, 0], P[i + 1, 1] = x, y


@njit(cache=True)
def arm_valid(q, base, L, sc, bounds, G, K, lo, hi, P, cnt):
    """Every joint inside the bounds (walls may be touched), no link touches an obstacle, and
    with self-collision on (sc) no two links that are not neighbours touch."""
    cnt[0] += 1
    n = q.shape[0]
    _arm_joints(q, base, L, P)
    for i in range(1, n + 1):
        if P[i, 0] < bounds[0] or P[i, 0] > bounds[1] or P[i, 1] < bounds[2] or P[i, 1] > bounds[3]:
            return False
    for i in range(n):
        ax, ay, bx, by = P[i, 0], P[i, 1], P[i + 1, 0], P[i + 1, 1]
        x0, x1, y0, y1 = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
        for o in range(G.shape[0]):
            if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) > 0.0:
                continue
            if _seg_hit(ax, ay, bx, by, G[o], K[o]):
                return False
    return not (sc and _self_hit(P, n))


@njit(cache=True)
def _link_clear(ax, ay, bx, by, w, cap, G, K, lo, hi):
    """Clearance of link ab (its far joint's wall clearance w), at most `cap`."""
    best = min(w, cap)
    x0, x1, y0, y1 = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
    for o in range(G.shape[0]):
        if best <= 0.0:
            break
        if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) >= best:
            continue
        best = min(best, _seg_dist(ax, ay, bx, by, G[o], K[o], best))
    return max(best, 0.0)


@njit(cache=True)
def arm_clearance(q, cap, base, L, sc, bounds, G, K, lo, hi, P, parts, cnt):
    """Per-link clearance into `parts` (link i to the obstacles and its far joint to the walls,
    each at most `cap`); returns their minimum.  All zeros when a joint is out of bounds.

    With self-collision on (sc), link i's part is also at most half its distance to every link
    that is not its neighbour: if both links move less than their halves, they cannot meet,
    so a per-part cover stays sound."""
    cnt[0] += 1
    n = q.shape[0]
    _arm_joints(q, base, L, P)
    m = np.inf
    for i in range(n):
        bx, by = P[i + 1, 0], P[i + 1, 1]
        w = min(bx - bounds[0], bounds[1] - bx, by - bounds[2], bounds[3] - by)
        if w < 0.0:
            for j in range(n):
                parts[j] = 0.0
            return 0.0
        parts[i] = _link_clear(P[i, 0], P[i, 1], bx, by, w, cap, G, K, lo, hi)
    if sc:
        for i in range(n - 2):
            for j in range(i + 2, n):
                h = 0.5 * _links_dist(P, i, j, 2.0 * max(parts[i], parts[j]))
                parts[i] = min(parts[i], h)
                parts[j] = min(parts[j], h)
    for i in range(n):
        m = min(m, parts[i])
    return m


@njit(cache=True)
def _arm_radius(q, f, M, eps, base, L, sc, bounds, G, K, lo, hi, P):
    """The fraction of the motion certified on either side of state q, at most f; -1 when q's
    clearance is <= eps.  Link i certifies (c_i - eps) / M_i; once a radius r is known, link i
    only needs clearance up to eps + r M_i to matter, so its distance loops stop early there.
    With self-collision on (sc), links i and j at distance d certify (d - eps) / (M_i + M_j):
    their distance shrinks at most by the sum of their travels."""
    n = q.shape[0]
    _arm_joints(q, base, L, P)
    r = f
    for i in range(n):
        bx, by = P[i + 1, 0], P[i + 1, 1]
        w = min(bx - bounds[0], bounds[1] - bx, by - bounds[2], bounds[3] - by)
        if w <= eps:
            return -1.0
        cap = eps + r * M[i] if M[i] > 0.0 else 2.0 * eps
        c = _link_clear(P[i, 0], P[i, 1], bx, by, w, cap * (1.0 + 1e-12), G, K, lo, hi)
        if c <= eps:
            return -1.0
        if M[i] > 0.0:
            r = min(r, (c - eps) / M[i])
    if sc:
        for i in range(n - 2):
            for j in range(i + 2, n):
                S = M[i] + M[j]
                cap = eps + r * S if S > 0.0 else 2.0 * eps
                d = _links_dist(P, i, j, cap * (1.0 + 1e-12))
                if d <= eps:
                    return -1.0
                if S > 0.0:
                    r = min(r, (d - eps) / S)
    return r


@njit(cache=True)
def _arm_sweeps(a, b, lever_parts, D, M):
    """Joint differences D = b - a (wrapped) and per-link sweep bounds M: a point of link i
    moves at most sum_k |dq_k| * lever_parts[k, i]."""
    n = a.shape[0]
    for j in range(n):
        D[j] = _wrap(b[j] - a[j])
        M[j] = 0.0
    for i in range(n):
        for k in range(i + 1):
            M[i] += abs(D[k]) * lever_parts[k, i]


@njit(cache=True)
def arm_motion(a, b, base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, max_evals, P, parts, W, stack, cnt):
    """Certified straight joint-space motion a -> b (each joint the shortest way round).

    W (3, n) work rows: joint differences, per-link sweep bounds, the current state.
    Gaps are processed breadth-first (midpoints first: a collision shows in few evaluations);
    `stack` is their ring buffer."""
    cnt[1] += 1
    D, M = W[0], W[1]
    _arm_sweeps(a, b, lever_parts, D, M)
    cnt[0] += 1
    r0 = _arm_radius(a, 1.0, M, eps, base, L, sc, bounds, G, K, lo, hi, P)
    if r0 < 0.0:
        return False
    cnt[0] += 1
    r1 = _arm_radius(b, 1.0, M, eps, base, L, sc, bounds, G, K, lo, hi, P)
    if r1 < 0.0:
        return False
    return _arm_cover(a, r0, r1, base, L, sc, bounds, G, K, lo, hi, eps, max_evals, P, W, stack, cnt)


@njit(cache=True)
def _known_radius(c, M, eps):
    """The fraction certified around an end whose per-link clearances c are known (> eps)."""
    r = 1.0
    for i in range(M.shape[0]):
        if M[i] > 0.0:
            r = min(r, (c[i] - eps) / M[i])
    return r


@njit(cache=True)
def arm_motion_known(a, b, ca, cb, base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, max_evals, P, W, stack, cnt):
    """`arm_motion` for ends whose per-link clearances ca, cb (each > eps, possibly capped) are
    already known: the cover starts from them instead of evaluating the ends again."""
    cnt[1] += 1
    D, M = W[0], W[1]
    _arm_sweeps(a, b, lever_parts, D, M)
    return _arm_cover(a, _known_radius(ca, M, eps), _known_radius(cb, M, eps), base, L, sc, bounds, G, K, lo, hi, eps,
                      max_evals, P, W, stack, cnt)


@njit(cache=True)
def _arm_cover(a, r0, r1, base, L, sc, bounds, G, K, lo, hi, eps, max_evals, P, W, stack, cnt):
    """Certify the gap (r0, 1 - r1) of the motion a -> a + D (W[0]: D, W[1]: sweeps M)."""
    n = a.shape[0]
    D, M, q = W[0], W[1], W[2]
    cap = stack.shape[0]
    stack[0, 0], stack[0, 1] = r0, 1.0 - r1
    head, count = 0, 1
    evals = 0
    while count > 0:
        l, h = stack[head, 0], stack[head, 1]
        head = (head + 1) % cap
        count -= 1
        if l >= h:
            continue
        t = 0.5 * (l + h)
        for j in range(n):
            q[j] = _wrap(a[j] + t * D[j])
        evals += 1
        cnt[0] += 1
        f = 0.5 * (h - l)
        r = _arm_radius(q, f, M, eps, base, L, sc, bounds, G, K, lo, hi, P)
        if r < 0.0:
            return False
        if r >= f:
            continue  # the whole gap is certified
        if evals > max_evals or count + 2 > cap:
            return False  # not certified within the budget: reject
        tail = (head + count) % cap
        stack[tail, 0], stack[tail, 1] = l, t - r
        tail = (tail + 1) % cap
        stack[tail, 0], stack[tail, 1] = t + r, h
        count += 2
    return True


# ---- rigid polygon bodies: the car (walls in the clearance) and the needle (tip in bounds) -------
@njit(cache=True)
def _place(x, y, th, local, P):
    c, s = math.cos(th), math.sin(th)
    for i in range(local.shape[0]):
        P[i, 0] = x + c * local[i, 0] - s * local[i, 1]
        P[i, 1] = y + s * local[i, 0] + c * local[i, 1]


@njit(cache=True)
def _poly_wall(x, y, P, kb, walls, bounds):
    """Wall clearance: of every body point (walls) or of the point (x, y) only (the needle's tip,
    inf when inside)."""
    if walls:
        w = np.inf
        for i in range(kb):
            w = min(w, P[i, 0] - bounds[0], bounds[1] - P[i, 0], P[i, 1] - bounds[2], bounds[3] - P[i, 1])
        return w
    if x < bounds[0] or x > bounds[1] or y < bounds[2] or y > bounds[3]:
        return -1.0
    return np.inf


@njit(cache=True)
def _part_end(local, s, kb):
    """The end (exclusive) of the body part whose first row is s: rows of `local` (x, y, part)
    with the same part index."""
    e = s + 1
    while e < kb and local[e, 2] == local[s, 2]:
        e += 1
    return e


@njit(cache=True)
def _box(P, s, e):
    x0, x1, y0, y1 = P[s, 0], P[s, 0], P[s, 1], P[s, 1]
    for i in range(s + 1, e):
        x0, x1 = min(x0, P[i, 0]), max(x1, P[i, 0])
        y0, y1 = min(y0, P[i, 1]), max(y1, P[i, 1])
    return x0, y0, x1, y1


@njit(cache=True)
def poly_valid(q, local, walls, bounds, G, K, lo, hi, P, cnt):
    cnt[0] += 1
    kb = local.shape[0]
    _place(q[0], q[1], q[2], local, P)
    if _poly_wall(q[0], q[1], P, kb, walls, bounds) < 0.0:
        return False
    s = 0
    while s < kb:
        e = _part_end(local, s, kb)
        x0, y0, x1, y1 = _box(P, s, e)
        for o in range(G.shape[0]):
            if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) > 0.0:
                continue
            if _poly_hit(P, s, e, G[o], K[o]):
                return False
        s = e
    return True


@njit(cache=True)
def _poly_clear(x, y, th, cap, local, walls, bounds, G, K, lo, hi, P):
    kb = local.shape[0]
    _place(x, y, th, local, P)
    w = _poly_wall(x, y, P, kb, walls, bounds)
    if w < 0.0 or (w == 0.0 and walls):
        return 0.0
    best = min(w, cap)
    s = 0
    while s < kb and best > 0.0:
        e = _part_end(local, s, kb)
        x0, y0, x1, y1 = _box(P, s, e)
        for o in range(G.shape[0]):
            if best <= 0.0:
                break
            if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) >= best:
                continue
            best = min(best, _poly_dist(P, s, e, G[o], K[o], best))
        s = e
    return max(best, 0.0)


@njit(cache=True)
def poly_clearance(q, cap, local, walls, bounds, G, K, lo, hi, P, cnt):
    """Distance from the body to the nearest obstacle (and wall, for the car), at most `cap`."""
    cnt[0] += 1
    return _poly_clear(q[0], q[1], q[2], cap, local, walls, bounds, G, K, lo, hi, P)


@njit(cache=True)
def poly_motion(a, b, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Certified straight SE(2) motion a -> b (heading the shortest way round); every body
    point moves at most |dxy| + rho |dtheta| (rho: the farthest body point from the pose)."""
    cnt[1] += 1
    cnt[0] += 1
    ca = _poly_clear(a[0], a[1], a[2], np.inf, local, walls, bounds, G, K, lo, hi, P)
    if ca <= eps:
        return False
    cnt[0] += 1
    cb = _poly_clear(b[0], b[1], b[2], np.inf, local, walls, bounds, G, K, lo, hi, P)
    if cb <= eps:
        return False
    return _poly_cover(a, b, ca, cb, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt)


@njit(cache=True)
def poly_motion_known(a, b, ca, cb, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt):
    """`poly_motion` for ends whose clearances ca, cb (> eps, possibly capped) are known."""
    cnt[1] += 1
    return _poly_cover(a, b, ca, cb, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt)


@njit(cache=True)
def _poly_cover(a, b, ca, cb, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt):
    """The straight motion a -> b between ends of clearances ca, cb (> eps), certified."""
    dx, dy, dth = b[0] - a[0], b[1] - a[1], _wrap(b[2] - a[2])
    M = math.hypot(dx, dy) + rho * abs(dth)
    if M == 0.0:
        return True
    return _rigid_cover(a[0], a[1], a[2], dx, dy, dth, 0.0, 0.0, 0.0, False, M, ca, cb, local, walls, bounds,
                        G, K, lo, hi, eps, max_evals, P, stack, cnt)


@njit(cache=True)
def _rigid_cover(x, y, th, dx, dy, dth, omega, T, v, arc, M, c0, c1, local, walls, bounds, G, K, lo, hi, eps,
                 max_evals, P, stack, cnt):
    """Bisection cover of a rigid body's motion from (x, y, th): the straight one by
    (dx, dy, dth), or (arc) the needle's arc at turn rate omega for time T and speed v; M
    bounds every body point's travel, c0 / c1 are the end clearances (> eps).  Gaps are kept
    on a stack (depth first)."""
    cap = stack.shape[0]
    stack[0, 0], stack[0, 1] = (c0 - eps) / M, 1.0 - (c1 - eps) / M
    top = 1
    evals = 0
    while top > 0:
        top -= 1
        l, h = stack[top, 0], stack[top, 1]
        if l >= h:
            continue
        t = 0.5 * (l + h)
        if arc:
            px, py, pth = _arc(x, y, th, omega, t * T, v)
        else:
            px, py, pth = x + t * dx, y + t * dy, _wrap(th + t * dth)
        evals += 1
        cnt[0] += 1
        f = 0.5 * (h - l)
        c = _poly_clear(px, py, pth, (eps + f * M) * (1.0 + 1e-12), local, walls, bounds, G, K, lo, hi, P)
        if c <= eps:
            return False
        r = (c - eps) / M
        if r >= f:
            continue  # the whole gap is certified (a clearance capped at eps + f M suffices)
        if evals > max_evals or top + 2 > cap:
            return False
        stack[top, 0], stack[top, 1] = l, t - r
        stack[top + 1, 0], stack[top + 1, 1] = t + r, h
        top += 2
    return True


# ---- the needle: exact arcs ----------------------------------------------------------------------
@njit(cache=True)
def _arc(x, y, th, omega, t, v):
    """Tip pose after time t at turn rate omega from (x, y, th), exact (unicycle)."""
    if abs(omega) < 1e-12:
        return x + v * t * math.cos(th), y + v * t * math.sin(th), th
    th1 = th + omega * t
    return x + v / omega * (math.sin(th1) - math.sin(th)), y - v / omega * (math.cos(th1) - math.cos(th)), \
        _wrap(th1)


@njit(cache=True)
def needle_propagate(q, omega, t, v, out):
    out[0], out[1], out[2] = _arc(q[0], q[1], q[2], omega, t, v)


@njit(cache=True)
def _inside(x, y, bounds):
    return bounds[0] <= x <= bounds[1] and bounds[2] <= y <= bounds[3]


@njit(cache=True)
def tip_arc_in_bounds(x, y, th, omega, T, v, bounds):
    """Exact: the tip stays inside the bounds along the arc (its ends, and every axis extreme
    of its circle that the arc passes)."""
    if min(x - bounds[0], bounds[1] - x, y - bounds[2], bounds[3] - y) > v * T:
        return True  # the tip travels v * T at most
    ex, ey, _ = _arc(x, y, th, omega, T, v)
    if not (_inside(x, y, bounds) and _inside(ex, ey, bounds)):
        return False
    if abs(omega) <= 1e-12:
        return True
    dth = abs(omega * T)
    for k in range(4):
        target = k * 0.5 * math.pi
        delta = (target - th) % TWO_PI if omega > 0 else (th - target) % TWO_PI
        if delta <= dth:
            px, py, _ = _arc(x, y, th, omega, delta / abs(omega), v)
            if not _inside(px, py, bounds):
                return False
    return True


@njit(cache=True)
def needle_arc(q, omega, T, c0, c1, v, rho, local, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Certified arc from tip state q, turn rate omega, time T: the tip stays in the bounds
    (exact) and the body touches nothing (bisection cover; body points move at most
    v + rho |omega| per unit time).  c0, c1: known end clearances, or negative to compute."""
    cnt[1] += 1
    x, y, th = q[0], q[1], q[2]
    if not tip_arc_in_bounds(x, y, th, omega, T, v, bounds):
        return False
    M = (v + rho * abs(omega)) * T
    if c0 < 0.0:
        cnt[0] += 1
        c0 = _poly_clear(x, y, th, np.inf, local, False, bounds, G, K, lo, hi, P)
    if c0 <= eps:
        return False
    if c0 - eps >= M:
        return True
    if c1 < 0.0:
        ex, ey, eth = _arc(x, y, th, omega, T, v)
        cnt[0] += 1
        c1 = _poly_clear(ex, ey, eth, np.inf, local, False, bounds, G, K, lo, hi, P)
    if c1 <= eps:
        return False
    return _rigid_cover(x, y, th, 0.0, 0.0, 0.0, omega, T, v, True, M, c0, c1, local, False, bounds, G, K, lo, hi,
                        eps, max_evals, P, stack, cnt)


# ---- car-like cars: Dubins / Reeds-Shepp curves ---------------------------------------------------
@njit(cache=True)
def curve_motion(ckind, a, b, R, rho, local, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Certified motion of a car-like car along the shortest curve a -> b (ckind 0: Dubins,
    1: Reeds-Shepp, turning radius R).  Each segment of the curve is an exact arc (or straight)
    driven forward or in reverse; a body point moves at most |ds| (1 + rho / R) along a turn
    and |ds| along a straight, the bound of the same bisection cover as every other motion."""
    cnt[1] += 1
    kinds = np.empty(5, np.int64)
    lens = np.empty(5)
    word(ckind, a, b, R, kinds, lens)
    x, y, th = a[0], a[1], a[2]
    cnt[0] += 1
    c0 = _poly_clear(x, y, th, np.inf, local, True, bounds, G, K, lo, hi, P)
    if c0 <= eps:
        return False
    out = np.empty(3)
    for i in range(5):
        k = kinds[i]
        if k == 3:
            break
        seg = lens[i]
        if seg == 0.0:
            continue
        T = abs(seg) * R  # arc length, driven at unit speed
        v = 1.0 if seg > 0 else -1.0
        omega = 0.0 if k == 1 else (v / R if k == 0 else -v / R)
        pose_along_segment(x, y, th, k, seg, R, out)
        ex, ey, eth = out[0], out[1], out[2]
        cnt[0] += 1
        c1 = _poly_clear(ex, ey, eth, np.inf, local, True, bounds, G, K, lo, hi, P)
        if c1 <= eps:
            return False
        M = T * (1.0 + (rho / R if k != 1 else 0.0))
        if c0 - eps < M and c1 - eps < M:
            if not _rigid_cover(x, y, th, 0.0, 0.0, 0.0, omega, T, v, True, M, c0, c1, local, True, bounds, G, K, lo,
                                hi, eps, max_evals, P, stack, cnt):
                return False
        x, y, th, c0 = ex, ey, eth, c1
    return True


@njit(cache=True)
def car_arc(q, omega, T, v, c0, R, rho, local, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt, out):
    """Certified motion of a car-like car from q along one arc: turn rate omega (rad per unit
    length; 0 straight), arc length T, driving direction v (+1 forward, -1 reverse); the end
    pose goes to out.  c0: q's clearance if known (else negative).  Returns the end clearance,
    or -1 when the motion touches something (body points move at most T (1 + rho |omega|))."""
    cnt[1] += 1
    x, y, th = q[0], q[1], q[2]
    if c0 < 0.0:
        cnt[0] += 1
        c0 = _poly_clear(x, y, th, np.inf, local, True, bounds, G, K, lo, hi, P)
    if c0 <= eps:
        return -1.0
    ex, ey, eth = _arc(x, y, th, v * omega, T, v)
    out[0], out[1], out[2] = ex, ey, eth
    cnt[0] += 1
    c1 = _poly_clear(ex, ey, eth, np.inf, local, True, bounds, G, K, lo, hi, P)
    if c1 <= eps:
        return -1.0
    M = T * (1.0 + rho * abs(omega))
    if c0 - eps < M and c1 - eps < M:
        if not _rigid_cover(x, y, th, 0.0, 0.0, 0.0, v * omega, T, v, True, M, c0, c1, local, True, bounds, G, K, lo,
                            hi, eps, max_evals, P, stack, cnt):
            return -1.0
    return c1
