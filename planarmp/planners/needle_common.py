"""Shared needle helpers: certified arc checks and control reproduction."""
from __future__ import annotations

import numpy as np

from ..spaces.needle import Needle
from ..validity.batch import NumpyChecker


def arcs_valid(chk: NumpyChecker, S: np.ndarray, omega: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(E,) certified validity of the arcs from tip states S with turn rates omega for times T."""
    robot: Needle = chk.robot
    S, omega, T = np.atleast_2d(S), np.asarray(omega, float), np.asarray(T, float)
    M = robot.arc_sweep_bound(omega, T)
    ok = robot.tip_arc_in_bounds(S, omega, T, chk.scene.bounds)
    idx = np.flatnonzero(ok)
    ok[idx] = chk.certify(lambda e, t: robot.propagate(S[idx[e]], omega[idx[e]], t * T[idx[e]]), M[idx][:, None])
    return ok


def controls_reproduce(robot: Needle, Q, controls, durations, tol: float = 1e-6) -> bool:
    """Integrating controls[i] for durations[i] from Q[i] lands on Q[i+1]; every control allowed."""
    Q, U, D = np.asarray(Q, float), np.asarray(controls, float), np.asarray(durations, float)
    if U.shape != (len(Q) - 1, 2) or D.shape != (len(Q) - 1,) or np.any(D < 0):
        return False
    if np.any(np.abs(U[:, 0] - robot.speed) > 1e-9):
        return False
    if not np.all(np.min(np.abs(U[:, 1:2] - robot.turn_rates[None]), axis=1) < 1e-9):
        return False
    P = robot.propagate(Q[:-1], U[:, 1], D)
    err = np.abs(robot.difference(P, Q[1:]))
    return bool(np.all(err[:, :2] <= tol * max(1.0, robot.v * D.max(initial=1))) and np.all(err[:, 2] <= 1e-6))
