"""Informed sampling: uniform states of the set where a path shorter than the best one can pass.

The informed set of a start a, goal b and cost c is {x : d(a, x) + d(x, b) < c} in the robot's
metric (Gammell et al., Informed RRT*, 2014).  For planarmp's metrics (weighted L1 for the arm,
weighted L2 for the car, angles wrapped) every coordinate of such an x satisfies
w_j (gap(x_j, a_j) + gap(x_j, b_j)) < c, so x_j lies within (c / w_j + gap(a_j, b_j)) / 2 of the
midpoint of a_j and b_j (the midpoint of the shorter arc for an angle).  States are drawn
uniformly in that box (clipped to the space) and kept when they are in the set: uniform over the
set, joint wrap-around respected, and the acceptance rate does not collapse as c falls toward
d(a, b) the way uniform rejection over the whole space does.
"""
from __future__ import annotations

import numpy as np

from ..spaces.base import TWO_PI, Robot

#: a sampler gives up when fewer than this fraction of its box's draws are in the set
MIN_ACCEPTANCE = 1e-4


class Converged(Exception):
    """The informed set is too thin to sample: the best path is within rounding of d(a, b)."""


def informed_box(robot: Robot, a: np.ndarray, b: np.ndarray, cost: float, bounds,
                 weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) per coordinate of a box holding the informed set of (a, b, cost); an angle's
    interval may extend past +-pi (its draws are wrapped).  `weights`: w_j with
    d(x, y) >= w_j gap(x_j, y_j) for every coordinate (default: the metric's own weights)."""
    ang = np.asarray(robot.angular, bool)
    w = np.asarray(robot.metric_weights if weights is None else weights, float)
    a, b = np.asarray(a, float), np.asarray(b, float)
    step = robot.difference(a, b)  # b - a, angles the shorter way round
    gap, mid = np.abs(step), a + step / 2
    half = (cost / w + gap) / 2
    lo, hi = mid - half, mid + half
    full = ang & (half >= np.pi)
    lo[full], hi[full] = -np.pi, np.pi
    lin = np.flatnonzero(~ang)
    for k, j in enumerate(lin):  # the car's x and y: within the scene's bounds
        b0, b1 = bounds[k]
        lo[j], hi[j] = max(lo[j], b0), min(hi[j], b1)
    return lo, hi


def informed_sampler(robot: Robot, a: np.ndarray, b: np.ndarray, cost: float, bounds,
                     weights: np.ndarray | None = None, lower=None):
    """sample(rng, n): n states of the informed set of (a, b, cost), d(a, x) + d(x, b) < cost
    (the way the robot moves: a car-like car's curves run a -> x -> b), uniformly; raises
    `Converged` when the set is too thin to hit.  `weights`: as `informed_box` takes them;
    `lower(A, B)`: a cheap lower bound of d, tested before d (a car-like car's curves)."""
    lo, hi = informed_box(robot, a, b, cost, bounds, weights)
    ang = np.asarray(robot.angular, bool)
    a, b = np.asarray(a, float)[None], np.asarray(b, float)[None]

    def sample(rng: np.random.Generator, n: int) -> np.ndarray:
        out, got, tries = [], 0, 0
        while got < n:
            X = rng.uniform(lo, hi, (4 * n, len(lo)))
            X[:, ang] = (X[:, ang] + np.pi) % TWO_PI - np.pi
            tries += len(X)
            if lower is not None:
                X = X[lower(a, X) + lower(X, b) < cost]
            da = robot.distance(a, X)
            near = da + (0.0 if lower is None else lower(X, b)) < cost
            X, da = X[near], da[near]
            keep = X[da + robot.distance(X, b) < cost]
            out.append(keep)
            got += len(keep)
            if got < n and tries > n / MIN_ACCEPTANCE:
                raise Converged
        return np.vstack(out)[:n]
    return sample
