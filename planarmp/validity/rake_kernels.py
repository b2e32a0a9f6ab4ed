"""A motion of the arm tested as a rake: many states along it at once, lane by lane.

The stretch t in [t0, t1] of a straight joint-space motion a -> a + D is sampled at the
midpoints t_j = t0 + (j + 1/2) h of m equal intervals (h = (t1 - t0) / m); every state of the
stretch lies within h/2 of one of them in t.  A point of link i moves at most M_i |dt| (M_i: the
link's sweep bound over the whole motion, linear in the joint differences), so within
r_i = M_i h / 2 of where it is at the nearest rake state.  Hence:

- **free**: if at every rake state each link's distance to every obstacle, and its far joint's
  distance to the walls, exceeds r_i + eps, and with self-collision on two links that are not
  neighbours are farther apart than r_i + r_j + eps, then every state of the stretch has
  clearance > eps: it is free (and the bisection cover would certify it too);
- **hit**: if some rake state has a link touching an obstacle, a joint within eps of a wall, or
  two links touching, the motion holds a state of clearance < eps, which no certified motion
  does (the cover rejects it too);
- **unknown** otherwise: a rake state lies between eps and its inflation from something; the
  caller decides with the exact cover.

The lanes (rake states) sit in the inner loops, coordinate-major (`X[i, j]`: joint i in lane j),
so the forward kinematics and the separating-axis bounds are vectorisable loops, and a per-link
box over all lanes skips obstacles that are far from the whole motion (the broad phase).  No
state gets an exact distance: a lane is decided by a lower bound, and refined where it cannot.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit.compiled import njit
from .kernels import _arm_sweeps
from .primitives import INORM, NC, NX, NY, VX, VY, _aabb_gap, _links_dist

FREE, HIT, UNKNOWN = 1, 0, -1
#: the most rake states of one test (the lanes of the work rows)
MAX_LANES = 64
#: rake states of one refinement step of `arm_rake_cover`
LANES = 4


@njit(cache=True)
def rake_rows(n):
    """Work rows of an n-link rake: joint x (n + 1 rows), joint y (n + 1), a bound, cos, sin, the
    lanes' verdicts, 8 rows for one link's axes and projections."""
    return np.empty((2 * n + 14, MAX_LANES))


@njit(cache=True)
def rake_lanes(span, spacing):
    """The number of rake states for a stretch of `span` (in t) at most `spacing` apart: the
    smallest power of two >= 4 that reaches it, at most MAX_LANES."""
    m = 4
    while m < MAX_LANES and span > m * spacing:
        m *= 2
    return m


@njit(cache=True)
def _rake_joints(a, D, t0, h, m, base, L, X, Y, C, S):
    """Forward kinematics of the m rake states t0 + (j + 1/2) h into X, Y rows 0..n (lanes
    0..m-1).  Link i's absolute angle is linear in t, so lane j + 1 is lane j turned by a fixed
    angle: two multiply-adds a lane instead of two trigonometric calls (the rounding this adds,
    under 1e-13 of a link's length over 64 lanes, is far inside eps)."""
    n = a.shape[0]
    th0, dth = 0.0, 0.0
    for j in range(m):
        X[0, j], Y[0, j] = base[0], base[1]
    for i in range(n):
        th0 += a[i]
        dth += D[i]
        first = th0 + (t0 + 0.5 * h) * dth
        cs, sn = math.cos(first), math.sin(first)
        cd, sd = math.cos(h * dth), math.sin(h * dth)
        for j in range(m):
            C[j], S[j] = cs, sn
            cs, sn = cs * cd - sn * sd, sn * cd + cs * sd
        li = L[i]
        for j in range(m):
            X[i + 1, j] = X[i, j] + li * C[j]
            Y[i + 1, j] = Y[i, j] + li * S[j]


@njit(cache=True)
def _link_obstacles(i, m, r, eps, X, Y, G, K, lo, hi, LB, ST, U):
    """Link i at every rake state against the obstacles: True on a contact (HIT); otherwise a lane
    nearer than r + eps to an obstacle is marked UNKNOWN in ST.

    Each lane's distance is bounded below by the separating-axis gaps (the obstacle's edge
    normals, the link's normal and its direction, all unit): the largest gap is <= the distance,
    and it is > 0 iff the link and the obstacle are apart (for convex sets one of these axes
    separates), so no lane needs an exact distance; an UNKNOWN lane is refined by the caller.
    U: 8 work rows (the link's unit normal, 1/length, length, the projections' bounds)."""
    need = r + eps
    bx0, bx1, by0, by1 = np.inf, -np.inf, np.inf, -np.inf
    for j in range(m):
        bx0 = min(bx0, X[i, j], X[i + 1, j])
        bx1 = max(bx1, X[i, j], X[i + 1, j])
        by0 = min(by0, Y[i, j], Y[i + 1, j])
        by1 = max(by1, Y[i, j], Y[i + 1, j])
    near = False
    for o in range(G.shape[0]):
        if _aabb_gap(bx0, by0, bx1, by1, lo[o], hi[o]) <= need:
            near = True
    if not near:
        return False  # the whole rake of this link is far from every obstacle
    SX, SY, TX, LL, LS, HS, LT, HT = U[0], U[1], U[2], U[3], U[4], U[5], U[6], U[7]
    for j in range(m):
        dx, dy = X[i + 1, j] - X[i, j], Y[i + 1, j] - Y[i, j]
        ll = math.sqrt(dx * dx + dy * dy)
        inv = 1.0 / ll if ll > 0.0 else 0.0
        SX[j], SY[j], TX[j], LL[j] = -dy * inv, dx * inv, inv, ll
    for o in range(G.shape[0]):
        if _aabb_gap(bx0, by0, bx1, by1, lo[o], hi[o]) > need:
            continue
        g, k = G[o], K[o]
        for j in range(m):
            LB[j] = -np.inf
        for e in range(k):  # the obstacle's edge normals
            nx, ny, nc, inv = g[e, NX], g[e, NY], g[e, NC], g[e, INORM]
            for j in range(m):
                sa = nx * X[i, j] + ny * Y[i, j] - nc
                sb = nx * X[i + 1, j] + ny * Y[i + 1, j] - nc
                LB[j] = max(LB[j], min(sa, sb) * inv)
        for j in range(m):  # the link's normal and direction: its projection against the vertices'
            LS[j], HS[j], LT[j], HT[j] = np.inf, -np.inf, np.inf, -np.inf
        for e in range(k):
            px, py = g[e, VX], g[e, VY]
            for j in range(m):
                vx, vy = px - X[i, j], py - Y[i, j]
                w = SX[j] * vx + SY[j] * vy
                t = SY[j] * vx - SX[j] * vy
                LS[j], HS[j] = min(LS[j], w), max(HS[j], w)
                LT[j], HT[j] = min(LT[j], t), max(HT[j], t)
        for j in range(m):
            if TX[j] > 0.0:
                LB[j] = max(LB[j], LS[j], -HS[j], LT[j] - LL[j], -HT[j])
        for j in range(m):
            if LB[j] <= 0.0:
                return True
            if LB[j] <= need:
                ST[j] = UNKNOWN
    return False


@njit(cache=True)
def arm_rake(a, D, M, t0, t1, m, eps, base, L, sc, bounds, G, K, lo, hi, R, P, cnt):
    """The rake test of the stretch [t0, t1] of the motion a -> a + D (per-link sweep bounds M
    over the whole motion) at m states (see the module's docstring): HIT, or else each lane's
    verdict in R's status row (FREE: its interval [t0 + j h, t0 + (j + 1) h] is free; UNKNOWN).
    R: `rake_rows(n)`; P: (n + 1, 2) work rows."""
    n = a.shape[0]
    cnt[0] += m
    h = (t1 - t0) / m
    X, Y, LB, ST = R[0:n + 1], R[n + 1:2 * n + 2], R[2 * n + 2], R[2 * n + 5]
    _rake_joints(a, D, t0, h, m, base, L, X, Y, R[2 * n + 3], R[2 * n + 4])
    for j in range(m):
        ST[j] = FREE
    for i in range(n):
        ri = 0.5 * M[i] * h
        for j in range(m):
            x, y = X[i + 1, j], Y[i + 1, j]
            w = min(x - bounds[0], bounds[1] - x, y - bounds[2], bounds[3] - y)
            if w < eps:
                return HIT
            if w <= ri + eps:
                ST[j] = UNKNOWN
    for i in range(n):
        if _link_obstacles(i, m, 0.5 * M[i] * h, eps, X, Y, G, K, lo, hi, LB, ST, R[2 * n + 6:2 * n + 14]):
            return HIT
    if sc:
        for j in range(m):
            for i in range(n + 1):
                P[i, 0], P[i, 1] = X[i, j], Y[i, j]
            for i in range(n - 2):
                for k in range(i + 2, n):
                    need = 0.5 * (M[i] + M[k]) * h + eps
                    d = _links_dist(P, i, k, need * (1.0 + 1e-12))
                    if d <= 0.0:
                        return HIT
                    if d <= need:
                        ST[j] = UNKNOWN
    for j in range(m):
        if ST[j] == UNKNOWN:
            return UNKNOWN
    return FREE


@njit(cache=True)
def arm_rake_cover(a, D, M, t0, t1, eps, max_evals, base, L, sc, bounds, G, K, lo, hi, R, P, stack, cnt):
    """Certify the stretch [t0, t1] of the motion a -> a + D by rakes of LANES states that refine
    where they cannot tell: an UNKNOWN lane's interval is raked again (its inflation LANES
    times smaller), breadth-first, until every interval is free, a rake state is in contact
    (False), or `max_evals` rake states are spent (False: not certified, conservative)."""
    n = a.shape[0]
    ST = R[2 * n + 5]
    cap = stack.shape[0]
    stack[0, 0], stack[0, 1] = t0, t1
    head, count, evals = 0, 1, 0
    while count > 0:
        lo_t, hi_t = stack[head, 0], stack[head, 1]
        head = (head + 1) % cap
        count -= 1
        s = arm_rake(a, D, M, lo_t, hi_t, LANES, eps, base, L, sc, bounds, G, K, lo, hi, R, P, cnt)
        if s == HIT:
            return False
        evals += LANES
        if s == FREE:
            continue
        h = (hi_t - lo_t) / LANES
        for j in range(LANES):
            if ST[j] != UNKNOWN:
                continue
            if evals > max_evals or count + 1 > cap:
                return False
            tail = (head + count) % cap
            stack[tail, 0], stack[tail, 1] = lo_t + j * h, lo_t + (j + 1) * h
            count += 1
    return True


@njit(cache=True)
def arm_rake_motions(A, B, base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, max_evals, out, cnt):
    """Motions A[e] -> B[e] of the arm certified by refining rakes alone, ends included, into
    out (E,): the batch counterpart of `batch_kernels.arm_motions` with the rake in place of the
    bisection cover (the two are measured against each other in benchmarks/microseconds.py)."""
    n = A.shape[1]
    P = np.empty((n + 1, 2))
    D, M = np.empty(n), np.empty(n)
    R = rake_rows(n)
    stack = np.empty((4096, 2))
    for e in range(A.shape[0]):
        cnt[1] += 1
        _arm_sweeps(A[e], B[e], lever_parts, D, M)
        out[e] = arm_rake_cover(A[e], D, M, 0.0, 1.0, eps, max_evals, base, L, sc, bounds, G, K, lo, hi, R, P,
                                stack, cnt)
