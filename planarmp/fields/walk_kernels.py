"""The potential field planner's certified step and random walk, compiled (numba): every
descent step and every step of Barraquand and Latombe's escape walk from a local minimum (one
Gaussian step at a time) is kept only when its motion is certified.  The walk's steps are
drawn by the planner's Generator before the call, so a seed gives the walk the Python loop
gave."""
from __future__ import annotations

import numpy as np

from ..jit.compiled import njit, on_warm_up
from ..spaces.base import TWO_PI
from ..validity.kernels import poly_clearance, poly_motion


@njit(cache=True)
def step_ok(a, b, rho, local, walls, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Certified straight motion a -> b of the car: free when a's clearance exceeds the body's
    sweep (|dxy| + rho |dtheta|, heading the short way) by eps, else the full cover decides."""
    c = poly_clearance(a, np.inf, local, walls, bounds, V, K, lo, hi, P, cnt)
    dth = abs((b[2] - a[2] + np.pi) % TWO_PI - np.pi)
    if c - eps > np.hypot(b[0] - a[0], b[1] - a[1]) + rho * dth:
        return True
    return c > eps and poly_motion(a, b, rho, local, walls, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt)


@njit(cache=True)
def walk(q0, steps, out, rho, local, walls, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt):
    """Walk from q0 by the rows of `steps` (dx, dy, dtheta; heading wrapped to [-pi, pi)), each
    step kept when `step_ok`.  Writes the kept states to out[:k] and returns k (the walk ends at
    out[k - 1], or at q0 when k = 0)."""
    q = q0.copy()
    nq = np.empty(3)
    k = 0
    for i in range(steps.shape[0]):
        nq[0] = q[0] + steps[i, 0]
        nq[1] = q[1] + steps[i, 1]
        nq[2] = (q[2] + steps[i, 2] + np.pi) % TWO_PI - np.pi
        if step_ok(q, nq, rho, local, walls, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt):
            for j in range(3):  # loops: array assignments compile numba's shape checks (seconds)
                q[j] = nq[j]
                out[k, j] = nq[j]
            k += 1
    return k


@on_warm_up("walk")
def _warm_up(kind: str) -> None:
    from ..scenario.scene import Scene
    from ..spaces import Car
    from ..validity.state import StateChecker
    chk = StateChecker(Car(1.0, 0.5), Scene.build(((0, 10), (0, 10)), [[(4, 4), (6, 4), (5, 6)]]))
    steps = np.random.default_rng(0).normal(0.0, 0.3, (8, 3))
    args = chk.polygon_kernel_args()
    walk(np.array([2.0, 2.0, 0.0]), steps, np.empty((8, 3)), *args)
    step_ok(np.array([2.0, 2.0, 0.0]), np.array([2.1, 2.0, 0.05]), *args)  # the planner also calls it alone
