"""Vectorised 2D kernels for convex polygons, segments and points.

Every function works on batches: leading dimensions broadcast.  Contact counts as
intersection everywhere (a segment touching a polygon's edge or vertex collides), and a
segment or polygon lying wholly inside another one intersects it.

Obstacles are packed once into an :class:`ObstacleSet`: all polygons padded to the same
vertex count by repeating their last vertex.  A repeated vertex gives a zero-length edge
whose normal is zero, which never separates and never changes a distance, so the padding
is invisible to every kernel below.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "polygon_area2",
    "as_ccw_convex",
    "ObstacleSet",
    "point_segment_distance",
    "segments_intersect_polygons",
    "polygons_intersect_polygons",
    "segments_polygons_distance",
    "polygons_polygons_distance",
    "point_polygon_signed_distance",
]


def polygon_area2(P: np.ndarray) -> float:
    """Twice the signed area of a polygon (k, 2): positive when counter-clockwise."""
    return float(np.dot(P[:, 0], np.roll(P[:, 1], -1)) - np.dot(P[:, 1], np.roll(P[:, 0], -1)))


#: largest coordinate magnitude planarmp accepts (workspace units): beyond it squared distances
#: lose all precision long before they overflow, and python-fcl misbehaves
MAX_COORD = 1e9


def point_array(points, at_least: int, shape: str, what: str, coords: str) -> np.ndarray:
    """`points` as a (k, 2) float array of at least `at_least` finite points within
    +-MAX_COORD; ValueError naming the defect otherwise, in the caller's words: `shape` (what
    the list must be, e.g. "vertices"), `what` (e.g. "a polygon needs at least 3 vertices") and
    `coords` (e.g. "vertex coordinates")."""
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2:
        raise ValueError(f"{shape} must be a list of [x, y] pairs")
    if len(P) < at_least:
        raise ValueError(f"{what}, got {len(P)}")
    if not np.all(np.isfinite(P)):
        raise ValueError(f"{coords} must be finite (no NaN or inf)")
    if np.abs(P).max() > MAX_COORD:
        raise ValueError(f"{coords} must lie within +-{MAX_COORD:g}")
    return P


def polygon_array(vertices) -> np.ndarray:
    """`vertices` as a (k, 2) float array of at least 3 finite points within +-MAX_COORD;
    ValueError naming the defect otherwise."""
    return point_array(vertices, 3, "vertices", "a polygon needs at least 3 vertices", "vertex coordinates")


def as_ccw_convex(vertices, *, tol: float = 1e-12) -> np.ndarray:
    """Check that `vertices` is a finite, strictly convex polygon; return it CCW as (k, 2).

    Raises ValueError with the reason (the caller adds file and obstacle names).
    Collinear consecutive vertices are rejected: they are almost always a typo.
    """
    P = polygon_array(vertices)
    area2 = polygon_area2(P)
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    if abs(area2) <= tol * scale * scale:
        raise ValueError("vertices are collinear (zero area)")
    if area2 < 0:
        P = P[::-1].copy()
    E = np.roll(P, -1, axis=0) - P
    if np.any(np.hypot(E[:, 0], E[:, 1]) <= tol * scale):
        raise ValueError("polygon has repeated vertices")
    En = np.roll(E, -1, axis=0)
    cross = E[:, 0] * En[:, 1] - E[:, 1] * En[:, 0]
    if np.any(np.abs(cross) <= tol * scale * scale):
        raise ValueError("polygon has three collinear consecutive vertices")
    if np.any(cross < 0):
        raise ValueError("polygon is not convex")
    # A star-shaped self-intersecting polygon can have all left turns: total turning must be 2*pi.
    ang = np.arctan2(cross, (E * En).sum(1))
    if abs(ang.sum() - 2 * np.pi) > 1e-6:
        raise ValueError("polygon is not convex (it winds more than once)")
    return P


@dataclass(frozen=True)
class ObstacleSet:
    """Convex obstacles packed for the kernels.

    V (O, k, 2) vertices CCW (padded), N (O, k, 2) outward edge normals (unnormalised; zero for
    padding), U (O, k, 2) unit normals, c (O, k) offsets with inside meaning N.p <= c,
    lo/hi (O, 2) axis-aligned bounding boxes.
    """

    V: np.ndarray
    N: np.ndarray
    c: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    K: np.ndarray | None = None  # (O,) real vertex counts

    @classmethod
    def from_polygons(cls, polygons) -> "ObstacleSet":
        polys = [np.asarray(p, float) for p in polygons]
        if not polys:
            z = np.zeros((0, 3, 2))
            return cls(z, z, np.zeros((0, 3)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, np.int64))
        k = max(len(p) for p in polys)
        V = np.stack([np.vstack([p, np.repeat(p[-1:], k - len(p), 0)]) for p in polys])
        E = np.roll(V, -1, axis=1) - V
        # Padding repeats p[-1]; the closing edge p[-1] -> p[0] must be the last real edge, so the
        # roll above already gives it at index k-1 and zero edges at len(p)-1 .. k-2.
        N = np.stack([E[..., 1], -E[..., 0]], axis=-1)
        c = (N * V).sum(-1)
        return cls(V, N, c, V.min(1), V.max(1), np.array([len(p) for p in polys], np.int64))

    def __len__(self) -> int:
        return len(self.V)


def point_segment_distance(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distance from points P to segments AB; all (..., 2), broadcast together."""
    D = B - A
    dd = (D * D).sum(-1)
    t = np.where(dd > 0, ((P - A) * D).sum(-1) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    X = A + t[..., None] * D - P
    return np.sqrt((X * X).sum(-1))


def _point_segment_closest(P, A, B):
    D = B - A
    dd = (D * D).sum(-1)
    t = np.where(dd > 0, ((P - A) * D).sum(-1) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return A + t[..., None] * D


def segments_intersect_polygons(A: np.ndarray, B: np.ndarray, obs: ObstacleSet) -> np.ndarray:
    """Segments A[i]B[i] (m, 2) against every obstacle: (m, O) bool, True = touching or overlapping.

    Separating-axis test: the candidate axes of a segment and a convex polygon in 2D are the
    polygon's edge normals and the segment's normal.  Strict inequalities, so contact collides.
    """
    A = A[:, None, None, :]
    B = B[:, None, None, :]
    N, c, V = obs.N[None], obs.c[None], obs.V[None]
    pa = (N * A).sum(-1)
    pb = (N * B).sum(-1)
    sep = ((pa > c) & (pb > c)).any(-1)  # (m, O)
    S = B - A
    Sn = np.stack([-S[..., 1], S[..., 0]], axis=-1)  # (m,1,1,2)
    W = (Sn * (V - A)).sum(-1)  # (m, O, k)
    sep |= (W > 0).all(-1) | (W < 0).all(-1)
    # the segment's direction: separates a collinear segment obstacle that lies beyond its ends
    T = (S * (V - A)).sum(-1)
    sep |= (T < 0).all(-1) | (T > (S * S).sum(-1)).all(-1)
    return ~sep


def _orient(A, B, C):
    return (B[..., 0] - A[..., 0]) * (C[..., 1] - A[..., 1]) - (B[..., 1] - A[..., 1]) * (C[..., 0] - A[..., 0])


def _on_segment(A, B, C):
    """C lies within the box of segment AB (with C collinear, on the segment)."""
    return ((np.minimum(A[..., 0], B[..., 0]) <= C[..., 0]) & (C[..., 0] <= np.maximum(A[..., 0], B[..., 0]))
            & (np.minimum(A[..., 1], B[..., 1]) <= C[..., 1]) & (C[..., 1] <= np.maximum(A[..., 1], B[..., 1])))


def segments_touch(A, B, C, D) -> np.ndarray:
    """Segments AB and CD (..., 2), broadcast: True where they touch or cross (an end on the
    other segment, or collinear overlap)."""
    o1, o2, o3, o4 = _orient(A, B, C), _orient(A, B, D), _orient(C, D, A), _orient(C, D, B)
    cross = (((o1 > 0) & (o2 < 0)) | ((o1 < 0) & (o2 > 0))) & (((o3 > 0) & (o4 < 0)) | ((o3 < 0) & (o4 > 0)))
    return (cross | ((o1 == 0) & _on_segment(A, B, C)) | ((o2 == 0) & _on_segment(A, B, D))
            | ((o3 == 0) & _on_segment(C, D, A)) | ((o4 == 0) & _on_segment(C, D, B)))


def chain_self_touch(J: np.ndarray) -> np.ndarray:
    """Joint chains J (m, n+1, 2): (m,) True where two links that are not neighbours touch."""
    n = J.shape[1] - 1
    i, j = np.triu_indices(n, 2)
    if len(i) == 0:
        return np.zeros(len(J), bool)
    return segments_touch(J[:, i], J[:, i + 1], J[:, j], J[:, j + 1]).any(-1)


def polygons_intersect_polygons(P: np.ndarray, obs: ObstacleSet) -> np.ndarray:
    """Convex CCW bodies P (m, kb, 2) against every obstacle: (m, O) bool, True = touching/overlap."""
    c = obs.c[None]
    proj = np.einsum("okd,mjd->mokj", obs.N, P)  # (m, O, k, kb)
    sep = (proj > c[..., None]).all(-1).any(-1)  # obstacle edge separates all body vertices
    Eb = np.roll(P, -1, axis=1) - P
    Nb = np.stack([Eb[..., 1], -Eb[..., 0]], axis=-1)  # (m, kb, 2)
    cb = (Nb * P).sum(-1)  # (m, kb)
    projb = np.einsum("mjd,okd->mojk", Nb, obs.V)  # (m, O, kb, k)
    sep |= (projb > cb[:, None, :, None]).all(-1).any(-1)
    return ~sep


def segments_polygons_distance(A: np.ndarray, B: np.ndarray, obs: ObstacleSet) -> np.ndarray:
    """Euclidean distance from segments A[i]B[i] (m, 2) to each obstacle: (m, O), 0 on contact."""
    V = obs.V[None]  # (1,O,k,2)
    W = np.roll(obs.V, -1, axis=1)[None]
    a = A[:, None, None, :]
    b = B[:, None, None, :]
    d = np.minimum(point_segment_distance(a, V, W), point_segment_distance(b, V, W)).min(-1)
    d = np.minimum(d, point_segment_distance(V, a, b).min(-1))
    return np.where(segments_intersect_polygons(A, B, obs), 0.0, d)


def polygons_polygons_distance(P: np.ndarray, obs: ObstacleSet) -> np.ndarray:
    """Distance from convex CCW bodies P (m, kb, 2) to each obstacle: (m, O), 0 on contact."""
    m, kb, _ = P.shape
    V = obs.V[None, :, :, None, :]  # (1,O,k,1,2)
    W = np.roll(obs.V, -1, axis=1)[None, :, :, None, :]
    Pb = P[:, None, None, :, :]  # (m,1,1,kb,2)
    Qb = np.roll(P, -1, axis=1)[:, None, None, :, :]
    d1 = point_segment_distance(Pb, V, W).min(axis=(-1, -2))  # body vertices to obstacle edges
    d2 = point_segment_distance(V, Pb, Qb).min(axis=(-1, -2))  # obstacle vertices to body edges
    d = np.minimum(d1, d2)
    return np.where(polygons_intersect_polygons(P, obs), 0.0, d)


def point_polygon_signed_distance(P: np.ndarray, poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance from points P (m, 2) to one convex CCW polygon (k, 2), and the closest
    boundary point (m, 2).  Negative inside, zero on the boundary."""
    V = poly[None]
    W = np.roll(poly, -1, axis=0)[None]
    X = _point_segment_closest(P[:, None, :], V, W)  # (m, k, 2)
    dist = np.sqrt(((X - P[:, None, :]) ** 2).sum(-1))
    j = dist.argmin(1)
    closest = X[np.arange(len(P)), j]
    E = W[0] - V[0]
    N = np.stack([E[:, 1], -E[:, 0]], axis=-1)
    inside = ((P @ N.T) <= (N * V[0]).sum(-1)).all(1)
    d = dist[np.arange(len(P)), j]
    return np.where(inside, -d, d), closest
