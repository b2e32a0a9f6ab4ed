"""Compiled nearest-neighbour scan under a robot's metric (for trees that grow one node at a time)."""
from __future__ import annotations

import numpy as np

from ..jit.compiled import njit, on_warm_up


@njit(cache=True)
def nearest(T, n, q, angular, weight, p):
    """Index of the row of T[:n] nearest to q: weighted L1 (p=1) or L2 (p=2), angles wrapped."""
    best, bi = np.inf, 0
    two_pi = 2.0 * np.pi
    for i in range(n):
        acc = 0.0
        for j in range(q.shape[0]):
            d = q[j] - T[i, j]
            if angular[j]:  # both in [-pi, pi): one correction suffices
                if d >= np.pi:
                    d -= two_pi
                elif d < -np.pi:
                    d += two_pi
            d = abs(d) * weight[j]
            acc += d if p == 1 else d * d
            if acc >= best:
                break
        if acc < best:
            best, bi = acc, i
    return bi


@on_warm_up("metric")
def _warm_up(kind: str) -> None:
    nearest(np.zeros((2, 3)), 2, np.ones(3), np.array([False, False, True]), np.ones(3), 2)
