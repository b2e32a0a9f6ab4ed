"""Numerical navigation functions on a workspace grid (Barraquand and Latombe's NF1, weighted).

For a goal point g, D(p) is the length of the shortest 8-connected grid path from p's cell to
g's cell (steps of h and h sqrt 2, workspace units).  Cells closer than `margin` to an
obstacle or a wall, or inside one, are not removed but cost `penalty` times more to cross, so
every cell has a finite value and free-space values follow the free geodesic (around
obstacles, through openings wider than 2 margin).  A Dijkstra field has no local minima on the
grid: every cell but the goal's has a neighbour with a lower value.  Between cell centres D
is bilinear; within a few cells of g it blends into the Euclidean distance so that descent
converges onto g itself.  Used by `potential` as the control points' attractive distances.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import ObstacleSet, point_segment_distance
from ..jit.compiled import njit, on_warm_up

SQRT2 = math.sqrt(2.0)
#: most cells one field may have (a 1000 x 1000 grid)
MAX_CELLS = 1_000_000


@njit(cache=True)
def _dijkstra(cost, gi, gj, h, out):
    """out[i, j] = least path cost from cell (gi, gj); stepping into a cell costs its `cost`
    times the step length (h or h sqrt 2)."""
    H, W = cost.shape
    out[:] = np.inf
    done = np.zeros((H, W), np.bool_)
    cap = 8 * H * W + 8
    hk = np.empty(cap)
    hi = np.empty(cap, np.int64)
    n = 0
    out[gi, gj] = 0.0
    hk[0], hi[0], n = 0.0, gi * W + gj, 1
    while n > 0:
        key, cell = hk[0], hi[0]
        n -= 1
        if n > 0:  # pop: move the last item to the root and sift it down
            lk, li = hk[n], hi[n]
            k = 0
            while True:
                c = 2 * k + 1
                if c >= n:
                    break
                if c + 1 < n and hk[c + 1] < hk[c]:
                    c += 1
                if hk[c] >= lk:
                    break
                hk[k], hi[k] = hk[c], hi[c]
                k = c
            hk[k], hi[k] = lk, li
        i, j = cell // W, cell % W
        if done[i, j] or key > out[i, j]:
            continue
        done[i, j] = True
        for di in range(-1, 2):
            for dj in range(-1, 2):
                if di == 0 and dj == 0:
                    continue
                a, b = i + di, j + dj
                if a < 0 or a >= H or b < 0 or b >= W or done[a, b]:
                    continue
                step = h * (SQRT2 if di != 0 and dj != 0 else 1.0)
                v = key + step * max(cost[a, b], cost[i, j])
                if v < out[a, b] and n < cap:
                    out[a, b] = v
                    k = n  # push and sift up
                    n += 1
                    while k > 0:
                        p = (k - 1) // 2
                        if hk[p] <= v:
                            break
                        hk[k], hi[k] = hk[p], hi[p]
                        k = p
                    hk[k], hi[k] = v, a * W + b


@njit(cache=True)
def distance_and_gradient(F, ox, oy, h, gx, gy, blend, px, py):
    """(D, dD/dx, dD/dy) at p for the field F (H, W) over cell centres ox + h j, oy + h i, whose
    goal is (gx, gy): bilinear in F, blended into |p - g| within `blend` of the goal."""
    H, W = F.shape
    fx = min(max((px - ox) / h, 0.0), W - 1.000001)
    fy = min(max((py - oy) / h, 0.0), H - 1.000001)
    j, i = int(fx), int(fy)
    tx, ty = fx - j, fy - i
    f00, f01, f10, f11 = F[i, j], F[i, j + 1], F[i + 1, j], F[i + 1, j + 1]
    D = (1 - ty) * ((1 - tx) * f00 + tx * f01) + ty * ((1 - tx) * f10 + tx * f11)
    dx = ((1 - ty) * (f01 - f00) + ty * (f11 - f10)) / h
    dy = ((1 - tx) * (f10 - f00) + tx * (f11 - f01)) / h
    ex, ey = px - gx, py - gy
    e = math.sqrt(ex * ex + ey * ey)
    if e >= blend:
        return D, dx, dy
    ux, uy = (ex / e, ey / e) if e > 0 else (0.0, 0.0)
    r0 = 0.5 * blend  # Euclidean inside r0, the field beyond blend, smoothstep between
    if e <= r0:
        return e, ux, uy
    s = (e - r0) / (blend - r0)
    w = s * s * (3 - 2 * s)
    dw = 6 * s * (1 - s) / (blend - r0)
    v = (1 - w) * e + w * D
    return v, (1 - w) * ux + w * dx + (D - e) * dw * ux, (1 - w) * uy + w * dy + (D - e) * dw * uy


class NavigationGrid:
    """Weighted NF1 fields over one scene's workspace, one per goal point."""

    def __init__(self, scene, cell: float, margin: float, penalty: float = 20.0):
        (x0, x1), (y0, y1) = scene.bounds
        W = int(math.ceil((x1 - x0) / cell)) + 1
        H = int(math.ceil((y1 - y0) / cell)) + 1
        if W * H > MAX_CELLS:  # coarsen rather than allocate an absurd grid
            cell *= math.sqrt(W * H / MAX_CELLS) * 1.001
            W = int(math.ceil((x1 - x0) / cell)) + 1
            H = int(math.ceil((y1 - y0) / cell)) + 1
        self.h, self.ox, self.oy = float(cell), float(x0), float(y0)
        self.shape = (H, W)
        xs, ys = x0 + cell * np.arange(W), y0 + cell * np.arange(H)
        X, Y = np.meshgrid(xs, ys)
        clear = np.minimum.reduce([X - x0, x1 - X, Y - y0, y1 - Y])
        ob = ObstacleSet.from_polygons(scene.obstacles)
        for o in range(len(ob)):
            # only the cells within `margin` of the part's box can change their cost
            j0, j1 = np.searchsorted(xs, ob.lo[o, 0] - margin), np.searchsorted(xs, ob.hi[o, 0] + margin, "right")
            i0, i1 = np.searchsorted(ys, ob.lo[o, 1] - margin), np.searchsorted(ys, ob.hi[o, 1] + margin, "right")
            if j0 >= j1 or i0 >= i1:
                continue
            P = np.stack([X[i0:i1, j0:j1].ravel(), Y[i0:i1, j0:j1].ravel()], 1)
            k = int(ob.K[o])
            V = ob.V[o, :k]
            d = point_segment_distance(P[:, None, :], V[None], np.roll(V, -1, 0)[None]).min(1)
            inside = np.all((P @ ob.N[o].T) <= ob.c[o], axis=1)  # every row: the closing edge is the last
            win = clear[i0:i1, j0:j1]
            clear[i0:i1, j0:j1] = np.minimum(win, np.where(inside, 0.0, d).reshape(win.shape))
        #: each cell centre's distance to the nearest obstacle or wall, exact up to `margin`
        self.clearance = clear
        self.cost = np.where(self.clearance > margin, 1.0, penalty)
        self.blend = 3.0 * self.h

    def field(self, goal_point) -> np.ndarray:
        """D over the cell centres for the goal point (workspace units)."""
        gx, gy = (float(v) for v in goal_point)
        H, W = self.shape
        gj = min(max(int(round((gx - self.ox) / self.h)), 0), W - 1)
        gi = min(max(int(round((gy - self.oy) / self.h)), 0), H - 1)
        F = np.empty(self.shape)
        _dijkstra(self.cost, gi, gj, self.h, F)
        # the goal cell's centre is not the goal: offset the field by the exact distance to it
        return F + math.hypot(gx - (self.ox + gj * self.h), gy - (self.oy + gi * self.h))

    def distance(self, F, goal_point, p) -> tuple[float, float, float]:
        return distance_and_gradient(F, self.ox, self.oy, self.h, float(goal_point[0]), float(goal_point[1]),
                                     self.blend, float(p[0]), float(p[1]))


@on_warm_up("navigation")
def _warm_up(kind: str) -> None:
    from ..scenario.scene import Scene
    scene = Scene.build(((0, 10), (0, 10)), [[(4, 4), (6, 4), (5, 6)]])
    nav = NavigationGrid(scene, 1.0, 0.2)
    nav.distance(nav.field((8.0, 8.0)), (8.0, 8.0), (2.0, 2.0))
