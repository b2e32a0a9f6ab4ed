"""Compiled (numba) clearance kernels: the inner loop of every certified motion check.

They compute exactly what geometry.py's numpy kernels compute (tests compare the two), one
state at a time in machine code, with an AABB lower bound to skip far obstacles.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _pt_seg2(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    t = 0.0
    if dd > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / dd
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True)
def _seg_poly_dist(ax, ay, bx, by, V, N, c, k, best):
    """Distance from segment ab to convex polygon V (its first k rows, CCW); 0 on contact.
    (N and c are unused: padded rows make their closing edge sit at the end.)
    Returns `best` unchanged when the polygon cannot be closer than it."""
    # separating axes: polygon edge normals, then the segment's normal
    sep = False
    for j in range(k):
        j2 = j + 1 if j + 1 < k else 0
        nx, ny = V[j2, 1] - V[j, 1], V[j, 0] - V[j2, 0]
        cj = nx * V[j, 0] + ny * V[j, 1]
        if nx * ax + ny * ay > cj and nx * bx + ny * by > cj:
            sep = True
            break
    if not sep:
        sx, sy = ay - by, bx - ax
        pos = False
        neg = False
        for j in range(k):
            w = sx * (V[j, 0] - ax) + sy * (V[j, 1] - ay)
            if w >= 0.0:
                pos = True
            if w <= 0.0:
                neg = True
        if pos and neg:
            return 0.0
    d2 = best * best
    for j in range(k):
        j2 = j + 1 if j + 1 < k else 0
        d2 = min(d2, _pt_seg2(ax, ay, V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
        d2 = min(d2, _pt_seg2(bx, by, V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
        d2 = min(d2, _pt_seg2(V[j, 0], V[j, 1], ax, ay, bx, by))
    return np.sqrt(d2)


@njit(cache=True)
def _aabb_gap(x0, y0, x1, y1, lo, hi):
    gx = max(lo[0] - x1, x0 - hi[0], 0.0)
    gy = max(lo[1] - y1, y0 - hi[1], 0.0)
    return np.sqrt(gx * gx + gy * gy)


@njit(cache=True)
def arm_clearance_parts(Q, base, L, bounds, V, N, c, K, lo, hi, out):
    """Per-link clearance (m, n): link i's distance to the obstacles, and its far joint's
    distance to the walls.  A state with any joint outside the bounds gets all zeros."""
    m, n = Q.shape
    O = V.shape[0]
    for s in range(m):
        x, y, th = base[0], base[1], 0.0
        inside = True
        for i in range(n):
            th += Q[s, i]
            nx = x + L[i] * np.cos(th)
            ny = y + L[i] * np.sin(th)
            w = min(nx - bounds[0], bounds[1] - nx, ny - bounds[2], bounds[3] - ny)
            if w < 0.0:
                inside = False
            best = w
            bx0, bx1 = min(x, nx), max(x, nx)
            by0, by1 = min(y, ny), max(y, ny)
            for o in range(O):
                if best <= 0.0:
                    break
                if _aabb_gap(bx0, by0, bx1, by1, lo[o], hi[o]) >= best:
                    continue
                best = min(best, _seg_poly_dist(x, y, nx, ny, V[o], N[o], c[o], K[o], best))
            out[s, i] = max(best, 0.0)
            x, y = nx, ny
        if not inside:
            for i in range(n):
                out[s, i] = 0.0


@njit(cache=True)
def _poly_poly_dist(P, kb, V, N, c, k, best):
    # SAT: obstacle edge normals, then body edge normals (P is CCW)
    for j in range(k):
        j2 = j + 1 if j + 1 < k else 0
        nx, ny = V[j2, 1] - V[j, 1], V[j, 0] - V[j2, 0]
        cj = nx * V[j, 0] + ny * V[j, 1]
        allout = True
        for i in range(kb):
            if nx * P[i, 0] + ny * P[i, 1] <= cj:
                allout = False
                break
        if allout:
            break
    else:
        sep = False
        for i in range(kb):
            i2 = i + 1 if i + 1 < kb else 0
            ex, ey = P[i2, 0] - P[i, 0], P[i2, 1] - P[i, 1]
            nbx, nby = ey, -ex
            cb = nbx * P[i, 0] + nby * P[i, 1]
            allout = True
            for j in range(k):
                if nbx * V[j, 0] + nby * V[j, 1] <= cb:
                    allout = False
                    break
            if allout:
                sep = True
                break
        if not sep:
            return 0.0
    d2 = best * best
    for i in range(kb):
        i2 = i + 1 if i + 1 < kb else 0
        for j in range(k):
            j2 = j + 1 if j + 1 < k else 0
            d2 = min(d2, _pt_seg2(P[i, 0], P[i, 1], V[j, 0], V[j, 1], V[j2, 0], V[j2, 1]))
            d2 = min(d2, _pt_seg2(V[j, 0], V[j, 1], P[i, 0], P[i, 1], P[i2, 0], P[i2, 1]))
    return np.sqrt(d2)


@njit(cache=True)
def poly_clearance(B, wall, V, N, c, K, lo, hi, out):
    """Clearance (m,) of convex CCW bodies B (m, kb, 2) starting from wall clearances `wall`."""
    m, kb, _ = B.shape
    O = V.shape[0]
    for s in range(m):
        best = wall[s]
        if best > 0.0:
            x0, x1 = B[s, 0, 0], B[s, 0, 0]
            y0, y1 = B[s, 0, 1], B[s, 0, 1]
            for i in range(1, kb):
                x0, x1 = min(x0, B[s, i, 0]), max(x1, B[s, i, 0])
                y0, y1 = min(y0, B[s, i, 1]), max(y1, B[s, i, 1])
            for o in range(O):
                if best <= 0.0:
                    break
                if _aabb_gap(x0, y0, x1, y1, lo[o], hi[o]) >= best:
                    continue
                best = min(best, _poly_poly_dist(B[s], kb, V[o], N[o], c[o], K[o], best))
        out[s] = max(best, 0.0)
