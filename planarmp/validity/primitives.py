"""Geometric primitives of the compiled checkers (numba): obstacles packed once, contact tests and
distances of a segment or a convex body part against one convex obstacle, and of two segments.

Same arithmetic and contact rule as `geometry.py` (numpy): touching collides.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..jit.compiled import njit

# ---- obstacles, packed once -------------------------------------------------------------------
#: columns of the packed obstacle edges G (O, k, 9), row j of obstacle o = its edge v_j -> v_j+1
VX, VY, EX, EY, IL2, NX, NY, NC, INORM = range(9)


def pack_obstacles(V: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Per edge: start vertex, edge vector, 1/|e|^2, outward normal n = (ey, -ex) (not unit: the
    same arithmetic as geometry.py, so the contact rule is bit for bit the same), its offset
    n.v and 1/|n|.  V (O, k, 2) CCW vertices, K (O,) real vertex counts; padding rows unused."""
    O, k = V.shape[:2]
    G = np.zeros((O, max(k, 1), 9))
    for o in range(O):
        n = int(K[o])
        P = V[o, :n]
        E = np.roll(P, -1, axis=0) - P
        ll = (E * E).sum(1)
        G[o, :n, VX], G[o, :n, VY] = P[:, 0], P[:, 1]
        G[o, :n, EX], G[o, :n, EY] = E[:, 0], E[:, 1]
        G[o, :n, IL2] = 1.0 / ll
        G[o, :n, NX], G[o, :n, NY] = E[:, 1], -E[:, 0]
        G[o, :n, NC] = E[:, 1] * P[:, 0] - E[:, 0] * P[:, 1]
        G[o, :n, INORM] = 1.0 / np.sqrt(ll)
    return G


class PackedScene(NamedTuple):
    """A scene as the kernels read it: bounds [x0, x1, y0, y1], packed edges G, vertex counts K,
    obstacle boxes lo / hi."""

    bounds: np.ndarray
    G: np.ndarray
    K: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


def pack_scene(scene) -> PackedScene:
    """Pack a Scene once for every compiled checker and planner that uses it."""
    from ..geometry import ObstacleSet
    ob = ObstacleSet.from_polygons(scene.obstacles)
    K = np.ascontiguousarray(ob.K, np.int64)
    (x0, x1), (y0, y1) = scene.bounds
    return PackedScene(np.array([x0, x1, y0, y1], float), pack_obstacles(ob.V, K), K,
                       np.ascontiguousarray(ob.lo), np.ascontiguousarray(ob.hi))


# ---- primitives: contact tests and distances to one convex obstacle (its first k rows of G) -----
@njit(cache=True)
def _pt_seg2(px, py, ax, ay, ex, ey, il2):
    """Squared distance from p to the segment a -> a + e (il2 = 1/|e|^2, 0 for a point)."""
    t = ((px - ax) * ex + (py - ay) * ey) * il2
    t = min(max(t, 0.0), 1.0)
    dx, dy = ax + t * ex - px, ay + t * ey - py
    return dx * dx + dy * dy


@njit(cache=True)
def _seg_sep(ax, ay, bx, by, G, k):
    """max over the obstacle's edges of the smaller signed distance of a and b to the edge's line:
    > 0 iff an edge separates, and a lower bound on the segment's distance to the polygon."""
    lb = -np.inf
    for j in range(k):
        sa = G[j, NX] * ax + G[j, NY] * ay - G[j, NC]
        sb = G[j, NX] * bx + G[j, NY] * by - G[j, NC]
        lb = max(lb, min(sa, sb) * G[j, INORM])
    return lb


@njit(cache=True)
def _seg_axis_hit(ax, ay, bx, by, G, k):
    """With no obstacle edge separating: the segment's own normal decides (contact collides),
    and its direction, which separates a collinear segment obstacle lying beyond its ends."""
    sx, sy = ay - by, bx - ax
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    pos = False
    neg = False
    before = True
    after = True
    for j in range(k):
        vx, vy = G[j, VX] - ax, G[j, VY] - ay
        w = sx * vx + sy * vy
        if w >= 0.0:
            pos = True
        if w <= 0.0:
            neg = True
        t = dx * vx + dy * vy
        if t >= 0.0:
            before = False
        if t <= dd:
            after = False
    return pos and neg and not before and not after


@njit(cache=True)
def _seg_hit(ax, ay, bx, by, G, k):
    """Segment ab touches or overlaps the convex obstacle (separating axis test)."""
    return _seg_sep(ax, ay, bx, by, G, k) <= 0.0 and _seg_axis_hit(ax, ay, bx, by, G, k)


@njit(cache=True)
def _seg_dist(ax, ay, bx, by, G, k, best):
    """Distance from segment ab to the obstacle, 0 on contact; `best` when it cannot be closer."""
    lb = _seg_sep(ax, ay, bx, by, G, k)
    if lb >= best:
        return best
    if lb <= 0.0 and _seg_axis_hit(ax, ay, bx, by, G, k):
        return 0.0
    ex, ey = bx - ax, by - ay
    ll = ex * ex + ey * ey
    il2 = 1.0 / ll if ll > 0.0 else 0.0
    d2 = best * best
    for j in range(k):
        vx, vy, gx, gy, gl = G[j, VX], G[j, VY], G[j, EX], G[j, EY], G[j, IL2]
        d2 = min(d2, _pt_seg2(ax, ay, vx, vy, gx, gy, gl))
        d2 = min(d2, _pt_seg2(bx, by, vx, vy, gx, gy, gl))
        d2 = min(d2, _pt_seg2(vx, vy, ax, ay, ex, ey, il2))
    return math.sqrt(d2)


@njit(cache=True)
def _obst_sep(P, s, e, G, k):
    """max over the obstacle's edges of the body part's (rows s..e-1 of P) smallest signed
    distance to the edge line."""
    lb = -np.inf
    for j in range(k):
        m = np.inf
        for i in range(s, e):
            m = min(m, G[j, NX] * P[i, 0] + G[j, NY] * P[i, 1] - G[j, NC])
        lb = max(lb, m * G[j, INORM])
    return lb


@njit(cache=True)
def _body_sep(P, s, e, G, k):
    """max over the body part's edges (CCW) of the obstacle's smallest signed distance to the edge line."""
    lb = -np.inf
    for i in range(s, e):
        i2 = i + 1 if i + 1 < e else s
        nx, ny = P[i2, 1] - P[i, 1], P[i, 0] - P[i2, 0]
        c = nx * P[i, 0] + ny * P[i, 1]
        m = np.inf
        for j in range(k):
            m = min(m, nx * G[j, VX] + ny * G[j, VY] - c)
        lb = max(lb, m / math.sqrt(nx * nx + ny * ny))
    return lb


@njit(cache=True)
def _poly_hit(P, s, e, G, k):
    """The convex CCW body part P[s:e] touches or overlaps the convex obstacle."""
    return _obst_sep(P, s, e, G, k) <= 0.0 and _body_sep(P, s, e, G, k) <= 0.0


@njit(cache=True)
def _poly_dist(P, s, e, G, k, best):
    lb = _obst_sep(P, s, e, G, k)
    if lb >= best:
        return best
    if lb <= 0.0:
        lb = _body_sep(P, s, e, G, k)
        if lb <= 0.0:
            return 0.0
        if lb >= best:
            return best
    d2 = best * best
    for i in range(s, e):
        i2 = i + 1 if i + 1 < e else s
        px, py = P[i, 0], P[i, 1]
        ex, ey = P[i2, 0] - px, P[i2, 1] - py
        ll = ex * ex + ey * ey
        il2 = 1.0 / ll if ll > 0.0 else 0.0
        for j in range(k):
            d2 = min(d2, _pt_seg2(px, py, G[j, VX], G[j, VY], G[j, EX], G[j, EY], G[j, IL2]))
            d2 = min(d2, _pt_seg2(G[j, VX], G[j, VY], px, py, ex, ey, il2))
    return math.sqrt(d2)


@njit(cache=True)
def _aabb_gap(x0, y0, x1, y1, lo, hi):
    gx = max(lo[0] - x1, x0 - hi[0], 0.0)
    gy = max(lo[1] - y1, y0 - hi[1], 0.0)
    return math.sqrt(gx * gx + gy * gy)


# ---- segments against segments (the arm's links) ------------------------------------------------
@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    """Twice the signed area of the triangle abc (> 0: c left of a -> b)."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _segs_touch(ax, ay, bx, by, cx, cy, dx, dy):
    """Segments ab and cd touch or cross (an end on the other segment, or collinear overlap)."""
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    if ((o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0)) and ((o3 > 0.0 and o4 < 0.0) or (o3 < 0.0 and o4 > 0.0)):
        return True
    if o1 == 0.0 and min(ax, bx) <= cx <= max(ax, bx) and min(ay, by) <= cy <= max(ay, by):
        return True
    if o2 == 0.0 and min(ax, bx) <= dx <= max(ax, bx) and min(ay, by) <= dy <= max(ay, by):
        return True
    if o3 == 0.0 and min(cx, dx) <= ax <= max(cx, dx) and min(cy, dy) <= ay <= max(cy, dy):
        return True
    return o4 == 0.0 and min(cx, dx) <= bx <= max(cx, dx) and min(cy, dy) <= by <= max(cy, dy)


@njit(cache=True)
def _links_dist(P, i, j, best):
    """Distance between links i and j (joint rows P[i]-P[i+1], P[j]-P[j+1]), 0 when they touch;
    `best` when it cannot be closer (their boxes are that far apart)."""
    ax, ay, bx, by = P[i, 0], P[i, 1], P[i + 1, 0], P[i + 1, 1]
    cx, cy, dx, dy = P[j, 0], P[j, 1], P[j + 1, 0], P[j + 1, 1]
    gx = max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx), 0.0)
    gy = max(min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy), 0.0)
    if gx * gx + gy * gy >= best * best:
        return best
    if _segs_touch(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    ex, ey, fx, fy = bx - ax, by - ay, dx - cx, dy - cy
    le, lf = ex * ex + ey * ey, fx * fx + fy * fy
    ie = 1.0 / le if le > 0.0 else 0.0
    jf = 1.0 / lf if lf > 0.0 else 0.0
    d2 = min(_pt_seg2(cx, cy, ax, ay, ex, ey, ie), _pt_seg2(dx, dy, ax, ay, ex, ey, ie),
             _pt_seg2(ax, ay, cx, cy, fx, fy, jf), _pt_seg2(bx, by, cx, cy, fx, fy, jf))
    return min(math.sqrt(d2), best)


@njit(cache=True)
def _self_hit(P, n):
    """Two links that are not neighbours touch or cross (neighbours share only their joint)."""
    for i in range(n - 2):
        for j in range(i + 2, n):
            if _segs_touch(P[i, 0], P[i, 1], P[i + 1, 0], P[i + 1, 1], P[j, 0], P[j, 1], P[j + 1, 0], P[j + 1, 1]):
                return True
    return False
