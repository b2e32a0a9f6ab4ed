"""Compiled (numba) kernels for ONE state or ONE motion: what OMPL's callbacks call.

Same geometry and contact rule as `_kernels.py` (the batch kernels) and `geometry.py`: a body
touching an obstacle collides.  Each entry point is one compiled call with no allocation:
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
from numba import njit

from ._kernels import _aabb_gap, _pt_seg2

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


# ---- primitives: contact tests and distances to one convex obstacle (its first k rows) ----------
@njit(cache=True)
def _seg_hit(ax, ay, bx, by, V, k):
    """Segment ab touches or overlaps convex CCW polygon V (separating axis test)."""
    for j in range(k):
        j2 = j + 1 if j + 1 < k else 0
        nx, ny = V[j2, 1] - V[j, 1], V[j, 0] - V[j2, 0]
        cj = nx * V[j, 0] + ny * V[j, 1]
        if nx * ax + ny * ay > cj and nx * bx + ny * by > cj:
            return False
    sx, sy = ay - by, bx - ax
    pos = False
    neg = False
    for j in range(k):
        w = sx * (V[j, 0] - ax) + sy * (V[j, 1] - ay)
        if w >= 0.0:
            pos = True
        if w <= 0.0:
            neg = True
    return pos and neg


@njit(cache=True)
def _seg_dist(ax, ay, bx, by, V, k, best):
    """Distance from segment ab to polygon V, 0 on contact; `best` when it cannot be closer."""
    if _seg_hit(ax, ay, bx, by, V, k):
        return 0.0
    d2 = best * best
    for j in range(k):
        j2 = j + 1 if j + 1 < k else 0
        d2 = min(d2, _pt_seg2(ax, ay, V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
        d2 = min(d2, _pt_seg2(bx, by, V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
        d2 = min(d2, _pt_seg2(V[j, 0], V[j, 1], ax, ay, bx, by))
    return math.sqrt(d2)


@njit(cache=True)
def _separates(A, ka, B, kb):
    """Some edge normal of convex CCW polygon A has all of B strictly outside."""
    for j in range(ka):
        j2 = j + 1 if j + 1 < ka else 0
        nx, ny = A[j2, 1] - A[j, 1], A[j, 0] - A[j2, 0]
        cj = nx * A[j, 0] + ny * A[j, 1]
        out = True
        for i in range(kb):
            if nx * B[i, 0] + ny * B[i, 1] <= cj:
                out = False
                break
        if out:
            return True
    return False


@njit(cache=True)
def _poly_hit(P, kb, V, k):
    """Convex CCW body P (kb rows) touches or overlaps convex CCW obstacle V (k rows)."""
    return not (_separates(V, k, P, kb) or _separates(P, kb, V, k))


@njit(cache=True)
def _poly_dist(P, kb, V, k, best):
    if _poly_hit(P, kb, V, k):
        return 0.0
    d2 = best * best
    for i in range(kb):
        i2 = i + 1 if i + 1 < kb else 0
        for j in range(k):
            j2 = j + 1 if j + 1 < k else 0
            d2 = min(d2, _pt_seg2(P[i, 0], P[i, 1], V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
            d2 = min(d2, _pt_seg2(V[j, 0], V[j, 1], P[i, 0], P[i, 1], P[i2, 0], P[i2, 1]))
    return math.sqrt(d2)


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
def arm_valid(q, base, L, bounds, V, K, lo, hi, P, cnt):
    """Every joint inside the bounds (walls may be touched) and no link touches an obstacle."""
    cnt[0] += 1
    n = q.shape[0]
    _arm_joints(q, base, L, P)
    for i in range(1, n + 1):
        if P[i, 0] < bounds[0] or P[i, 0] > bounds[1] or P[i, 1] < bounds[2] or P[i, 1] > bounds[3]:
            return False
    for i in range(n):
        ax, ay, bx, by = P[i, 0], P[i, 1], P[i + 1, 0], P[i + 1, 1]
        x0, x1, y0, y1 = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
        for o in range(V.shape[0]):
            if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) > 0.0:
                continue
            if _seg_hit(ax, ay, bx, by, V[o], K[o]):
                return False
    return True


@njit(cache=True)
def _link_clear(ax, ay, bx, by, w, cap, V, K, lo, hi):
    """Clearance of link ab (its far joint's wall clearance w), at most `cap`."""
    best = min(w, cap)
    x0, x1, y0, y1 = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
    for o in range(V.shape[0]):
        if best <= 0.0:
            break
        if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) >= best:
            continue
        best = min(best, _seg_dist(ax, ay, bx, by, V[o], K[o], best))
    return max(best, 0.0)


@njit(cache=True)
def arm_clearance(q, cap, base, L, bounds, V, K, lo, hi, P, parts, cnt):
    """Per-link clearance into `parts` (link i to the obstacles and its far joint to the walls,
    each at most `cap`); returns their minimum.  All zeros when a joint is out of bounds."""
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
        parts[i] = _link_clear(P[i, 0], P[i, 1], bx, by, w, cap, V, K, lo, hi)
        m = min(m, parts[i])
    return m


@njit(cache=True)
def _arm_radius(parts, M, eps):
    r = np.inf
    for i in range(M.shape[0]):
        if M[i] > 0.0:
            r = min(r, (parts[i] - eps) / M[i])
    return r


@njit(cache=True)
def arm_motion(a, b, base, L, bounds, V, K, lo, hi, lever_parts, eps, max_evals, P, parts, W, stack, cnt):
    """Certified straight joint-space motion a -> b (each joint the shortest way round).

    W (3, n) work rows: joint differences, per-link sweep bounds, the current state.
    Gaps are processed breadth-first (midpoints first: a collision shows in few evaluations);
    `stack` is their ring buffer."""
    cnt[1] += 1
    n = a.shape[0]
    D, M, q = W[0], W[1], W[2]
    for j in range(n):
        D[j] = _wrap(b[j] - a[j])
        M[j] = 0.0
    for i in range(n):  # a point of link i moves at most sum_k |dq_k| * lever_parts[k, i]
        for k in range(i + 1):
            M[i] += abs(D[k]) * lever_parts[k, i]
    inf = np.inf
    if arm_clearance(a, inf, base, L, bounds, V, K, lo, hi, P, parts, cnt) <= eps:
        return False
    r0 = _arm_radius(parts, M, eps)
    if arm_clearance(b, inf, base, L, bounds, V, K, lo, hi, P, parts, cnt) <= eps:
        return False
    if r0 >= 1.0:
        return True
    r1 = _arm_radius(parts, M, eps)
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
        if arm_clearance(q, inf, base, L, bounds, V, K, lo, hi, P, parts, cnt) <= eps:
            return False
        if evals > max_evals or count + 2 > cap:
            return False  # not certified within the budget: reject
        r = _arm_radius(parts, M, eps)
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
def _box(P, kb):
    x0, x1, y0, y1 = P[0, 0], P[0, 0], P[0, 1], P[0, 1]
    for i in range(1, kb):
        x0, x1 = min(x0, P[i, 0]), max(x1, P[i, 0])
        y0, y1 = min(y0, P[i, 1]), max(y1, P[i, 1])
    return x0, y0, x1, y1


@njit(cache=True)
def poly_valid(q, local, walls, bounds, V, K, lo, hi, P, cnt):
    cnt[0] += 1
    kb = local.shape[0]
    _place(q[0], q[1], q[2], local, P)
    if _poly_wall(q[0], q[1], P, kb, walls, bounds) < 0.0:
        return False
    x0, y0, x1, y1 = _box(P, kb)
    for o in range(V.shape[0]):
        if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) > 0.0:
            continue
        if _poly_hit(P, kb, V[o], K[o]):
            return False
    return True


@njit(cache=True)
def _poly_clear(x, y, th, cap, local, walls, bounds, V, K, lo, hi, P):
    kb = local.shape[0]
    _place(x, y, th, local, P)
    w = _poly_wall(x, y, P, kb, walls, bounds)
    if w < 0.0 or (w == 0.0 and walls):
        return 0.0
    best = min(w, cap)
    x0, y0, x1, y1 = _box(P, kb)
    for o in range(V.shape[0]):
        if best <= 0.0:
            break
        if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) >= best:
            continue
        best = min(best, _poly_dist(P, kb, V[o], K[o], best))
    return max(best, 0.0)


@njit(cache=True)
def poly_clearance(q, cap, local, walls, bounds, V, K, lo, hi, P, cnt):
    """Distance from the body to the nearest obstacle (and wall, for the car), at most `cap`."""
    cnt[0] += 1
    return _poly_clear(q[0], q[1], q[2], cap, local, walls, bounds, V, K, lo, hi, P)


@njit(cache=True)
def poly_motion(a, b, rho, local, walls, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Certified straight SE(2) motion a -> b (heading the shortest way round); every body
    point moves at most |dxy| + rho |dtheta| (rho: the farthest body point from the pose)."""
    cnt[1] += 1
    dx, dy, dth = b[0] - a[0], b[1] - a[1], _wrap(b[2] - a[2])
    M = math.hypot(dx, dy) + rho * abs(dth)
    cnt[0] += 1
    ca = _poly_clear(a[0], a[1], a[2], np.inf, local, walls, bounds, V, K, lo, hi, P)
    if ca <= eps:
        return False
    cnt[0] += 1
    cb = _poly_clear(b[0], b[1], b[2], np.inf, local, walls, bounds, V, K, lo, hi, P)
    if cb <= eps:
        return False
    if M == 0.0:
        return True
    cap = stack.shape[0]
    stack[0, 0], stack[0, 1] = (ca - eps) / M, 1.0 - (cb - eps) / M
    top = 1
    evals = 0
    while top > 0:
        top -= 1
        l, h = stack[top, 0], stack[top, 1]
        if l >= h:
            continue
        t = 0.5 * (l + h)
        evals += 1
        cnt[0] += 1
        c = _poly_clear(a[0] + t * dx, a[1] + t * dy, _wrap(a[2] + t * dth), np.inf, local, walls, bounds,
                        V, K, lo, hi, P)
        if c <= eps or evals > max_evals or top + 2 > cap:
            return False
        r = (c - eps) / M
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
def needle_arc(q, omega, T, c0, c1, v, rho, local, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt):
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
        c0 = _poly_clear(x, y, th, np.inf, local, False, bounds, V, K, lo, hi, P)
    if c0 <= eps:
        return False
    if c0 - eps >= M:
        return True
    if c1 < 0.0:
        ex, ey, eth = _arc(x, y, th, omega, T, v)
        cnt[0] += 1
        c1 = _poly_clear(ex, ey, eth, np.inf, local, False, bounds, V, K, lo, hi, P)
    if c1 <= eps:
        return False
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
        px, py, pth = _arc(x, y, th, omega, t * T, v)
        evals += 1
        cnt[0] += 1
        c = _poly_clear(px, py, pth, np.inf, local, False, bounds, V, K, lo, hi, P)
        if c <= eps or evals > max_evals or top + 2 > cap:
            return False
        r = (c - eps) / M
        stack[top, 0], stack[top, 1] = l, t - r
        stack[top + 1, 0], stack[top + 1, 1] = t + r, h
        top += 2
    return True
