"""Compiled (numba) batch kernels: the per-state kernels of `kernels.py` over many states.

They compute exactly what geometry.py's numpy kernels compute (tests compare the two); one
implementation of the geometry serves the batch checker (hand-written planners) and the
single-state checker (OMPL's callbacks), so both sides of a comparison check alike.
"""
from __future__ import annotations

import numpy as np

from ..jit.compiled import njit
from .kernels import (
    arm_clearance,
    arm_motion,
    arm_valid,
    curve_motion,
    needle_arc,
    poly_clearance,
    poly_motion,
    poly_valid,
)


@njit(cache=True)
def arm_clearance_parts(Q, base, L, sc, bounds, G, K, lo, hi, out):
    """Per-link clearance (m, n) of the arm states Q (see `kernels.arm_clearance`)."""
    m, n = Q.shape
    P = np.empty((n + 1, 2))
    cnt = np.zeros(2, np.int64)
    for s in range(m):
        arm_clearance(Q[s], np.inf, base, L, sc, bounds, G, K, lo, hi, P, out[s], cnt)


@njit(cache=True)
def poly_clearances(Q, local, walls, bounds, G, K, lo, hi, out):
    """Clearance (m,) of the rigid polygon body `local` at the poses Q (see `kernels.poly_clearance`)."""
    P = np.empty_like(local)
    cnt = np.zeros(2, np.int64)
    for s in range(Q.shape[0]):
        out[s] = poly_clearance(Q[s], np.inf, local, walls, bounds, G, K, lo, hi, P, cnt)


@njit(cache=True)
def arm_motions(A, B, base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, max_evals, out, cnt):
    """Certified motions A[e] -> B[e] of the arm (see `kernels.arm_motion`) into out (E,)."""
    n = A.shape[1]
    P = np.empty((n + 1, 2)); parts = np.empty(n); W = np.empty((3, n)); stack = np.empty((4096, 2))
    for e in range(A.shape[0]):
        out[e] = arm_motion(A[e], B[e], base, L, sc, bounds, G, K, lo, hi, lever_parts, eps, max_evals, P, parts, W,
                            stack, cnt)


@njit(cache=True)
def poly_motions(A, B, rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, out, cnt):
    """Certified SE(2) motions A[e] -> B[e] of a rigid polygon (see `kernels.poly_motion`)."""
    P = np.empty_like(local); stack = np.empty((4096, 2))
    for e in range(A.shape[0]):
        out[e] = poly_motion(A[e], B[e], rho, local, walls, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt)


@njit(cache=True)
def needle_arcs(S, omega, T, v, rho, local, bounds, G, K, lo, hi, eps, max_evals, out, cnt):
    """Certified needle arcs from S[e] at turn rate omega[e] for time T[e] (see `kernels.needle_arc`)."""
    P = np.empty_like(local); stack = np.empty((4096, 2))
    for e in range(S.shape[0]):
        out[e] = needle_arc(S[e], omega[e], T[e], -1.0, -1.0, v, rho, local, bounds, G, K, lo, hi, eps, max_evals, P,
                            stack, cnt)


@njit(cache=True)
def arm_valid_mask(Q, base, L, sc, bounds, G, K, lo, hi, out):
    """Validity (m,) of the arm states Q (see `kernels.arm_valid`)."""
    P = np.empty((Q.shape[1] + 1, 2))
    cnt = np.zeros(2, np.int64)
    for s in range(Q.shape[0]):
        out[s] = arm_valid(Q[s], base, L, sc, bounds, G, K, lo, hi, P, cnt)


@njit(cache=True)
def poly_valid_mask(Q, local, walls, bounds, G, K, lo, hi, out):
    """Validity (m,) of the rigid polygon body at the poses Q (see `kernels.poly_valid`)."""
    P = np.empty_like(local)
    cnt = np.zeros(2, np.int64)
    for s in range(Q.shape[0]):
        out[s] = poly_valid(Q[s], local, walls, bounds, G, K, lo, hi, P, cnt)


@njit(cache=True)
def curve_motions(A, B, ckind, R, rho, local, bounds, G, K, lo, hi, eps, max_evals, out, cnt):
    """Certified car-like motions along the shortest curves A[e] -> B[e] (see `kernels.curve_motion`)."""
    P = np.empty_like(local); stack = np.empty((4096, 2))
    for e in range(A.shape[0]):
        out[e] = curve_motion(ckind, A[e], B[e], R, rho, local, bounds, G, K, lo, hi, eps, max_evals, P, stack, cnt)
