"""Compiled tree planners (numba): RRT and RRT-Connect for the arm and the car, one loop each.

The robot enters as its packed geometry (the arm's line-segment links, or a rigid polygon in
SE(2); told apart by the tuple's type, at compile time), the metric through (angular mask,
weights, p): weighted L1 (p = 1, the arm's) or L2 (p = 2, the car's), angles wrapped.  Trees
live in caller-owned arrays so the loops run in chunks (the caller checks its time limit
between chunks); random targets are drawn by the caller's numpy Generator, so results depend
only on the course report's scenes.

Nearest neighbours are exact: a k-d tree over each tree's older nodes (branch and bound on box
distances under the same metric) plus a scan of the nodes added since its last rebuild.  Its
points are kept coordinate-major, so that a leaf is one vectorised loop, and its leaves are
large (`leaf_size`): a scan at ~0.4 ns a coordinate beats deeper branching, most of all in 7 or
8 joints, where a tree's nodes prune badly (random targets lie far from them).
Extensions are certified as everywhere in planarmp: an extension whose sweep bound is below the
larger end clearance (minus eps) is free; otherwise the bisection cover (`kernels`) decides.
"""
from __future__ import annotations

import numpy as np
from numba.extending import overload

from ..jit.compiled import njit
from ..spaces.angle_kernels import wrap_angle as _wrap
from ..spaces.base import TWO_PI
from ..validity.kernels import (
    MAX_EVALS,
    arm_clearance,
    arm_motion,
    arm_motion_known,
    arm_valid,
    poly_clearance,
    poly_motion,
    poly_motion_known,
    poly_valid,
)


def leaf_size(dim: int) -> int:
    """Points per k-d leaf: 128 up to 3 coordinates, 256 above (measured, `nearest` on uniform
    trees of 362 to 20,000 nodes: in SE(2) leaves of 128 took 0.6-1.2 us a query, leaves of 12
    1.1-1.7 us; in 4 joints 256 and 128 tie, smaller leaves are slower)."""
    return 128 if dim <= 3 else 256


# ---- metric ------------------------------------------------------------------------------------
@njit(cache=True)
def _coord_gap(a, b, angular):
    d = abs(a - b)
    if angular:
        return min(d, TWO_PI - d)
    return d


@njit(cache=True)
def _dist(a, b, ang, w, p):
    acc = 0.0
    for j in range(a.shape[0]):
        d = _coord_gap(a[j], b[j], ang[j]) * w[j]
        acc += d if p == 1 else d * d
    return acc if p == 1 else np.sqrt(acc)


# ---- k-d tree ----------------------------------------------------------------------------------
@njit(cache=True)
def _select(key, perm, s0, e0, kth):
    """Reorder key[s0:e0] (and perm with it) so that key[kth] is the value a sort would put
    there, no key before it larger and none after it smaller (Hoare's selection, O(e0 - s0))."""
    a, b = s0, e0 - 1
    while a < b:
        m = (a + b) // 2  # median-of-three pivot
        x, y, z = key[a], key[m], key[b]
        pivot = max(min(x, y), min(max(x, y), z))
        i, j = a, b
        while i <= j:
            while key[i] < pivot:
                i += 1
            while key[j] > pivot:
                j -= 1
            if i <= j:
                key[i], key[j] = key[j], key[i]
                perm[i], perm[j] = perm[j], perm[i]
                i += 1
                j -= 1
        if kth <= j:
            b = j
        elif kth >= i:
            a = i
        else:
            return


@njit(cache=True)
def kd_build(Q, n, kd):
    """Static k-d tree over Q[:n] (boxes in raw coordinates); its points are also copied
    coordinate-major in leaf order (S), so that a leaf's distances are one vectorised loop."""
    perm, lo, hi, left, right, start, end, built, S, buf = kd[:10]
    dim = Q.shape[1]
    leaf = buf.shape[0]
    for i in range(n):
        perm[i] = i
    key = np.empty(n)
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
        if e0 - s0 <= leaf:
            left[k] = right[k] = -1
            continue
        sd, spread = 0, -1.0
        for j in range(dim):
            if hi[k, j] - lo[k, j] > spread:
                sd, spread = j, hi[k, j] - lo[k, j]
        mid = (s0 + e0) // 2
        for t in range(s0, e0):
            key[t] = Q[perm[t], sd]
        _select(key, perm, s0, e0, mid)
        left[k], right[k] = count, count + 1
        start[count], end[count] = s0, mid
        start[count + 1], end[count + 1] = mid, e0
        stack[top], stack[top + 1] = count, count + 1
        top += 2
        count += 2
    for j in range(dim):
        for t in range(n):
            S[j, t] = Q[perm[t], j]
    built[0] = n


@njit(cache=True)
def _box_bound(tgt, lo, hi, k, ang, w, p):
    acc = 0.0
    for j in range(tgt.shape[0]):
        t = tgt[j]
        if t < lo[k, j] or t > hi[k, j]:
            d = min(_coord_gap(t, lo[k, j], ang[j]), _coord_gap(t, hi[k, j], ang[j])) * w[j]
            acc += d if p == 1 else d * d
    return acc


@njit(cache=True)
def _leaf_distances(S, s0, e0, tgt, ang, w, p, buf):
    """buf[:e0 - s0] = the metric's distances (p = 1) or squared distances (p = 2) from tgt to
    the points S[:, s0:e0], summed coordinate by coordinate in index order.  The loops run over views
    indexed from 0, which lets LLVM vectorise them (an offset index defeats it)."""
    m = e0 - s0
    out = buf[:m]
    out[:] = 0.0
    for j in range(tgt.shape[0]):
        tj, wj, row = tgt[j], w[j], S[j, s0:e0]
        if ang[j]:
            for t in range(m):
                d = abs(tj - row[t])
                d = min(d, TWO_PI - d) * wj
                out[t] += d if p == 1 else d * d
        else:
            for t in range(m):
                d = abs(tj - row[t]) * wj
                out[t] += d if p == 1 else d * d


@njit(cache=True)
def _leaf_best(S, perm, s0, e0, tgt, ang, w, p, buf, best, near):
    """The nearer of (best, near) and the leaf's points S[:, s0:e0] (ties: the lowest index)."""
    _leaf_distances(S, s0, e0, tgt, ang, w, p, buf)
    for t in range(e0 - s0):
        d = buf[t]
        if d <= best:
            i = perm[s0 + t]
            if d < best or i < near:
                best, near = d, i
    return best, near


@njit(cache=True)
def nearest(n_nodes, tgt, kd, ang, w, p):
    """Exact nearest of the first n_nodes nodes (indexed by `kd_build`, then `kd_append`) to tgt
    (ties: the lowest index).  Each box's bound is computed once, when it is pushed with it."""
    perm, lo, hi, left, right, start, end, built, S, buf, stack, sb = kd
    n_built = built[0]
    best, near = np.inf, -1
    if n_built > 0:
        stack[0], sb[0] = 0, 0.0
        top = 1
        while top > 0:
            top -= 1
            if sb[top] > best:
                continue
            k = stack[top]
            if left[k] < 0:
                best, near = _leaf_best(S, perm, start[k], end[k], tgt, ang, w, p, buf, best, near)
                continue
            a, b = left[k], right[k]
            ba, bb = _box_bound(tgt, lo, hi, a, ang, w, p), _box_bound(tgt, lo, hi, b, ang, w, p)
            if ba < bb:
                a, b, ba, bb = b, a, bb, ba
            if ba <= best:  # the farther child below, the nearer on top (popped first)
                stack[top], sb[top] = a, ba
                top += 1
            if bb <= best:
                stack[top], sb[top] = b, bb
                top += 1
    for t in range(n_built, n_nodes, buf.shape[0]):  # the nodes added since (`kd_append`), in order
        best, near = _leaf_best(S, perm, t, min(t + buf.shape[0], n_nodes), tgt, ang, w, p, buf, best, near)
    return near


@njit(cache=True)
def kd_append(kd, i, q):
    """Node i (= the node count) joins the unindexed tail that `nearest` scans."""
    perm, S = kd[0], kd[8]
    perm[i] = i
    for j in range(q.shape[0]):
        S[j, i] = q[j]


@njit(cache=True)
def _maybe_rebuild(Q, n, kd):
    if n - kd[7][0] > max(64, kd[7][0] // 16):  # rebuild when the unindexed tail grows
        kd_build(Q, n, kd)


def kd_arrays(capacity: int, dim: int):
    """Work arrays of a k-d tree over up to `capacity` nodes (then: one leaf's distances, its
    length the leaf size; the search stack of boxes and their bounds)."""
    leaf = leaf_size(dim)
    m = 4 * (capacity // leaf + 2)
    return (np.empty(capacity, np.int64), np.empty((m, dim)), np.empty((m, dim)), np.full(m, -1, np.int64),
            np.full(m, -1, np.int64), np.zeros(m, np.int64), np.zeros(m, np.int64), np.zeros(1, np.int64),
            np.empty((dim, capacity)), np.empty(leaf), np.empty(256, np.int64), np.empty(256))


# ---- the robot: clearance, sweep bound, certified motion ------------------------------------------
# A robot enters as its packed tuple `rb`, whose length says what it is: ARM_RB items for the arm
# (base, L, lever, lever_parts, bounds, self_collision), POLY_RB for a rigid polygon (local body,
# walls in clearance, rho, bounds).  The dispatch is on the tuple's type, at compile time: a car's
# loops compile none of the arm's kernels, and the reverse.
ARM_RB, POLY_RB = 6, 4


def _is_arm(rb) -> bool:
    """At compile time: does the numba type of a packed robot tuple describe the arm?"""
    if len(rb) not in (ARM_RB, POLY_RB):
        raise TypeError(f"a packed robot has {ARM_RB} (arm) or {POLY_RB} (polygon) items, not {len(rb)}")
    return len(rb) == ARM_RB


def _robot_clearance(rb, q, G, K, lo, hi, W, cnt, cap):
    """min(clearance, cap) of the robot at q; W: work arrays."""


def _robot_valid(rb, q, G, K, lo, hi, W, cnt):
    """Is the robot free at q (a yes/no test, cheaper than a clearance)?"""


def _robot_sweep(rb, a, b):
    """An upper bound on how far any body point moves along the motion a -> b."""


def _robot_motion(rb, a, b, G, K, lo, hi, eps, W, cnt):
    """Certified motion a -> b."""


def _robot_motion_known(rb, a, b, ca, cb, G, K, lo, hi, eps, W, cnt):
    """`_robot_motion` for ends whose clearance rows (see `store_clearance`) are known."""


def _robot_store(rb, c, W, row):
    """A node's clearance row: [0] the body's clearance c; for the arm [1:] its per-link
    clearances (left in W by the last clearance call)."""


@overload(_robot_clearance)
def _ol_clearance(rb, q, G, K, lo, hi, W, cnt, cap):
    if _is_arm(rb):
        def arm(rb, q, G, K, lo, hi, W, cnt, cap):
            base, L, lever, lever_parts, bounds, sc = rb
            return arm_clearance(q, cap, base, L, sc, bounds, G, K, lo, hi, W[0], W[1], cnt)
        return arm

    def poly(rb, q, G, K, lo, hi, W, cnt, cap):
        local, walls, rho, bounds = rb
        return poly_clearance(q, cap, local, walls, bounds, G, K, lo, hi, W[4], cnt)
    return poly


@overload(_robot_valid)
def _ol_valid(rb, q, G, K, lo, hi, W, cnt):
    if _is_arm(rb):
        def arm(rb, q, G, K, lo, hi, W, cnt):
            base, L, lever, lever_parts, bounds, sc = rb
            return arm_valid(q, base, L, sc, bounds, G, K, lo, hi, W[0], cnt)
        return arm

    def poly(rb, q, G, K, lo, hi, W, cnt):
        local, walls, rho, bounds = rb
        return poly_valid(q, local, walls, bounds, G, K, lo, hi, W[4], cnt)
    return poly


@overload(_robot_sweep)
def _ol_sweep(rb, a, b):
    if _is_arm(rb):
        def arm(rb, a, b):
            lever = rb[2]
            s = 0.0
            for j in range(a.shape[0]):
                s += abs(_wrap(b[j] - a[j])) * lever[j]
            return s
        return arm

    def poly(rb, a, b):
        return np.hypot(b[0] - a[0], b[1] - a[1]) + rb[2] * abs(_wrap(b[2] - a[2]))
    return poly


@overload(_robot_motion)
def _ol_motion(rb, a, b, G, K, lo, hi, eps, W, cnt):
    if _is_arm(rb):
        def arm(rb, a, b, G, K, lo, hi, eps, W, cnt):
            base, L, lever, lever_parts, bounds, sc = rb
            P, parts, Wm, stack, Pp = W
            return arm_motion(a, b, base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, MAX_EVALS, P, parts, Wm,
                              stack, cnt)
        return arm

    def poly(rb, a, b, G, K, lo, hi, eps, W, cnt):
        local, walls, rho, bounds = rb
        return poly_motion(a, b, rho, local, walls, bounds, G, K, lo, hi, eps, MAX_EVALS, W[4], W[3], cnt)
    return poly


@overload(_robot_motion_known)
def _ol_motion_known(rb, a, b, ca, cb, G, K, lo, hi, eps, W, cnt):
    if _is_arm(rb):
        def arm(rb, a, b, ca, cb, G, K, lo, hi, eps, W, cnt):
            base, L, lever, lever_parts, bounds, sc = rb
            P, parts, Wm, stack, Pp = W
            return arm_motion_known(a, b, ca[1:], cb[1:], base, L, sc, bounds, G, K, lo, hi, lever_parts, eps,
                                    MAX_EVALS, P, Wm, stack, cnt)
        return arm

    def poly(rb, a, b, ca, cb, G, K, lo, hi, eps, W, cnt):
        local, walls, rho, bounds = rb
        return poly_motion_known(a, b, ca[0], cb[0], rho, local, walls, bounds, G, K, lo, hi, eps, MAX_EVALS, W[4],
                                 W[3], cnt)
    return poly


@overload(_robot_store)
def _ol_store(rb, c, W, row):
    if _is_arm(rb):
        def arm(rb, c, W, row):
            row[0] = c
            parts = W[1]
            for i in range(parts.shape[0]):
                row[1 + i] = parts[i]
        return arm

    def poly(rb, c, W, row):
        row[0] = c
    return poly


@njit(cache=True)
def clearance(rb, q, G, K, lo, hi, W, cnt, cap):
    """min(clearance, cap) of the packed robot rb at q (for Python callers)."""
    return _robot_clearance(rb, q, G, K, lo, hi, W, cnt, cap)


@njit(cache=True)
def free_clearance(rb, q, G, K, lo, hi, W, cnt, cap):
    """`_robot_clearance` of a state that passes the boolean test first, 0 for one that fails it
    (a state that fails has clearance 0 anyway).  Most random extensions of a long step end in
    collision, and the test costs a fraction of a clearance: it exits at the first contact and
    computes no distance."""
    if not _robot_valid(rb, q, G, K, lo, hi, W, cnt):
        return 0.0
    cnt[0] -= 1  # the same state's clearance next: one state evaluated, counted once
    return _robot_clearance(rb, q, G, K, lo, hi, W, cnt, cap)


@njit(cache=True)
def store_clearance(rb, c, W, row):
    """A node's clearance row (see `_robot_store`), for Python callers."""
    _robot_store(rb, c, W, row)


@njit(cache=True)
def _steer(a, tgt, h, ang, w, p, out):
    """out = the state h along the metric line a -> tgt (tgt itself when closer); returns the
    distance covered."""
    d = _dist(a, tgt, ang, w, p)
    if d <= h:
        for j in range(a.shape[0]):
            out[j] = tgt[j]
        return d
    f = h / d
    for j in range(a.shape[0]):
        dj = _wrap(tgt[j] - a[j]) if ang[j] else tgt[j] - a[j]
        out[j] = a[j] + f * dj
        if ang[j]:
            out[j] = _wrap(out[j])
    return h


@njit(cache=True, inline="always")
def _extend(Q, parent, clear, n, kd, tgt, h, ccap, rb, G, K, lo, hi, eps, ang, w, p, W, q, cnt):
    """Grow the tree Q[:n] one certified step toward tgt; returns the new node's index or -1.
    Inlined into its callers: passed to a call, its twenty-odd arrays would each cost two atomic
    reference-count operations, about as much as the query's distances.  Node clearances are
    stored capped at `ccap`, the most any motion of one step can sweep (plus a margin): a larger
    value certifies nothing more, and the cap lets the distance loops skip obstacles farther
    than that."""
    _maybe_rebuild(Q, n, kd)
    near = nearest(n, tgt, kd, ang, w, p)
    a = Q[near]
    _steer(a, tgt, h, ang, w, p, q)
    # every attempted extension is one motion check, as OMPL's validator counts it: also one
    # whose new end state is invalid, and one certified by an end clearance alone
    cq = free_clearance(rb, q, G, K, lo, hi, W, cnt, ccap)
    if cq <= eps:
        cnt[1] += 1
        return -1
    _robot_store(rb, cq, W, clear[n])  # row n is free: the new node's, if it is kept
    if _robot_sweep(rb, a, q) < max(clear[near, 0], cq) - eps:
        cnt[1] += 1
    elif not _robot_motion_known(rb, a, q, clear[near], clear[n], G, K, lo, hi, eps, W, cnt):
        return -1
    for j in range(q.shape[0]):  # a loop: an array assignment compiles numba's shape checks (seconds)
        Q[n, j] = q[j]
    kd_append(kd, n, q)
    parent[n] = near
    return n


# ---- planners ----------------------------------------------------------------------------------
@njit(cache=True)
def rrt_chunk(Q, parent, clear, n, kd, goal, targets, use_goal, h, ccap, tol, max_nodes, rb, G, K, lo, hi, eps,
              ang, w, p, W, cnt):
    """One RRT iteration per row of `targets` (the goal where use_goal).  Returns (node count,
    index of the node joined to the goal or -1, goal appended?, iterations)."""
    q = np.empty(Q.shape[1])
    for it in range(targets.shape[0]):
        if n >= max_nodes or n >= Q.shape[0]:  # the budget, or the arrays, are full
            return n, -1, False, it
        tgt = goal if use_goal[it] else targets[it]
        i = _extend(Q, parent, clear, n, kd, tgt, h, ccap, rb, G, K, lo, hi, eps, ang, w, p, W, q, cnt)
        if i < 0:
            continue
        n += 1
        dg = _dist(Q[i], goal, ang, w, p)
        if dg <= tol:
            if dg <= 1e-12:
                return n, i, False, it + 1
            if _robot_motion(rb, Q[i], goal, G, K, lo, hi, eps, W, cnt):
                return n, i, True, it + 1
    return n, -1, False, targets.shape[0]


@njit(cache=True)
def _connect_round(QX, PX, CX, nX, kdX, QY, PY, CY, nY, kdY, tgt, h, ccap, max_nodes, rb, G, K, lo, hi, eps,
                   ang, w, p, W, q, qn, cnt):
    """One RRT-Connect round: extend tree X one step toward tgt, then extend tree Y greedily
    toward the new node until it is reached or blocked.  Returns (nX, nY, node of X, node of Y),
    the two nodes the same configuration when connected, else -1 for the second."""
    i = _extend(QX, PX, CX, nX, kdX, tgt, h, ccap, rb, G, K, lo, hi, eps, ang, w, p, W, q, cnt)
    if i < 0:
        return nX, nY, -1, -1
    nX += 1
    for j in range(qn.shape[0]):  # a loop: an array assignment compiles numba's shape checks (seconds)
        qn[j] = QX[i, j]
    while nX + nY < max_nodes and nX < QX.shape[0] and nY < QY.shape[0]:
        j = _extend(QY, PY, CY, nY, kdY, qn, h, ccap, rb, G, K, lo, hi, eps, ang, w, p, W, q, cnt)
        if j < 0:
            break
        nY += 1
        if _dist(QY[j], qn, ang, w, p) <= 1e-12:
            return nX, nY, i, j
    return nX, nY, i, -1


@njit(cache=True)
def connect_chunk(QA, PA, CA, nA, kdA, QB, PB, CB, nB, kdB, targets, it0, h, ccap, max_nodes, rb, G, K, lo, hi, eps,
                  ang, w, p, W, cnt):
    """RRT-Connect: per target, one `_connect_round`; the trees swap roles every iteration
    (iteration it0 + i extends A when even).  Returns (nA, nB, node of A, node of B, iterations):
    the two nodes are the same configuration when connected, else both -1."""
    q = np.empty(QA.shape[1])
    qn = np.empty(QA.shape[1])
    for it in range(targets.shape[0]):
        if nA + nB >= max_nodes or nA >= QA.shape[0] or nB >= QB.shape[0]:  # the budget, or the arrays, are full
            return nA, nB, -1, -1, it
        if (it0 + it) % 2 == 0:
            nA, nB, i, j = _connect_round(QA, PA, CA, nA, kdA, QB, PB, CB, nB, kdB, targets[it], h, ccap, max_nodes,
                                          rb, G, K, lo, hi, eps, ang, w, p, W, q, qn, cnt)
            if j >= 0:
                return nA, nB, i, j, it + 1
        else:
            nB, nA, j, i = _connect_round(QB, PB, CB, nB, kdB, QA, PA, CA, nA, kdA, targets[it], h, ccap, max_nodes,
                                          rb, G, K, lo, hi, eps, ang, w, p, W, q, qn, cnt)
            if i >= 0:
                return nA, nB, i, j, it + 1
    return nA, nB, -1, -1, targets.shape[0]
