"""Compiled RRT inner loop for the arm (numba): nearest node, steer, certified extension.

The same algorithm as `rrt.solve_rrt`, in machine code: the tree lives in caller-owned arrays
so the loop can run in chunks (the caller checks its time limit between chunks), and random
targets are drawn by the caller's numpy Generator, so results depend only on the seed.
Extensions are certified exactly as in the numpy checker: an extension shorter than the
larger end clearance is free; otherwise a bisection cover over per-link clearances and
per-link sweep bounds (conservative advancement) decides.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .._compiled import on_warm_up
from ..validity._single import arm_clearance, arm_motion

#: clearance evaluations one motion check may spend (as in validity.single)
MAX_EVALS = 100_000

TWO_PI = 2.0 * np.pi


@njit(cache=True)
def _wrap(a):
    return (a + np.pi) % TWO_PI - np.pi


@njit(cache=True)
def _diff(a, b, out):
    for j in range(a.shape[0]):
        out[j] = _wrap(b[j] - a[j])


@njit(cache=True)
def _dist(a, b):
    s = 0.0
    for j in range(a.shape[0]):
        s += abs(_wrap(b[j] - a[j]))
    return s


LEAF = 12


@njit(cache=True)
def _circ(a, b):
    d = abs(a - b)
    return min(d, TWO_PI - d)


@njit(cache=True)
def kd_build(Q, n, perm, lo, hi, left, right, start, end):
    """Static k-d tree over Q[:n] (boxes in raw joint coordinates); returns the node count.
    Node k holds perm[start[k]:end[k]]; leaves have left[k] == -1."""
    dim = Q.shape[1]
    for i in range(n):
        perm[i] = i
    stack = np.empty(128, np.int64)
    count = 1
    start[0], end[0] = 0, n
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        s0, e0 = start[k], end[k]
        for j in range(dim):
            lo[k, j], hi[k, j] = np.inf, -np.inf
        for t in range(s0, e0):
            i = perm[t]
            for j in range(dim):
                lo[k, j] = min(lo[k, j], Q[i, j])
                hi[k, j] = max(hi[k, j], Q[i, j])
        if e0 - s0 <= LEAF:
            left[k] = right[k] = -1
            continue
        sd, spread = 0, -1.0
        for j in range(dim):
            if hi[k, j] - lo[k, j] > spread:
                sd, spread = j, hi[k, j] - lo[k, j]
        seg = perm[s0:e0].copy()
        order = np.argsort(Q[seg, sd])
        for t in range(e0 - s0):
            perm[s0 + t] = seg[order[t]]
        mid = (s0 + e0) // 2
        left[k], right[k] = count, count + 1
        start[count], end[count] = s0, mid
        start[count + 1], end[count + 1] = mid, e0
        stack[top], stack[top + 1] = count, count + 1
        top += 2
        count += 2
    return count


@njit(cache=True)
def _box_bound(tgt, lo, hi, k):
    acc = 0.0
    for j in range(tgt.shape[0]):
        t = tgt[j]
        if t < lo[k, j] or t > hi[k, j]:
            acc += min(_circ(t, lo[k, j]), _circ(t, hi[k, j]))
    return acc


@njit(cache=True)
def _dist_le(Q, i, tgt, best):
    acc = 0.0
    for j in range(tgt.shape[0]):
        acc += _circ(tgt[j], Q[i, j])
        if acc >= best:
            return acc
    return acc


@njit(cache=True)
def kd_nearest(Q, tgt, perm, lo, hi, left, right, start, end, n_built, n_nodes):
    """Exact nearest of Q[:n_nodes] under the wrapped L1 metric: the k-d tree over the first
    n_built nodes (branch and bound on box distances), then a scan of the newer nodes."""
    best, near = np.inf, -1
    if n_built > 0:
        stack = np.empty(256, np.int64)
        stack[0] = 0
        top = 1
        while top > 0:
            top -= 1
            k = stack[top]
            if _box_bound(tgt, lo, hi, k) >= best:
                continue
            if left[k] < 0:
                for t in range(start[k], end[k]):
                    i = perm[t]
                    d = _dist_le(Q, i, tgt, best)
                    if d < best or (d == best and i < near):
                        best, near = d, i
                continue
            a, b = left[k], right[k]
            if _box_bound(tgt, lo, hi, a) < _box_bound(tgt, lo, hi, b):
                a, b = b, a
            stack[top], stack[top + 1] = a, b  # the nearer child is popped first
            top += 2
    for i in range(n_built, n_nodes):
        d = _dist_le(Q, i, tgt, best)
        if d < best:
            best, near = d, i
    return near, best


@njit(cache=True)
def rrt_chunk(Q, parent, clear, n_nodes, goal, targets, use_goal, step, tol, max_nodes,
              base, L, bounds, V, K, lo, hi, lever, lever_parts, eps, counter, kd):
    """Run one RRT iteration per row of `targets` (or the goal where use_goal).  Returns
    (node count, index of the node joined to the goal or -1, goal appended?, iterations).
    counter: [state evaluations, motion checks], incremented."""
    n = Q.shape[1]
    q = np.empty(n); D = np.empty(n)
    P = np.empty((n + 1, 2)); parts = np.empty(n); W = np.empty((3, n)); stack = np.empty((4096, 2))
    perm, klo, khi, kleft, kright, kstart, kend, built = kd
    n_built = built[0]
    for it in range(targets.shape[0]):
        if n_nodes - n_built > max(64, n_built // 16):  # rebuild when the unindexed tail grows
            kd_build(Q, n_nodes, perm, klo, khi, kleft, kright, kstart, kend)
            n_built = n_nodes
            built[0] = n_built
        if n_nodes >= max_nodes:
            return n_nodes, -1, False, it
        tgt = goal if use_goal[it] else targets[it]
        near, _ = kd_nearest(Q, tgt, perm, klo, khi, kleft, kright, kstart, kend, n_built, n_nodes)
        a = Q[near]
        _diff(a, tgt, D)
        d = 0.0
        for j in range(n):
            d += abs(D[j])
        if d <= step:
            for j in range(n):
                q[j] = tgt[j]
        else:
            for j in range(n):
                q[j] = _wrap(a[j] + step / d * D[j])
        cb = arm_clearance(q, np.inf, base, L, bounds, V, K, lo, hi, P, parts, counter)
        if cb <= eps:
            continue
        sweep = 0.0
        _diff(a, q, D)
        for j in range(n):
            sweep += abs(D[j]) * lever[j]
        if sweep < max(clear[near], cb) - eps:
            counter[1] += 1  # certified by an end clearance alone
        elif not arm_motion(a, q, base, L, bounds, V, K, lo, hi, lever_parts, eps, MAX_EVALS, P, parts, W, stack,
                            counter):
            continue
        Q[n_nodes] = q
        parent[n_nodes] = near
        clear[n_nodes] = cb
        n_nodes += 1
        dg = _dist(q, goal)
        if dg <= tol:
            if dg <= 1e-12:
                return n_nodes, n_nodes - 1, False, it + 1
            if arm_motion(q, goal, base, L, bounds, V, K, lo, hi, lever_parts, eps, MAX_EVALS, P, parts, W, stack,
                          counter):
                return n_nodes, n_nodes - 1, True, it + 1
    return n_nodes, -1, False, targets.shape[0]


def kd_arrays(capacity: int, dim: int):
    """Work arrays of the k-d tree for up to `capacity` nodes (see `kd_build`)."""
    m = 4 * (capacity // LEAF + 2)
    return (np.empty(capacity, np.int64), np.empty((m, dim)), np.empty((m, dim)), np.full(m, -1, np.int64),
            np.full(m, -1, np.int64), np.zeros(m, np.int64), np.zeros(m, np.int64), np.zeros(1, np.int64))


@on_warm_up
def _warm_up() -> None:
    Q = np.zeros((8, 2)); Q[0] = (0.1, 0.2)
    parent = np.full(8, -1, np.int64); clear = np.full(8, 1.0)
    V = np.array([[[4.0, 4.0], [6.0, 4.0], [5.0, 6.0]]]); K = np.array([3], np.int64)
    lo, hi = V.min(1), V.max(1)
    L = np.array([3.0, 3.0]); lever = np.array([6.0, 3.0]); lever_parts = np.array([[3.0, 6.0], [0.0, 3.0]])
    rrt_chunk(Q, parent, clear, 1, np.array([0.3, 0.1]), np.array([[1.0, -1.0]]), np.array([False]), 0.5, 0.1, 8,
              np.array([1.0, 1.0]), L, np.array([0.0, 10.0, 0.0, 10.0]), V, K, lo, hi, lever, lever_parts, 1e-5,
              np.zeros(2, np.int64), kd_arrays(8, 2))
