"""What every grid search shares: the open list's order and the octile distance (numba)."""
from __future__ import annotations

import numpy as np

from ..jit.compiled import njit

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


#: A search's record of a cell: its cost, its parent (the previous cell, or jump point, -1 at
#: the start) and its stamp (the search's number `cur` while open, -cur once closed; anything else:
#: not reached by this search).  One 16-byte record per cell, not four arrays: one cache line
#: per cell reached instead of four.  Jump point search gains most (a jump lands far from the
#: last cell touched; 2560^2, density 0.1: ~30%), A* 2-20%.
CELL = np.dtype([("g", np.float64), ("parent", np.int32), ("stamp", np.int32)])


#: An open-list slot: its cell's keys (f, h) and the cell, side by side (one cache line per
#: slot when sifting; 10-15% of an A* search at 2560^2 against three arrays).
OPEN = np.dtype([("f", np.float64), ("h", np.float64), ("v", np.int64)])


def cell_records(n: int) -> np.ndarray:
    """Records for an n-cell grid, none reached (stamps 0; searches number themselves from 1)."""
    if n >= 2**31:
        raise ValueError(f"grid searches index cells with 32 bits; {n} cells are too many")
    return np.zeros(n, CELL)
