"""A stretch's curve reshaped for time: sequential quadratic programming (each QP solved by
Clarabel, an interior-point conic solver) over a clothoid spline between the stretch's two rest
poses, both kept exactly.

The curve is N equal pieces of length h whose curvature is linear along each (so the steering
angle is continuous); its nodes carry position, motion heading phi (the pose's heading, turned
by pi when reversing) and curvature.  Kinematics tie consecutive nodes (heading: the trapezoid
of the curvatures, exact; position: Simpson's rule on the heading's quadratic, error O(h^5)).
Cost, in seconds: the length driven at full speed, plus for each piece the steering change it
needs, (wheelbase dk / steer_rate)^2 vmax / h, small when the curvature changes slowly: a curve
whose steering can turn while the car drives fast.  Constraints: the end poses, the first
curvature (the steering carried through the cusp before), |curvature| within the car's, and the
clearance at SUB points along every piece (linearised by finite differences of the compiled
checker) above a floor: the margin, or half the initial curve's clearance where that is less.
Each iteration solves one QP in a trust region, the kinematic residual penalised in L1 (exact
for a large weight), and keeps the step when that merit falls and the clearance holds; a last
least-squares pass removes the residual to rounding.  The caller accepts the curve only if the
curve actually driven (each piece sampled as an exact clothoid) passes the certified motion check.
"""
from __future__ import annotations

import math

import numpy as np

#: node spacing (times the turning radius) and the most nodes a stretch gets
SPACING, MAX_NODES = 0.08, 240
#: clearance points per piece (its start and SUB - 1 inside)
SUB = 8
#: SQP iterations per stretch
ITERATIONS = 25


class _Stretch:
    """The variables' layout: x, y, phi, kappa for nodes 0..N, then h."""

    def __init__(self, N: int):
        self.N = N
        self.n = 4 * (N + 1) + 1

    def ix(self, k: int, i):
        return k * (self.N + 1) + np.asarray(i)

    @property
    def h(self) -> int:
        return self.n - 1


def _residuals(z: np.ndarray, L: _Stretch):
    """Kinematic residuals (3N,) and their sparse Jacobian (rows, cols, values)."""
    N = L.N
    x, y, p, k = (z[L.ix(j, np.arange(N + 1))] for j in range(4))
    h = z[L.h]
    i = np.arange(N)
    p0, p1, k0, k1 = p[:-1], p[1:], k[:-1], k[1:]
    pm = p0 + h * (3 * k0 + k1) / 8
    c0, c1, cm = np.cos(p0), np.cos(p1), np.cos(pm)
    s0, s1, sm = np.sin(p0), np.sin(p1), np.sin(pm)
    r_p = p1 - p0 - h * (k0 + k1) / 2
    r_x = x[1:] - x[:-1] - h / 6 * (c0 + 4 * cm + c1)
    r_y = y[1:] - y[:-1] - h / 6 * (s0 + 4 * sm + s1)
    rows, cols, vals = [], [], []

    def add(r, c, v):
        rows.append(np.broadcast_to(r, np.shape(v)).ravel())
        cols.append(np.broadcast_to(c, np.shape(v)).ravel())
        vals.append(np.ravel(v))
    ones = np.ones(N)
    # heading rows 0..N-1
    add(i, L.ix(2, i + 1), ones); add(i, L.ix(2, i), -ones)
    add(i, L.ix(3, i), -h / 2 * ones); add(i, L.ix(3, i + 1), -h / 2 * ones)
    add(i, np.full(N, L.h), -(k0 + k1) / 2)
    # x rows N..2N-1: d/dphi0 of -(h/6)(c0 + 4cm + c1) = (h/6)(s0 + 4 sm), etc.
    for row0, a0, am, a1, sgn, coord in ((N, s0, sm, s1, 1.0, 0), (2 * N, c0, cm, c1, -1.0, 1)):
        r = row0 + i
        add(r, L.ix(coord, i + 1), ones); add(r, L.ix(coord, i), -ones)
        add(r, L.ix(2, i), sgn * h / 6 * (a0 + 4 * am))
        add(r, L.ix(2, i + 1), sgn * h / 6 * a1)
        add(r, L.ix(3, i), sgn * h / 6 * 4 * am * h * 3 / 8)
        add(r, L.ix(3, i + 1), sgn * h / 6 * 4 * am * h / 8)
        base = (c0 + 4 * cm + c1) if coord == 0 else (s0 + 4 * sm + s1)
        add(r, np.full(N, L.h), -base / 6 + sgn * h / 6 * 4 * am * (3 * k0 + k1) / 8)
    res = np.concatenate([r_p, r_x, r_y])
    return res, (np.concatenate(rows), np.concatenate(cols), np.concatenate(vals))


def _poses(z: np.ndarray, L: _Stretch, d: int) -> np.ndarray:
    """The nodes as poses (x, y, theta)."""
    th = z[L.ix(2, np.arange(L.N + 1))] - (math.pi if d < 0 else 0.0)
    return np.c_[z[L.ix(0, np.arange(L.N + 1))], z[L.ix(1, np.arange(L.N + 1))], th]


def _cost(z: np.ndarray, L: _Stretch, wheelbase: float, lim) -> float:
    k = z[L.ix(3, np.arange(L.N + 1))]
    h = z[L.h]
    vmax = lim.speed
    return float(L.N * h / vmax + vmax * np.sum((wheelbase * np.diff(k) / lim.steer_rate) ** 2) / h)


def optimise_stretch(s: np.ndarray, P: np.ndarray, K: np.ndarray, d: int, kappa0: float | None, robot, checker,
                     margin: float):
    """(s, poses, curvature) of the stretch's reshaped curve, sampled as exact clothoids, or None
    when no better free curve is found.  The stretch runs from P[0] to P[-1] (both kept exactly),
    along the initial curve (s, P, K) (K: d heading / d arc), `d` its direction; `kappa0` the
    first curvature (None: free)."""
    import clarabel
    from scipy import sparse
    lim = robot.limits
    kmax = 1.0 / robot.turning_radius
    length = float(s[-1] - s[0])
    if length <= 1e-9:
        return None
    N = int(min(MAX_NODES, max(4, math.ceil(length / (SPACING * robot.turning_radius)))))
    L = _Stretch(N)
    flip = math.pi if d < 0 else 0.0
    u = np.linspace(s[0], s[-1], N + 1)
    phi_dense = np.unwrap(P[:, 2] + flip)
    z = np.concatenate([np.interp(u, s, P[:, 0]), np.interp(u, s, P[:, 1]), np.interp(u, s, phi_dense),
                        np.clip(np.interp(u, s, K), -kmax, kmax), [length / N]])
    fixed = {int(L.ix(0, 0)): P[0, 0], int(L.ix(1, 0)): P[0, 1], int(L.ix(2, 0)): z[L.ix(2, 0)],
             int(L.ix(0, N)): P[-1, 0], int(L.ix(1, N)): P[-1, 1], int(L.ix(2, N)): z[L.ix(2, N)]}
    if kappa0 is not None:
        fixed[int(L.ix(3, 0))] = float(np.clip(kappa0, -kmax, kmax))
    for j, v in fixed.items():
        z[j] = v
    rho, scale, wb = float(robot.rho), robot.turning_radius, lim.wheelbase
    ki = L.ix(3, np.arange(N + 1))
    sub = _SubPoints(N)
    M = 1e5 / scale  # merit weight of the kinematic residual (per unit length)
    D = sparse.csc_matrix((np.r_[-np.ones(N), np.ones(N)], (np.r_[np.arange(N), np.arange(N)],
                                                            np.r_[ki[:-1], ki[1:]])), shape=(N, L.n))

    def merit(zz):
        r, _ = _residuals(zz, L)
        return _cost(zz, L, wb, lim) + M * np.abs(r).sum(), np.abs(r).max()

    fix = np.array(sorted(fixed), int)
    DtD_n = (D.T @ D).tocsc()
    DtD = sparse.block_diag([DtD_n, sparse.csc_matrix((3 * N, 3 * N))]).tocsc()
    P_eps = sparse.diags(np.r_[np.full(L.n, 1e-6 / scale), np.full(3 * N, 1e-6 * M)]).tocsc()
    floor = None
    trust = 0.05 * scale
    cur, _ = merit(z)
    for _ in range(ITERATIONS):
        h = z[L.h]
        res, (rr, cc, vv) = _residuals(z, L)
        clear, grad = _clearance_and_gradient(checker, sub.poses(z, L, flip), rho)
        if floor is None:  # a point already nearer than the margin may not come nearer than half its clearance
            floor = np.minimum(margin, 0.5 * clear)
        w = 2 * lim.speed * (wb / lim.steer_rate) ** 2 / h
        Pm = (w * DtD + P_eps).tocsc()
        q = np.r_[w * (DtD_n @ z), np.full(3 * N, M)]  # slack: an L1 penalty via t >= |sigma|
        q[L.h] += N / lim.speed - lim.speed * np.sum((wb * np.diff(z[ki]) / lim.steer_rate) ** 2) / h ** 2
        lo, hi = _trust_box(z, L, trust, rho, kmax, scale, length)
        Am = _constraints(L, fix, (rr, cc, vv), grad, sub)
        b = np.r_[np.zeros(len(fix)), -res, res, clear - floor, hi, -lo, np.zeros(3 * N)]
        cones = [clarabel.ZeroConeT(len(fix)), clarabel.NonnegativeConeT(len(b) - len(fix))]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = 100
        sol = clarabel.DefaultSolver(sparse.triu(Pm).tocsc(), q, Am, b, cones, settings).solve()
        ok = str(sol.status) in ("Solved", "AlmostSolved")
        step = np.asarray(sol.x)[:L.n] if ok else None
        if step is not None and not np.isfinite(step).all():
            step = None
        if step is not None:
            zn = z + step
            new, rmax = merit(zn)
            cn = _clearance_and_gradient(checker, sub.poses(zn, L, flip), rho, gradient=False)
            if new < cur - 1e-9 and (cn >= 0.75 * floor).all():
                gain = cur - new
                z, cur = zn, new
                trust = min(trust * 1.5, 0.2 * scale)
                if gain < 1e-4 * cur and rmax < 1e-7 * scale:
                    break
                continue
        trust *= 0.5
        if trust < 1e-4 * scale:
            break
    _polish(z, L, fix, scale)
    return _sample(z, L, d, P[0], P[-1], robot)


class _SubPoints:
    """Where clearance is kept: the nodes and SUB points between them (piece `seg`, fraction
    `frac` of it, the next node `nxt`)."""

    def __init__(self, N: int):
        fr = np.arange(SUB) / SUB
        self.seg = np.r_[np.repeat(np.arange(N), len(fr)), N]
        self.frac = np.r_[np.tile(fr, N), 0.0]
        self.nxt = np.minimum(self.seg + 1, N)
        self.m = len(self.seg)

    def poses(self, zz: np.ndarray, L: _Stretch, flip: float) -> np.ndarray:
        """The poses at the sub points along the clothoids (Simpson's rule from each piece's start)."""
        nodes = np.arange(L.N + 1)
        xi, yi, pi_, ki = (L.ix(j, nodes) for j in range(4))
        seg, nxt = self.seg, self.nxt
        hh = zz[L.h]
        k0, k1, p0 = zz[ki[seg]], zz[ki[nxt]], zz[pi_[seg]]
        dk = (k1 - k0) / hh
        t = self.frac * hh

        def th(u):
            return p0 + k0 * u + 0.5 * dk * u * u
        X = zz[xi[seg]] + t / 6 * (np.cos(th(0 * t)) + 4 * np.cos(th(t / 2)) + np.cos(th(t)))
        Y = zz[yi[seg]] + t / 6 * (np.sin(th(0 * t)) + 4 * np.sin(th(t / 2)) + np.sin(th(t)))
        return np.c_[X, Y, th(t) - flip]


def _trust_box(z: np.ndarray, L: _Stretch, trust: float, rho: float, kmax: float, scale: float, length: float):
    """(lo, hi) of one step: the trust region (headings by the body's radius, curvatures within
    the steering bound), the piece length within 0.6-1.6 of even and 10% a step."""
    nodes = np.arange(L.N + 1)
    pi_, ki = L.ix(2, nodes), L.ix(3, nodes)
    h, N = z[L.h], L.N
    lo, hi = np.full(L.n, -trust), np.full(L.n, trust)
    lo[pi_], hi[pi_] = -trust / rho, trust / rho
    lo[ki] = np.maximum(-kmax * (1 - 1e-6) - z[ki], -4 * trust / scale ** 2)
    hi[ki] = np.minimum(kmax * (1 - 1e-6) - z[ki], 4 * trust / scale ** 2)
    lo[L.h], hi[L.h] = max(-0.1 * h, 0.6 * length / N - h), min(0.1 * h, 1.6 * length / N - h)
    return lo, hi


def _constraints(L: _Stretch, fix: np.ndarray, jac, grad: np.ndarray, sub: _SubPoints):
    """clarabel's A of one step, A x + s = b with s in the cones (zero: the fixed entries;
    nonnegative: A x <= b).  Rows: fixed; J dz - t <= -res; -J dz - t <= res (t >= |J dz + res|,
    `jac` J's rows, cols, values); clearance at the sub points, -(g . dq) <= c - floor; the trust
    box both ways; t >= 0.  Columns: the variables, then the 3N residual slacks."""
    from scipy import sparse
    N = L.N
    nodes = np.arange(N + 1)
    rr, cc, vv = jac
    R, Cc, V = [], [], []
    row = 0

    def block(r, c, v, rows):
        nonlocal row
        R.append(np.asarray(r) + row); Cc.append(np.asarray(c)); V.append(np.asarray(v, float))
        row += rows
    block(np.arange(len(fix)), fix, np.ones(len(fix)), len(fix))
    slack_cols = L.n + np.arange(3 * N)
    for sgn in (1.0, -1.0):
        block(np.r_[rr, np.arange(3 * N)], np.r_[cc, slack_cols], np.r_[sgn * vv, -np.ones(3 * N)], 3 * N)
    crow, ccol, cval = [], [], []
    for k in range(3):  # x, y, phi
        idx = L.ix(k, nodes)
        for wgt, at in ((1 - sub.frac, sub.seg), (sub.frac, sub.nxt)):
            crow.append(np.arange(sub.m)); ccol.append(idx[at]); cval.append(-grad[:, k] * wgt)
    block(np.concatenate(crow), np.concatenate(ccol), np.concatenate(cval), sub.m)
    block(np.arange(L.n), np.arange(L.n), np.ones(L.n), L.n)
    block(np.arange(L.n), np.arange(L.n), -np.ones(L.n), L.n)
    block(np.arange(3 * N), slack_cols, -np.ones(3 * N), 3 * N)
    return sparse.csc_matrix((np.concatenate(V), (np.concatenate(R), np.concatenate(Cc))),
                             shape=(row, L.n + 3 * N))


def _polish(z: np.ndarray, L: _Stretch, fix: np.ndarray, scale: float) -> None:
    """A last feasibility pass, in place: the kinematic residual to rounding (cost free), moving
    only the entries not fixed."""
    from scipy import sparse
    from scipy.sparse import linalg as splinalg
    free = np.setdiff1d(np.arange(L.n), fix)
    for _ in range(6):
        res, (rr, cc, vv) = _residuals(z, L)
        if np.abs(res).max() < 1e-11 * scale:
            break
        Jf = sparse.csc_matrix((vv, (rr, cc)), shape=(3 * L.N, L.n))[:, free]
        z[free] += splinalg.lsqr(Jf, -res, atol=1e-15, btol=1e-15)[0]


def _clearance_and_gradient(checker, Q: np.ndarray, rho: float, gradient: bool = True):
    """Clearance at poses Q and its finite-difference gradient in (x, y, phi)."""
    eps = 1e-5 * max(rho, 1e-9)
    base = checker.clearance(Q)
    if not gradient:
        return base
    G = np.empty((len(Q), 3))
    for j, e in enumerate((eps, eps, eps / rho)):
        Qp = Q.copy()
        Qp[:, j] += e
        G[:, j] = (checker.clearance(Qp) - base) / e
    return base, G


def _sample(z: np.ndarray, L: _Stretch, d: int, A: np.ndarray, B: np.ndarray, robot):
    """The curve of nodes z as exact clothoid samples: (s, poses, curvature), or None when it
    leaves the steering bound."""
    import pyclothoids
    N = L.N
    h = float(z[L.h])
    x, y, p, k = (z[L.ix(j, np.arange(N + 1))] for j in range(4))
    kmax = 1.0 / robot.turning_radius
    if np.abs(k).max() > kmax * (1 + 1e-9) or h <= 0:
        return None
    flip = math.pi if d < 0 else 0.0
    n = max(1, int(math.ceil(h / (robot.turning_radius / 50))))
    S, P, K = [np.array([0.0])], [np.asarray(A, float)[None]], [k[:1]]
    for i in range(N):
        c = pyclothoids.Clothoid.StandardParams(float(x[i]), float(y[i]), float(p[i]), float(k[i]),
                                                float((k[i + 1] - k[i]) / h), h)
        uu = np.linspace(0.0, h, n + 1)[1:]
        X, Y = c.SampleXY(n + 1)
        th = p[i] + k[i] * uu + 0.5 * (k[i + 1] - k[i]) / h * uu * uu - flip
        S.append(i * h + uu)
        P.append(np.c_[X[1:], Y[1:], th])
        K.append(k[i] + (k[i + 1] - k[i]) / h * uu)
    S, P, K = np.concatenate(S), np.vstack(P), np.concatenate(K)
    if np.hypot(P[-1, 0] - B[0], P[-1, 1] - B[1]) > 1e-6 * max(1.0, robot.turning_radius):
        return None
    P[-1] = B
    P[:, 2] = (P[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return S, P, K
