"""Compiled pieces of AORRTC for car-like cars (numba): nearest nodes and steps along curves.

A tree of the start grows the way the car drives (node -> new node); a tree of the goal grows
against it (new node -> node), so its distances are the curve lengths new node -> node.  The
distance between poses is the shortest curve's length (`spaces.curves.word`), which is never less
than the straight distance between positions nor R times the heading change (the pose point turns
on arcs of radius at least R): `lower_bound`, which the nearest-node scan sorts by so it computes
few curves.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..jit.compiled import njit
from ..spaces.angle_kernels import wrap_angle
from ..spaces.curves import pose_along, word
from ..validity.kernels import curve_motion


@njit(cache=True)
def lower_bound(a, b, R):
    """A lower bound of the shortest curve's length between poses a and b, either way."""
    e = math.hypot(b[0] - a[0], b[1] - a[1])
    return max(e, R * abs(wrap_angle(b[2] - a[2])))


@njit(cache=True)
def curve_length(kind, a, b, R, forward, kinds, lens):
    """Length of the shortest curve a -> b (forward) or b -> a."""
    if forward:
        return word(kind, a, b, R, kinds, lens)
    return word(kind, b, a, R, kinds, lens)


@njit(cache=True)
def aug_nearest(kind, Q, g, n, x, c, R, forward, kinds, lens, key):
    """(node, curve length) of the node of Q[:n] nearest to (x, c) in the augmented metric
    d^2 + (g - c)^2 among those with g + d <= c (d: the curve node -> x, or x -> node when not
    `forward`); c = inf: the plain nearest by curve length.  (-1, inf) when none can reach x.
    `key`: a buffer of at least n floats.

    Curves are computed only where the lower bound could still win: the node of least bound
    first, then, in order of bound, the nodes whose bound is below the best so far."""
    finite = c < np.inf
    lo, first = np.inf, -1
    for i in range(n):
        e = lower_bound(Q[i], x, R)
        if finite:
            k = e * e + (g[i] - c) * (g[i] - c) if g[i] + e <= c else np.inf
        else:
            k = e
        key[i] = k
        if k < lo:
            lo, first = k, i
    if first < 0:
        return -1, np.inf
    best, near, dn = np.inf, -1, np.inf

    def consider(i, best, near, dn):
        d = curve_length(kind, Q[i], x, R, forward, kinds, lens)
        if finite:
            if g[i] + d <= c:
                v = d * d + (g[i] - c) * (g[i] - c)
                if v < best:
                    return v, i, d
        elif d < best:
            return d, i, d
        return best, near, dn
    best, near, dn = consider(first, best, near, dn)
    m = 0
    idx = np.empty(n, np.int64)
    for i in range(n):
        if key[i] < best and i != first:
            idx[m] = i
            m += 1
    order = np.argsort(key[idx[:m]])
    for r in range(m):
        i = idx[order[r]]
        if key[i] >= best:
            break
        best, near, dn = consider(i, best, near, dn)
    return near, dn


@njit(cache=True)
def steer(kind, a, x, h, R, forward, kinds, lens, q):
    """Fill q with the pose at most h along the shortest curve a -> x (forward) or x -> a (the
    pose h before a); returns the length of the curve between a and q the same way."""
    L = curve_length(kind, a, x, R, forward, kinds, lens)
    if L <= h:
        q[:] = x
        return L
    if forward:
        pose_along(a, kinds, lens, R, h, q)
    else:
        pose_along(x, kinds, lens, R, L - h, q)
    return curve_length(kind, a, q, R, forward, kinds, lens)


#: a tree of one search: poses Q (cap, 3), cost from the root g, parent (-1 at the root), a
#: buffer `key` (cap,) for the nearest-node scan; `forward`: it grows the way the car drives
CurveTree = namedtuple("CurveTree", "Q g parent key forward")
#: the car and scene as `validity.kernels.curve_motion` takes them, and scratch arrays
CurveGeo = namedtuple("CurveGeo", "ckind R rho local bounds G K lo hi eps max_evals P stack cnt kinds lens")


@njit(cache=True)
def _certified(T, geo, a, b):
    """The curve between a and b the way the car drives it in tree T, certified."""
    if T.forward:
        return curve_motion(geo.ckind, a, b, geo.R, geo.rho, geo.local, geo.bounds, geo.G, geo.K, geo.lo, geo.hi,
                            geo.eps, geo.max_evals, geo.P, geo.stack, geo.cnt)
    return curve_motion(geo.ckind, b, a, geo.R, geo.rho, geo.local, geo.bounds, geo.G, geo.K, geo.lo, geo.hi,
                        geo.eps, geo.max_evals, geo.P, geo.stack, geo.cnt)


@njit(cache=True)
def _to_far(T, far, q, geo):
    return curve_length(geo.ckind, q, far, geo.R, T.forward, geo.kinds, geo.lens)


@njit(cache=True)
def _step(T, n, near, x, h, c_max, far, geo, q):
    """Append to T (n nodes) the node one certified step (at most h) from `near` toward x: its
    index n, or -1 when the step is not free or cannot lie on a path cheaper than c_max."""
    a = T.Q[near]
    d = steer(geo.ckind, a, x, h, geo.R, T.forward, geo.kinds, geo.lens, q)
    g = T.g[near] + d
    if g + _to_far(T, far, q, geo) >= c_max or not _certified(T, geo, a, q):
        return -1
    T.Q[n, 0], T.Q[n, 1], T.Q[n, 2] = q[0], q[1], q[2]
    T.g[n] = g
    T.parent[n] = near
    return n


@njit(cache=True)
def _resample_parent(T, i, u, geo):
    """Cost-bound resampling: node i (the newest) takes a cheaper parent while one is found."""
    q = T.Q[i]
    g_hat = curve_length(geo.ckind, T.Q[0], q, geo.R, T.forward, geo.kinds, geo.lens)
    for r in range(u.shape[0]):
        c_range = T.g[i] - g_hat
        if c_range <= 0.0:
            return
        k, d = aug_nearest(geo.ckind, T.Q, T.g, i, q, g_hat + u[r] * c_range, geo.R, T.forward, geo.kinds, geo.lens,
                           T.key)
        if k < 0 or k == T.parent[i] or T.g[k] + d >= T.g[i] or not _certified(T, geo, T.Q[k], q):
            return
        T.parent[i] = k
        T.g[i] = T.g[k] + d


@njit(cache=True)
def _round(X, nX, Y, nY, x, u, ures, c_max, h, max_nodes, geo, q):
    """One iteration with X the growing tree: (nX, node of X, node of Y), the two nodes the same
    pose when a path cheaper than c_max connects them, else node of Y -1."""
    far = Y.Q[0]
    g_hat = curve_length(geo.ckind, X.Q[0], x, geo.R, X.forward, geo.kinds, geo.lens)
    h_hat = _to_far(X, far, x, geo)
    c = g_hat + u * max(c_max - g_hat - h_hat, 0.0)
    near, _ = aug_nearest(geo.ckind, X.Q, X.g, nX, x, c, geo.R, X.forward, geo.kinds, geo.lens, X.key)
    if near < 0:
        return nX, -1, -1
    i = _step(X, nX, near, x, h, c_max, far, geo, q)
    if i < 0:
        return nX, -1, -1
    nX += 1
    _resample_parent(X, i, ures, geo)
    j, _ = aug_nearest(geo.ckind, Y.Q, Y.g, nY, X.Q[i], c_max - X.g[i], geo.R, Y.forward, geo.kinds, geo.lens, Y.key)
    if j < 0:
        return nX, i, -1
    k = i
    while nX + nY < max_nodes and nX < X.Q.shape[0]:
        if lower_bound(X.Q[k], Y.Q[j], geo.R) <= 1e-12:
            if X.g[k] + Y.g[j] < c_max:
                return nX, k, j
            return nX, i, -1
        k2 = _step(X, nX, k, Y.Q[j], h, c_max, far, geo, q)
        if k2 < 0:
            break
        nX += 1
        k = k2
    return nX, i, -1


@njit(cache=True)
def curve_aox_chunk(A, nA, B, nB, targets, u, ures, it0, c_max, h, max_nodes, geo):
    """Iterations of one search, one per row of `targets` (A, the start's tree, grows on even
    iterations it0 + i, B on odd).  Returns (nA, nB, node of A, node of B, iterations): the two
    nodes the same pose when a path cheaper than c_max joins them, else both -1; it returns early
    when a tree is full or the node budget is spent."""
    q = np.empty(3)
    for it in range(targets.shape[0]):
        if nA + nB >= max_nodes or nA >= A.Q.shape[0] or nB >= B.Q.shape[0]:
            return nA, nB, -1, -1, it
        if (it0 + it) % 2 == 0:
            nA, i, j = _round(A, nA, B, nB, targets[it], u[it], ures[it], c_max, h, max_nodes, geo, q)
            if j >= 0:
                return nA, nB, i, j, it + 1
        else:
            nB, j, i = _round(B, nB, A, nA, targets[it], u[it], ures[it], c_max, h, max_nodes, geo, q)
            if i >= 0:
                return nA, nB, i, j, it + 1
    return nA, nB, -1, -1, targets.shape[0]
