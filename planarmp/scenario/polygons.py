"""Simple polygons as obstacles: validation, and an exact split into convex parts.

The kernels see convex polygons only.  A simple polygon (convex or not) is triangulated by its
own vertices (mapbox's earcut) and its triangles are merged back across diagonals while the
merged piece stays convex (Hertel and Mehlhorn): at most four times the fewest convex parts, and
exact, because every part is spanned by the polygon's own vertices, so their union is the
polygon.  The simplicity check is GEOS's (through shapely: monotone chains, O(n log n)) above
`ALL_PAIRS_MAX` vertices; the merge is O(n) on half-edges; `benchmarks/polygon_load.py` measures
the whole load.
"""
from __future__ import annotations

import numpy as np

from ..geometry import point_array, polygon_area2, polygon_array


def _cross_rows(O: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The cross products (A - O) x (B - O) over rows of (m, 2) arrays: > 0 where O -> A -> B turns left."""
    return (A[:, 0] - O[:, 0]) * (B[:, 1] - O[:, 1]) - (A[:, 1] - O[:, 1]) * (B[:, 0] - O[:, 0])


def _segments_touch(p1, p2, q1, q2, eps: float) -> np.ndarray:
    """Whether segments p1p2 and q1q2 (rows of (m, 2) arrays) cross or touch, to eps of area."""
    d1, d2 = _cross_rows(q1, q2, p1), _cross_rows(q1, q2, p2)
    d3, d4 = _cross_rows(p1, p2, q1), _cross_rows(p1, p2, q2)

    def straddle(a, b):
        return ((a > eps) & (b < -eps)) | ((a < -eps) & (b > eps))

    def on(a, b, p, d):
        lo, hi = np.minimum(a, b) - 1e-12, np.maximum(a, b) + 1e-12
        return (np.abs(d) <= eps) & (lo[:, 0] <= p[:, 0]) & (p[:, 0] <= hi[:, 0]) & \
            (lo[:, 1] <= p[:, 1]) & (p[:, 1] <= hi[:, 1])
    return (straddle(d1, d2) & straddle(d3, d4)) | on(q1, q2, p1, d1) | on(q1, q2, p2, d2) | \
        on(p1, p2, q1, d3) | on(p1, p2, q2, d4)


#: up to this many vertices every pair of edges is tested directly; above, GEOS's simplicity test
#: (monotone chains, O(n log n)) decides, and only the edges near the crossing it reports are
#: tested pairwise to name two of them
ALL_PAIRS_MAX = 128
#: at most this many edges through one reported crossing are tested pairwise
NEAR_EDGES_MAX = 2048


def _pairs_touching(P: np.ndarray, i: np.ndarray, j: np.ndarray, eps: float) -> tuple[int, int] | None:
    """The first (in index order) of the edge pairs (i, j), non-neighbours, that touch."""
    n = len(P)
    keep = (j >= i + 2) & ~((i == 0) & (j == n - 1))  # not neighbours, also through the closing edge
    i, j = i[keep], j[keep]
    Q = np.roll(P, -1, axis=0)
    hit = np.flatnonzero(_segments_touch(P[i], Q[i], P[j], Q[j], eps))
    if not len(hit):
        return None
    k = hit[np.lexsort((j[hit], i[hit]))[0]]
    return int(i[k]), int(j[k])


def first_crossing(P: np.ndarray, *, tol: float = 1e-12) -> tuple[int, int] | None:
    """A pair of edges (i, j), i < j, that cross or touch (the first in index order for small
    polygons); None when the closed polygon P (k, 2) does not meet itself."""
    n = len(P)
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    eps = tol * scale * scale
    if n <= ALL_PAIRS_MAX:
        return _pairs_touching(P, *np.triu_indices(n, 2), eps)
    import re

    import shapely
    ring = shapely.LinearRing(P)
    if shapely.is_simple(ring):
        return None
    where = re.search(r"\[(\S+) (\S+)\]", shapely.is_valid_reason(shapely.Polygon(ring)))
    if where is None:  # GEOS found no crossing of edges: a spike, which the caller's checks name
        return None
    x, y = float(where[1]), float(where[2])
    Q = np.roll(P, -1, axis=0)
    d = Q - P
    t = np.clip(((x - P[:, 0]) * d[:, 0] + (y - P[:, 1]) * d[:, 1]) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
    gap = np.hypot(P[:, 0] + t * d[:, 0] - x, P[:, 1] + t * d[:, 1] - y)
    near = np.flatnonzero(gap <= 1e-6 * scale)[:NEAR_EDGES_MAX]
    a, b = np.triu_indices(len(near), 1)
    return _pairs_touching(P, near[a], near[b], eps)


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
    hit = first_crossing(P, tol=tol)
    if hit is not None:
        i, j = hit
        raise ValueError(f"polygon is self-intersecting (edge {i}-{(i + 1) % n} meets edge {j}-{(j + 1) % n})")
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


def _triangulate(P: np.ndarray) -> np.ndarray:
    """A triangulation of the simple CCW polygon P by its own vertices: (n - 2, 3) vertex
    indices, each triangle CCW (mapbox's earcut, z-order hashed ear clipping in C++)."""
    import mapbox_earcut
    T = mapbox_earcut.triangulate_float64(P, np.array([len(P)], dtype=np.uint32)).astype(np.int64).reshape(-1, 3)
    if len(T) != len(P) - 2:
        raise ValueError(f"the triangulation has {len(T)} triangles, not {len(P) - 2}")
    cw = _cross_rows(P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]) < 0
    T[cw] = T[cw][:, ::-1]
    return T


def _merge_convex(P: np.ndarray, T: np.ndarray) -> list[list[int]]:
    """Hertel-Mehlhorn: remove each diagonal of the triangulation T whose removal keeps both
    its ends convex; the faces left, as CCW vertex-index cycles.  Half-edges make every removal
    O(1)."""
    m = len(T)
    origin = T.reshape(-1).tolist()  # half-edge 3t + k runs T[t, k] -> T[t, (k + 1) % 3]
    nxt = [3 * (h // 3) + (h % 3 + 1) % 3 for h in range(3 * m)]
    prv = [3 * (h // 3) + (h % 3 + 2) % 3 for h in range(3 * m)]
    by_ends = {(origin[h], origin[nxt[h]]): h for h in range(3 * m)}
    alive = [True] * (3 * m)
    tol = _flat_tol(P)
    X, Y = P[:, 0].tolist(), P[:, 1].tolist()

    def convex_at(a: int, b: int, c: int) -> bool:  # the turn a -> b -> c
        return (X[b] - X[a]) * (Y[c] - Y[b]) - (Y[b] - Y[a]) * (X[c] - X[b]) >= -tol

    for h in range(3 * m):
        a, b = origin[h], origin[nxt[h]]
        t = by_ends.get((b, a))
        if t is None or t < h or not alive[h]:
            continue  # a boundary edge, or a diagonal seen from its other side
        if convex_at(origin[prv[h]], a, origin[nxt[nxt[t]]]) and convex_at(origin[prv[t]], b, origin[nxt[nxt[h]]]):
            ph, nh, pt, nt = prv[h], nxt[h], prv[t], nxt[t]
            nxt[ph], prv[nt] = nt, ph
            nxt[pt], prv[nh] = nh, pt
            alive[h] = alive[t] = False
    faces, seen = [], [False] * (3 * m)
    for h in range(3 * m):
        if alive[h] and not seen[h]:
            cycle, g = [], h
            while not seen[g]:
                seen[g] = True
                cycle.append(origin[g])
                g = nxt[g]
            faces.append(cycle)
    return faces


def _strictly_convex(P: np.ndarray, faces: list[list[int]]) -> list[np.ndarray]:
    """The faces as vertex arrays without their flat vertices (merges leave some), each checked
    strictly convex and CCW, in one vectorised pass over all of them."""
    tol = _flat_tol(P)
    lengths = np.fromiter((len(f) for f in faces), np.int64, len(faces))
    V = np.fromiter((v for f in faces for v in f), np.int64, int(lengths.sum()))
    for _ in range(3):  # flats dropped, then the rest checked
        first = np.cumsum(lengths) - lengths
        start, size = np.repeat(first, lengths), np.repeat(lengths, lengths)
        pos = np.arange(len(V)) - start
        turn = _cross_rows(P[V[start + (pos - 1) % size]], P[V], P[V[start + (pos + 1) % size]])
        flat = np.abs(turn) <= tol
        if not flat.any():
            break
        lengths = lengths - np.add.reduceat(flat.astype(np.int64), first)
        V = V[~flat]
        if (lengths < 3).any():
            break
    if flat.any() or (lengths < 3).any() or (turn <= tol).any():
        raise ValueError("the split left a degenerate or reflex part (vertices nearly collinear)")
    return [P[f] for f in np.split(V, np.cumsum(lengths)[:-1])]


def convex_parts(P: np.ndarray) -> list[np.ndarray]:
    """An exact split of the simple CCW polygon P into convex CCW polygons (P itself when convex)."""
    if is_convex_ccw(P):
        return [P]
    return _strictly_convex(P, _merge_convex(P, _triangulate(P)))
