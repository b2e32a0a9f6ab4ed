"""Simple polygons as obstacles: validation, and an exact split into convex parts.

The kernels see convex polygons only.  A simple polygon (convex or not) is triangulated by ear
clipping and its triangles are merged back across diagonals while the merged piece stays convex
(Hertel and Mehlhorn): at most four times the fewest convex parts, and exact, because every part
is spanned by the polygon's own vertices, so their union is the polygon.
"""
from __future__ import annotations

import numpy as np

from .geometry import as_ccw_convex, point_array, polygon_area2, polygon_array


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_touch(p1, p2, q1, q2, eps: float) -> bool:
    """Whether segments p1p2 and q1q2 intersect or touch (within eps of area)."""
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    def straddle(a, b):
        return (a > eps and b < -eps) or (a < -eps and b > eps)
    if straddle(d1, d2) and straddle(d3, d4):
        return True

    def on(a, b, p, d):
        return abs(d) <= eps and min(a[0], b[0]) - 1e-12 <= p[0] <= max(a[0], b[0]) + 1e-12 and \
            min(a[1], b[1]) - 1e-12 <= p[1] <= max(a[1], b[1]) + 1e-12
    return on(q1, q2, p1, d1) or on(q1, q2, p2, d2) or on(p1, p2, q1, d3) or on(p1, p2, q2, d4)


def polyline(points, *, tol: float = 1e-12) -> np.ndarray:
    """Check that `points` is a finite polyline wall (two or more points, consecutive points
    joined); return it as (k, 2).  ValueError names the defect (too few points, non-finite or
    too large coordinates, a segment of zero length).  It may cross itself: walls are walls."""
    P = point_array(points, 2, "segments", "a polyline needs at least 2 points", "coordinates")
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    short = np.flatnonzero(np.hypot(*np.diff(P, axis=0).T) <= tol * scale)
    if len(short):
        raise ValueError(f"segment {int(short[0])} has zero length (points {int(short[0])} and "
                         f"{int(short[0]) + 1} coincide)")
    return P


def simple_ccw(vertices, *, tol: float = 1e-12) -> np.ndarray:
    """Check that `vertices` is a finite simple polygon; return it counter-clockwise (k, 2).

    Raises ValueError naming the defect: too few vertices, non-finite or too large coordinates,
    repeated vertices, three collinear consecutive vertices (almost always a typo), zero area,
    or edges that cross or touch (self-intersecting).
    """
    P = polygon_array(vertices)
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    E = np.roll(P, -1, axis=0) - P
    short = np.flatnonzero(np.hypot(E[:, 0], E[:, 1]) <= tol * scale)
    if len(short):
        raise ValueError(f"polygon repeats vertex {int(short[0])} (consecutive vertices coincide)")
    n, eps = len(P), tol * scale * scale
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # neighbours through the closing edge
            if _segments_touch(P[i], P[(i + 1) % n], P[j], P[(j + 1) % n], eps):
                raise ValueError(f"polygon is self-intersecting (edge {i}-{(i + 1) % n} meets edge "
                                 f"{j}-{(j + 1) % n})")
    area2 = polygon_area2(P)
    if abs(area2) <= eps:
        raise ValueError("vertices are collinear (zero area)")
    if area2 < 0:
        P = P[::-1].copy()
    E = np.roll(P, -1, axis=0) - P
    En = np.roll(E, -1, axis=0)
    cross = E[:, 0] * En[:, 1] - E[:, 1] * En[:, 0]
    if np.any(np.abs(cross) <= eps):
        raise ValueError("polygon has three collinear consecutive vertices")
    return P


def _turns(P: np.ndarray) -> np.ndarray:
    E = np.roll(P, -1, axis=0) - P
    En = np.roll(E, -1, axis=0)
    return E[:, 0] * En[:, 1] - E[:, 1] * En[:, 0]  # at vertex i + 1


def is_convex_ccw(P: np.ndarray) -> bool:
    """Convex, counter-clockwise, no reflex vertex (flat ones allowed: `drop_flat` removes them)."""
    return bool(np.all(_turns(P) > -_flat_tol(P)))


def _flat_tol(P: np.ndarray, tol: float = 1e-12) -> float:
    scale = float(np.ptp(P, axis=0).max())
    return tol * scale * scale


def drop_flat(P: np.ndarray) -> np.ndarray:
    """P without its flat vertices (on the line through their neighbours, to the tolerance that
    `simple_ccw` rejects them at): the same polygon."""
    while len(P) > 3:
        t = _turns(P)
        flat = np.flatnonzero(np.abs(t) <= _flat_tol(P))
        if not len(flat):
            break
        P = np.delete(P, (flat[0] + 1) % len(P), axis=0)
    return P


def _triangulate(P: np.ndarray) -> list[list[int]]:
    """Ear clipping of a simple CCW polygon: triangles as vertex-index triples (CCW)."""
    idx = list(range(len(P)))
    tris = []
    while len(idx) > 3:
        m = len(idx)
        for k in range(m):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % m]
            if _cross(P[a], P[b], P[c]) <= 0:
                continue  # reflex (or flat): not an ear
            tri = (P[a], P[b], P[c])
            if any(_in_triangle(P[v], *tri) for v in idx if v not in (a, b, c)):
                continue
            tris.append([a, b, c])
            idx.pop(k)
            break
        else:  # numerically stuck (no strict ear): clip the most convex vertex
            k = max(range(m), key=lambda k: _cross(P[idx[k - 1]], P[idx[k]], P[idx[(k + 1) % m]]))
            tris.append([idx[k - 1], idx[k], idx[(k + 1) % m]])
            idx.pop(k)
    tris.append(idx)
    return tris


def _in_triangle(p, a, b, c) -> bool:
    """p inside or on the CCW triangle abc (but not one of its corners)."""
    if (p == a).all() or (p == b).all() or (p == c).all():
        return False
    return _cross(a, b, p) >= 0 and _cross(b, c, p) >= 0 and _cross(c, a, p) >= 0


def _merge(pa: list[int], pb: list[int], u: int, v: int) -> list[int]:
    """The CCW cycle of pieces pa and pb joined across their shared edge u -> v of pa."""
    i = pa.index(u)
    ra = pa[i + 1:] + pa[:i + 1]  # starts after u, ends at u ... we want the cycle from v to u
    j = ra.index(v)
    ra = ra[j:] + ra[:j]  # v ... u (pa's vertices, v first)
    k = pb.index(u)
    rb = pb[k:] + pb[:k]  # u ... v (pb's vertices, u first)
    return ra + rb[1:-1]


def convex_parts(P: np.ndarray) -> list[np.ndarray]:
    """An exact split of the simple CCW polygon P into convex CCW polygons (P itself when convex)."""
    if is_convex_ccw(P):
        return [P]
    pieces = _triangulate(P)
    merged = True
    while merged:
        merged = False
        for a in range(len(pieces)):
            for b in range(a + 1, len(pieces)):
                pa, pb = pieces[a], pieces[b]
                shared = [(pa[i], pa[(i + 1) % len(pa)]) for i in range(len(pa))
                          if (pa[(i + 1) % len(pa)], pa[i]) in {(pb[j], pb[(j + 1) % len(pb)]) for j in range(len(pb))}]
                if not shared:
                    continue
                u, v = shared[0]
                cycle = _merge(pa, pb, u, v)
                if is_convex_ccw(P[cycle]):
                    pieces[a] = cycle
                    pieces.pop(b)
                    merged = True
                    break
            if merged:
                break
    return [as_ccw_convex(drop_flat(P[c])) for c in pieces]
