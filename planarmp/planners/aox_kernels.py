"""Compiled search of AORRTC (numba): one RRT-Connect search in the cost-augmented space.

AORRTC (Wilson, Thomason, Kingston, Gammell, "AORRTC: Almost-surely asymptotically optimal
planning with RRT-Connect", RA-L 2025) applies the AO-x meta-algorithm to RRT-Connect: after a
first solution of cost c*, each further search runs in the space of (state, cost-to-come) pairs
and may only find paths cheaper than c*.  Here one search is `aox_chunk` over two trees whose
nodes carry their cost from their own root (g):

- a target x (drawn from the informed set by the caller) gets a cost bound
  c = g^ + u (c* - g^ - h^), g^ = d(root, x), h^ = d(x, other root), u uniform in [0, 1);
- its neighbour is the node nearest to (x, c) in the augmented metric sqrt(d^2 + (g - c)^2)
  among the nodes that can reach x within the bound (g + d(node, x) <= c; the root always can);
- the tree grows one certified step toward x, and the new node then looks for a cheaper parent
  by resampling its own bound below its cost (`RESAMPLES` tries, stopping at the first that
  gives nothing: the paper's cost-bound resampling);
- the new node reaches for the other tree's node nearest to it in the augmented space within
  the rest of the budget (c* - g), in certified steps along the straight line.  A connection is
  a path cheaper than c*: every node of a tree satisfies g + d(node, other root) < c*.

Costs are an objective's (`objectives`): a motion of metric length d between nodes of rates
r_a, r_b (cost per metric unit, from their clearances) costs d (r_a + r_b) / 2, and no motion
costs less than d * min_rate, the bound every cost test uses (g^, h^, the neighbour constraint,
the augmented metric's state term).  A node that cannot lie on a path cheaper than c* (its cost
plus min_rate times its distance to the other root) is not kept.  For path length min_rate is 1
and every rate 1.

Trees are `AOXTree`s (named arrays); node clearances and certified motions are those of the
RRT-Connect kernels (`tree_kernels`), so every edge is certified like every hand planner's.
Nearest neighbours are an exact scan (`_leaf_distances`' vectorised loop over coordinate-major
points): a cost-bounded search keeps its trees small, and the scan is exact under the constraint.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..jit.compiled import njit
from .tree_kernels import (
    _dist,
    _leaf_distances,
    _robot_motion_known,
    _robot_store,
    _robot_sweep,
    _steer,
    free_clearance,
)

#: a tree of one search: states Q (cap, dim), the same coordinate-major S (dim, cap), cost from
#: the root g, parent index (-1 at the root), clearance rows, a distance buffer (cap,), and each
#: node's cost rate
AOXTree = namedtuple("AOXTree", "Q S g parent clear buf rate")
#: the objective's rate w_len + w_clear / (clearance + offset), and its least value
Cost = namedtuple("Cost", "w_len w_clear offset min_rate")
#: Robot geometry and scene as the tree kernels take them, named
Geometry = namedtuple("Geometry", "rb G K lo hi eps W cnt")
Metric = namedtuple("Metric", "ang w p")
#: cost-bound resampling tries per new node
RESAMPLES = 4


@njit(cache=True)
def rate_at(cost, c):
    """Cost per metric unit at clearance c."""
    return cost.w_len + cost.w_clear / (max(c, 0.0) + cost.offset)


@njit(cache=True)
def _aox_nearest(T, n, x, c, m, cost):
    """The node of T[:n] nearest to (x, c) in the augmented metric among those with
    g + min_rate d(node, x) <= c, or -1 when none is."""
    _leaf_distances(T.S, 0, n, x, m.ang, m.w, m.p, T.buf)
    best, near = np.inf, -1
    lb = cost.min_rate
    for i in range(n):
        d = lb * (T.buf[i] if m.p == 1 else np.sqrt(T.buf[i]))
        gi = T.g[i]
        if gi + d <= c:
            v = d * d + (gi - c) * (gi - c)
            if v < best:
                best, near = v, i
    return near


@njit(cache=True)
def _step_from(T, n, near, x, h, ccap, geo, m, q, cost, far, c_max):
    """Append to T a node one certified step (at most h) from node `near` toward x; returns its
    index (= n) or -1 when the step or its end state is not free, or when the node cannot lie on
    a path cheaper than c_max (`far`: the other tree's root)."""
    a = T.Q[near]
    d = _steer(a, x, h, m.ang, m.w, m.p, q)
    if T.g[near] + cost.min_rate * (d + _dist(q, far, m.ang, m.w, m.p)) >= c_max:
        return -1
    cap = np.inf if cost.w_clear > 0 else ccap  # the rate needs the true clearance
    cq = free_clearance(geo.rb, q, geo.G, geo.K, geo.lo, geo.hi, geo.W, geo.cnt, cap)
    if cq <= geo.eps:
        geo.cnt[1] += 1
        return -1
    _robot_store(geo.rb, cq, geo.W, T.clear[n])
    if _robot_sweep(geo.rb, a, q) < max(T.clear[near, 0], cq) - geo.eps:
        geo.cnt[1] += 1
    elif not _robot_motion_known(geo.rb, a, q, T.clear[near], T.clear[n], geo.G, geo.K, geo.lo, geo.hi, geo.eps,
                                 geo.W, geo.cnt):
        return -1
    r = rate_at(cost, cq)
    g = T.g[near] + 0.5 * d * (T.rate[near] + r)
    if g + cost.min_rate * _dist(q, far, m.ang, m.w, m.p) >= c_max:
        return -1
    for j in range(q.shape[0]):
        T.Q[n, j] = q[j]
        T.S[j, n] = q[j]
    T.g[n] = g
    T.rate[n] = r
    T.parent[n] = near
    return n


@njit(cache=True)
def _resample_parent(T, n, i, u, geo, m, cost):
    """Cost-bound resampling: node i (the newest) takes a cheaper parent while one is found."""
    q = T.Q[i]
    g_hat = cost.min_rate * _dist(T.Q[0], q, m.ang, m.w, m.p)
    for r in range(u.shape[0]):
        c_range = max(T.g[i] - g_hat, 0.0)
        if c_range <= 0.0:
            return
        c = g_hat + u[r] * c_range
        k = _aox_nearest(T, i, q, c, m, cost)  # node i itself is not among the first i
        if k < 0 or k == T.parent[i]:
            return
        g = T.g[k] + 0.5 * _dist(T.Q[k], q, m.ang, m.w, m.p) * (T.rate[k] + T.rate[i])
        if g >= T.g[i]:
            return
        if not _robot_motion_known(geo.rb, T.Q[k], q, T.clear[k], T.clear[i], geo.G, geo.K, geo.lo, geo.hi, geo.eps,
                                   geo.W, geo.cnt):
            return
        T.parent[i] = k
        T.g[i] = g


@njit(cache=True)
def _aox_round(X, nX, Y, nY, x, u, ures, c_max, h, ccap, max_nodes, geo, m, cost, q):
    """One AORRTC iteration with X the growing tree.  Returns (nX, node of X, node of Y): the two
    nodes the same state when connected (a path cheaper than c_max), else node of Y -1."""
    far = Y.Q[0]
    g_hat = cost.min_rate * _dist(X.Q[0], x, m.ang, m.w, m.p)
    h_hat = cost.min_rate * _dist(x, far, m.ang, m.w, m.p)
    c = g_hat + u * max(c_max - g_hat - h_hat, 0.0)
    near = _aox_nearest(X, nX, x, c, m, cost)
    if near < 0:
        return nX, -1, -1
    i = _step_from(X, nX, near, x, h, ccap, geo, m, q, cost, far, c_max)
    if i < 0:
        return nX, -1, -1
    nX += 1
    _resample_parent(X, nX, i, ures, geo, m, cost)
    j = _aox_nearest(Y, nY, X.Q[i], c_max - X.g[i], m, cost)
    if j < 0:
        return nX, i, -1
    k = i
    while nX + nY < max_nodes and nX < X.Q.shape[0]:
        if _dist(X.Q[k], Y.Q[j], m.ang, m.w, m.p) <= 1e-12:
            if X.g[k] + Y.g[j] < c_max:
                return nX, k, j
            return nX, i, -1
        k2 = _step_from(X, nX, k, Y.Q[j], h, ccap, geo, m, q, cost, far, c_max)
        if k2 < 0:
            break
        nX += 1
        k = k2
    return nX, i, -1


@njit(cache=True)
def aox_chunk(A, nA, B, nB, targets, u, ures, it0, c_max, h, ccap, max_nodes, geo, m, cost):
    """AORRTC iterations, one per row of `targets` (A grows on even iterations it0 + i, B on odd).
    Returns (nA, nB, node of A, node of B, iterations): the two nodes the same state when a path
    cheaper than c_max connects them, else both -1."""
    q = np.empty(A.Q.shape[1])
    for it in range(targets.shape[0]):
        if nA + nB >= max_nodes or nA >= A.Q.shape[0] or nB >= B.Q.shape[0]:
            return nA, nB, -1, -1, it
        if (it0 + it) % 2 == 0:
            nA, i, j = _aox_round(A, nA, B, nB, targets[it], u[it], ures[it], c_max, h, ccap, max_nodes, geo, m, cost,
                                  q)
            if j >= 0:
                return nA, nB, i, j, it + 1
        else:
            nB, j, i = _aox_round(B, nB, A, nA, targets[it], u[it], ures[it], c_max, h, ccap, max_nodes, geo, m, cost,
                                  q)
            if i >= 0:
                return nA, nB, i, j, it + 1
    return nA, nB, -1, -1, targets.shape[0]
