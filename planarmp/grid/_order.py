"""What every grid search shares: the open list's order and the octile distance (numba)."""
from __future__ import annotations

from numba import njit

SQRT2 = 1.4142135623730951


@njit(cache=True, inline="always")
def before(fa, ha, a, fb, hb, b):
    """Heap order: (f, h, cell index) lexicographic.  Scalars only, so inlining costs nothing."""
    return fa < fb or (fa == fb and (ha < hb or (ha == hb and a < b)))


@njit(cache=True, inline="always")
def octile(dr, dc):
    """8-connected distance of an (|dr|, |dc|) offset: diagonal moves sqrt 2, straight 1."""
    lo, hi = (dr, dc) if dr < dc else (dc, dr)
    return hi + (SQRT2 - 1.0) * lo
