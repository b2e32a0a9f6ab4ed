"""Compiled KPIECE (numba): a tree grown from the cells of a projection grid, for the arm and the car.

KPIECE (Sucan and Kavraki) covers a low-dimensional projection of the space with a grid and
grows one tree from its cells: each iteration picks the most important cell (few neighbours,
little coverage, few selections, a good score), mostly among the exterior ones (fewer than four
occupied neighbours: the frontier), a recent node of that cell, and a random state near it; a
free motion to that state adds a node, a blocked one halves the cell's score.  The projection
is the plane: the arm's end effector, the car's reference point.

Motions are certified as in `tree_kernels` (the node clearances stored with the tree, a motion
within the larger end clearance free at once, the bisection cover otherwise).  Random numbers
come from the caller's numpy Generator, a chunk at a time, so a run depends only on its seed.
"""
from __future__ import annotations

import numpy as np
from numba.extending import overload

from ..jit.compiled import njit
from ..spaces.angle_kernels import wrap_angle as _wrap
from .tree_kernels import (
    _dist,
    _is_arm,
    _robot_clearance,
    _robot_motion_known,
    _robot_store,
    _robot_sweep,
    _robot_valid,
)

#: per-run counters and settings in one int array: the node count, the cell count, the exterior
#: cell count, the iteration, the goal node (-1 until found)
N_NODES, N_CELLS, N_EXTERIOR, ITERATION, GOAL_NODE = range(5)
#: a node's flag: its motion from its parent unchecked (a lazy tree's), certified, or blocked (the
#: node and its subtree are out of the tree)
UNCHECKED, CERTIFIED, DEAD, DYING = 0, 1, 2, 3


def _robot_project(rb, q):
    """The plane point a state projects to: the arm's end effector, the car's reference point."""


@overload(_robot_project)
def _ol_project(rb, q):
    if _is_arm(rb):
        def arm(rb, q):
            base, L = rb[0], rb[1]
            a, x, y = 0.0, base[0], base[1]
            for i in range(q.shape[0]):
                a += q[i]
                x += L[i] * np.cos(a)
                y += L[i] * np.sin(a)
            return x, y
        return arm

    def poly(rb, q):
        return q[0], q[1]
    return poly


@njit(cache=True)
def _blocked_fast(rb, a, b, probes, ang, G, K, lo, hi, W, cnt, q):
    """True when one of `probes` evenly spaced inner states of a -> b is in collision: a sure
    rejection, found with yes/no tests before any certified cover runs."""
    dim = a.shape[0]
    for s in range(1, probes + 1):
        t = s / (probes + 1.0)
        for j in range(dim):
            q[j] = _wrap(a[j] + t * _wrap(b[j] - a[j])) if ang[j] else a[j] + t * (b[j] - a[j])
        if not _robot_valid(rb, q, G, K, lo, hi, W, cnt):
            return True
    return False


@njit(cache=True)
def _cell_at(grid, origin, size, x, y):
    """The grid indices of a plane point (points outside the grid's box go to its border cells)."""
    gx, gy = grid.shape
    i = int(np.floor((x - origin[0]) / size))
    j = int(np.floor((y - origin[1]) / size))
    return min(max(i, 0), gx - 1), min(max(j, 0), gy - 1)


@njit(cache=True)
def add_node(i, parent_i, dist_goal, rb, Q, parent, nxt, node_cell, grid, origin, size, cells, cellf, st):
    """Node i (its state already in Q[i]) joins its cell, which is created when new: its score
    (1 + log iteration) / (1 + distance to the goal), as KPIECE scores a new cell."""
    parent[i] = parent_i
    x, y = _robot_project(rb, Q[i])
    ci, cj = _cell_at(grid, origin, size, x, y)
    c = grid[ci, cj]
    if c < 0:
        c = st[N_CELLS]
        st[N_CELLS] += 1
        grid[ci, cj] = c
        # cells: [i, j, head node, nodes, neighbours, selections]; cellf: [score, importance]
        cells[c, 0], cells[c, 1], cells[c, 2], cells[c, 3], cells[c, 4], cells[c, 5] = ci, cj, -1, 0, 0, 1
        cellf[c, 0] = (1.0 + np.log(max(st[ITERATION], 1))) / (1.0 + dist_goal)
        st[N_EXTERIOR] += 1
        gx, gy = grid.shape
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            ni, nj = ci + di, cj + dj
            if 0 <= ni < gx and 0 <= nj < gy and grid[ni, nj] >= 0:
                o = grid[ni, nj]
                cells[c, 4] += 1
                cells[o, 4] += 1
                if cells[o, 4] == 4:
                    st[N_EXTERIOR] -= 1
                _importance(cells, cellf, o)
        if cells[c, 4] == 4:
            st[N_EXTERIOR] -= 1
    nxt[i] = cells[c, 2]
    cells[c, 2] = i
    cells[c, 3] += 1
    node_cell[i] = c
    _importance(cells, cellf, c)


@njit(cache=True)
def _importance(cells, cellf, c):
    """KPIECE's importance: score / ((neighbours + 1) coverage selections); -1 for a cell whose
    nodes were all removed (it is never selected)."""
    m = cells[c, 3]
    cellf[c, 1] = cellf[c, 0] / ((cells[c, 4] + 1.0) * m * cells[c, 5]) if m > 0 else -1.0


@njit(cache=True)
def _best_cell(cells, cellf, nc, exterior):
    best, best_c = -1.0, -1
    for c in range(nc):
        if (cells[c, 4] < 4) == exterior and cellf[c, 1] > best:
            best, best_c = cellf[c, 1], c
    return best_c


@njit(cache=True)
def _select_cell(cells, cellf, st, u, border):
    """The most important exterior cell with probability max(border, exterior share), else the
    most important interior one (the other kind when this one has no nodes); ties: the oldest."""
    nc, ne = st[N_CELLS], st[N_EXTERIOR]
    exterior = u < max(border, ne / nc)
    c = _best_cell(cells, cellf, nc, exterior)
    return c if c >= 0 else _best_cell(cells, cellf, nc, not exterior)


@njit(cache=True)
def _store_clearance(i, Q, clear, ccap, rb, G, K, lo, hi, W, cnt):
    """Node i's clearance row, computed when not known yet (a lazy tree adds nodes without one);
    returns its clearance."""
    if clear[i, 0] < 0.0:
        c = _robot_clearance(rb, Q[i], G, K, lo, hi, W, cnt, ccap)
        _robot_store(rb, c, W, clear[i])
    return clear[i, 0]


@njit(cache=True)
def _certify(u, v, Q, clear, ccap, rb, G, K, lo, hi, eps, W, cnt):
    """Is the motion from node u to node v free?  Certified as in `tree_kernels`."""
    cu = _store_clearance(u, Q, clear, ccap, rb, G, K, lo, hi, W, cnt)
    cv = _store_clearance(v, Q, clear, ccap, rb, G, K, lo, hi, W, cnt)
    if cu <= eps or cv <= eps:
        cnt[1] += 1
        return False
    if _robot_sweep(rb, Q[u], Q[v]) < max(cu, cv) - eps:
        cnt[1] += 1
        return True
    return _robot_motion_known(rb, Q[u], Q[v], clear[u], clear[v], G, K, lo, hi, eps, W, cnt)


@njit(cache=True)
def _remove_subtree(v, n, parent, flag, node_cell, cells, cellf):
    """Node v and every node below it leave the tree (a child comes after its parent)."""
    flag[v] = DYING
    for i in range(v + 1, n):
        if flag[i] != DEAD and flag[parent[i]] == DYING:
            flag[i] = DYING
    for i in range(v, n):
        if flag[i] == DYING:
            flag[i] = DEAD
            c = node_cell[i]
            cells[c, 3] -= 1
            _importance(cells, cellf, c)


@njit(cache=True)
def _certify_path(g, n, Q, parent, clear, flag, node_cell, cells, cellf, ccap, rb, G, K, lo, hi, eps, W, cnt, chain):
    """Certify the unchecked motions of the path root -> g, root side first; the first blocked
    one removes its subtree.  Returns True when the whole path is certified."""
    m = 0
    i = g
    while i > 0:
        chain[m] = i
        m += 1
        i = parent[i]
    for s in range(m - 1, -1, -1):
        v = chain[s]
        if flag[v] == CERTIFIED:
            continue
        if _certify(parent[v], v, Q, clear, ccap, rb, G, K, lo, hi, eps, W, cnt):
            flag[v] = CERTIFIED
        else:
            _remove_subtree(v, n, parent, flag, node_cell, cells, cellf)
            return False
    return True


@njit(cache=True)
def _pick_node(cells, nxt, flag, c, z):
    """A recent node of cell c: k back from the newest of its nodes in the tree, k ~ |N(0, 1)| m / 3
    (capped at its oldest), as KPIECE's half-normal choice."""
    m = cells[c, 3]
    back = min(int(abs(z) * m / 3.0), m - 1)
    a = cells[c, 2]
    while flag[a] == DEAD:
        a = nxt[a]
    for _ in range(back):
        a = nxt[a]
        while flag[a] == DEAD:
            a = nxt[a]
    return a


@njit(cache=True)
def kpiece_chunk(Q, parent, clear, nxt, node_cell, flag, grid, origin, size, cells, cellf, st, goal, U, Z, radius,
                 border, goal_bias, fail_factor, lazy, probes, ccap, rb, G, K, lo, hi, eps, ang, w, p, W, cnt, chain):
    """One KPIECE iteration per row of U (uniform draws: border choice, goal choice, then one per
    coordinate) and Z (a standard normal: which of the cell's nodes).  Returns the iterations run;
    st[GOAL_NODE] >= 0 once a node at the goal state is joined to the root by certified motions.

    Eager (lazy False), each motion is certified before its node is added, as KPIECE1 does.  Lazy,
    a node is added when it and `probes` evenly spaced states of its motion are free (yes/no
    tests); the motions of a path to the goal are certified when it is found, and the first
    blocked one takes its subtree out of the tree."""
    dim = Q.shape[1]
    qp = np.empty(dim)
    for it in range(U.shape[0]):
        n = st[N_NODES]
        if n >= Q.shape[0]:  # the arrays are full: the caller grows them
            return it
        st[ITERATION] += 1
        c = _select_cell(cells, cellf, st, U[it, 0], border)
        if cellf[c, 0] < 2.220446049250313e-16:  # the score decayed below double epsilon: lift all, as KPIECE does
            for o in range(st[N_CELLS]):
                cellf[o, 0] += 1.0 + np.log(max(st[ITERATION], 1))
                _importance(cells, cellf, o)
        cells[c, 5] += 1
        a = _pick_node(cells, nxt, flag, c, Z[it])
        to_goal = U[it, 1] < goal_bias
        q = Q[n]  # the candidate is drawn into row n, which is the new node's when it is kept
        for j in range(dim):
            if to_goal:
                q[j] = goal[j]
            else:
                v = Q[a, j] + (2.0 * U[it, 2 + j] - 1.0) * radius[j]
                q[j] = _wrap(v) if ang[j] else v
        clear[n, 0] = -1.0  # not known yet
        if lazy:
            ok = _robot_valid(rb, q, G, K, lo, hi, W, cnt) and not _blocked_fast(rb, Q[a], q, probes, ang, G, K, lo,
                                                                                 hi, W, cnt, qp)
            cnt[1] += 1
        else:
            ok = _certify(a, n, Q, clear, ccap, rb, G, K, lo, hi, eps, W, cnt)
        if not ok:
            cellf[c, 0] *= fail_factor
            _importance(cells, cellf, c)
            continue
        st[N_NODES] += 1
        flag[n] = UNCHECKED if lazy else CERTIFIED
        dg = 0.0 if to_goal else _dist(q, goal, ang, w, p)
        add_node(n, a, dg, rb, Q, parent, nxt, node_cell, grid, origin, size, cells, cellf, st)
        _importance(cells, cellf, c)
        if to_goal or dg <= 1e-12:
            if not lazy or _certify_path(n, n + 1, Q, parent, clear, flag, node_cell, cells, cellf, ccap, rb, G, K,
                                         lo, hi, eps, W, cnt, chain):
                st[GOAL_NODE] = n
                return it + 1
    return U.shape[0]
