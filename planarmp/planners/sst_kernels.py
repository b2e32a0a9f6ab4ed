"""Compiled Stable Sparse RRT iterations for the needle (numba): selection, propagation,
witness bookkeeping and pruning, with every kept arc certified by the needle's arc kernel.

The tree lives in caller-owned arrays (`SSTTree`), the witnesses in `Witnesses`; random draws
come from the caller's numpy Generator, one row per iteration, so a run depends only on its seed.
A chunk returns early when it finds a cheaper path into the goal disc, so the caller can time
each improvement.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..jit.compiled import njit
from ..validity.kernels import needle_arc, needle_propagate

#: nodes: pose Q (cap, 3), parent (-1 root, -2 removed), turn-rate index, duration, cost (arc
#: length), active flag, child count, next node in the same grid cell
SSTTree = namedtuple("SSTTree", "Q parent rate dur cost active kids nxt")
#: witness positions W (cap, 2), the node each keeps (-1: none), next witness in the same cell
Witnesses = namedtuple("Witnesses", "W rep nxt")
#: a uniform grid over the workspace: first item of each cell's list (-1: empty), cell side, origin
#: and size in cells.  A cell is at least as wide as the radius searched in it, so a disc of
#: that radius around a point lies in the 3 x 3 cells around the point's cell
Grid = namedtuple("Grid", "head cell x0 y0 nx ny")
#: the needle and its scene as `needle_arc` takes them
NeedleGeo = namedtuple("NeedleGeo", "v rho local bounds G K lo hi eps max_evals P stack cnt")
#: selection and sparsity radii, heading weight, goal disc
SSTSettings = namedtuple("SSTSettings", "d_bn d_s wh gx gy tol")


@njit(cache=True)
def _ang_gap(a, b):
    d = abs(a - b) % (2.0 * np.pi)
    return min(d, 2.0 * np.pi - d)


@njit(cache=True)
def _cell_of(g, x, y):
    i = min(max(int((x - g.x0) / g.cell), 0), g.nx - 1)
    j = min(max(int((y - g.y0) / g.cell), 0), g.ny - 1)
    return i, j


@njit(cache=True)
def grid_add(g, nxt, k, x, y):
    """Item k at (x, y) joins its cell's list."""
    i, j = _cell_of(g, x, y)
    c = i * g.ny + j
    nxt[k] = g.head[c]
    g.head[c] = k


@njit(cache=True)
def _select(T, g, s, st):
    """The cheapest active node within d_bn of sample s (workspace distance + wh heading gap),
    else the nearest active node (rings of cells outward, until no nearer node can remain)."""
    ci, cj = _cell_of(g, s[0], s[1])
    best_c, sel = np.inf, -1
    best_d, nearest = np.inf, -1
    ring = 0
    while True:
        for i in range(ci - ring, ci + ring + 1):
            if i < 0 or i >= g.nx:
                continue
            for j in range(cj - ring, cj + ring + 1):
                if j < 0 or j >= g.ny or (abs(i - ci) < ring and abs(j - cj) < ring):
                    continue  # outside the grid, or inside this ring (done before)
                k = g.head[i * g.ny + j]
                while k >= 0:
                    if T.active[k]:
                        d = np.hypot(T.Q[k, 0] - s[0], T.Q[k, 1] - s[1]) + st.wh * _ang_gap(T.Q[k, 2], s[2])
                        if d < best_d:
                            best_d, nearest = d, k
                        if d <= st.d_bn and T.cost[k] < best_c:
                            best_c, sel = T.cost[k], k
                    k = T.nxt[k]
        if ring >= 1 and sel >= 0:
            return sel  # every node within d_bn is in the 3 x 3 cells
        if ring >= 1 and nearest >= 0 and (ring - 0) * g.cell >= best_d:
            return nearest  # a node in a farther ring is at least ring cells away
        if ring > g.nx + g.ny:
            return nearest
        ring += 1


@njit(cache=True)
def _witness(Wt, g, x, y, d_s):
    """The nearest witness within d_s of (x, y), or -1."""
    ci, cj = _cell_of(g, x, y)
    best, w = d_s, -1
    for i in range(max(ci - 1, 0), min(ci + 2, g.nx)):
        for j in range(max(cj - 1, 0), min(cj + 2, g.ny)):
            k = g.head[i * g.ny + j]
            while k >= 0:
                d = np.hypot(Wt.W[k, 0] - x, Wt.W[k, 1] - y)
                if d <= best:
                    best, w = d, k
                k = Wt.nxt[k]
    return w


@njit(cache=True)
def sst_chunk(T, gT, n, Wt, gW, nw, samples, rate_idx, durations, rates, best, best_cost, st, geo):
    """One SST iteration per row of `samples` (states drawn by the caller), propagating with turn
    rate rates[rate_idx[i]] for durations[i].  Returns (n, nw, best, best_cost, iterations, status):
    status 1 when a cheaper path into the goal disc was found (the chunk stops there), 2 when the
    arrays are full, else 0."""
    child = np.empty(3)
    for it in range(samples.shape[0]):
        if n >= T.Q.shape[0] or nw >= Wt.W.shape[0]:
            return n, nw, best, best_cost, it, 2
        sel = _select(T, gT, samples[it], st)
        k = rate_idx[it]
        dt = durations[it]
        q = T.Q[sel]
        needle_propagate(q, rates[k], dt, geo.v, child)
        c = T.cost[sel] + geo.v * dt
        if c >= best_cost:  # cannot lead to a better path
            continue
        j = _witness(Wt, gW, child[0], child[1], st.d_s)
        new_witness = j < 0
        old = -1 if new_witness else Wt.rep[j]
        if old >= 0 and T.cost[old] <= c:
            continue  # the witness's node is already cheaper
        if not needle_arc(q, rates[k], dt, -1.0, -1.0, geo.v, geo.rho, geo.local, geo.bounds, geo.G, geo.K, geo.lo,
                          geo.hi, geo.eps, geo.max_evals, geo.P, geo.stack, geo.cnt):
            continue
        if new_witness:
            Wt.W[nw, 0], Wt.W[nw, 1] = child[0], child[1]
            grid_add(gW, Wt.nxt, nw, child[0], child[1])
            j = nw
            nw += 1
        for d in range(3):
            T.Q[n, d] = child[d]
        T.parent[n], T.rate[n], T.dur[n], T.cost[n], T.active[n], T.kids[n] = sel, k, dt, c, True, 0
        T.kids[sel] += 1
        grid_add(gT, T.nxt, n, child[0], child[1])
        Wt.rep[j] = n
        if old >= 0:
            T.active[old] = False
            while old > 0 and not T.active[old] and T.kids[old] == 0 and old != best:  # a dead leaf chain goes
                p = T.parent[old]
                T.kids[p] -= 1
                T.parent[old] = -2
                old = p
        n += 1
        if np.hypot(child[0] - st.gx, child[1] - st.gy) <= st.tol and c < best_cost:
            return n, nw, n - 1, c, it + 1, 1
    return n, nw, best, best_cost, samples.shape[0], 0
