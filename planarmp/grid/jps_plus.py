"""JPS+ (Harabor and Grastien, ICAPS 2014): Jump Point Search whose jumps are read from tables
computed once per map instead of scanned cell by cell at every query.

For every cell and each of the 8 directions, `jump_tables` stores how far the jump that `jps`
would scan from there goes: straight, the distance to the first jump point (a cell with a
forced neighbour) or, negated, the number of free cells before a wall; diagonally, the number of
diagonal steps to the first cell whose straight jumps find a jump point or, negated, the number
of legal diagonal steps (both orthogonal neighbours free, planarmp's no-corner-cutting rule).
The goal is the one thing the tables cannot know: a jump toward it checks whether the goal lies
within its reach (straight), or stops where the diagonal crosses the goal's row or column
(diagonal), exactly where `jps`'s scans would notice it.

This module builds the tables; the search is `jps`'s own (`jps.jps_plus`, `jps.jps`'s loop with
table jumps), in the same order (the same pruning, forced neighbours, and pruning of
intermediate diagonal jump points): it expands the same jump points and returns the same path
and cost (tested), while a jump costs one table read instead of a scan.  `scanned` counts
those reads.  The price is the tables: 8 entries per cell (int16 up to 32,767 cells a side, else
int32: 105 MB at 2560^2) and one pass over the map per direction, reported as `prep_s`; it pays
when a static map is queried more than once (`JumpPointMap.prepare(blocked, jump_tables=True)`).
"""
from __future__ import annotations

import numpy as np

from ..errors import GridError
from ..jit.compiled import njit
from .jps import DIRS, _free  # noqa: F401  (DIRS: the tables' column order)


@njit(cache=True, inline="always")
def _bit(L, line, pos, plane):
    return (L[line, pos >> 6, plane] >> np.uint64(pos & 63)) & np.uint64(1) != 0


@njit(cache=True, inline="always")
def _line_jumps(L, line, length, d, plane, J, along_rows, col):
    """One line's straight jump distances along d (+1 / -1; `plane`: its stop bits) into
    J[..., col]: swept against d, so that the nearest stop ahead of each cell is known."""
    nxt = length if d > 0 else -1  # past the end, the padding (blocked); before the start, the edge
    for t in range(length):
        pos = length - 1 - t if d > 0 else t
        ahead = (nxt - pos) * d
        v = ahead if 0 <= nxt < length and _bit(L, line, nxt, 0) else -(ahead - 1)
        if along_rows:
            J[line, pos, col] = v
        else:
            J[pos, line, col] = v
        if _bit(L, line, pos, plane):
            nxt = pos


@njit(cache=True)
def _straight_tables(L, nlines, length, J, along_rows):
    """Straight jump distances along every line of L (`line_stops`: rows, or columns), both ways,
    into J[..., 0 / 1] (rows: +dc / -dc) or J[..., 2 / 3] (columns: +dr / -dr)."""
    fwd, back = (0, 1) if along_rows else (2, 3)
    for line in range(nlines):
        _line_jumps(L, line, length, 1, 1, J, along_rows, fwd)
        _line_jumps(L, line, length, -1, 2, J, along_rows, back)


@njit(cache=True)
def _diagonal_tables(rows, H, W, J):
    """Diagonal jump distances into J[..., 4:8], each direction swept from the cells it moves
    toward, so that a cell's successor is done first."""
    for d in range(4, 8):
        dr = 1 if d < 6 else -1
        dc = 1 if d % 2 == 0 else -1
        r0, r1, rs = (H - 1, -1, -1) if dr > 0 else (0, H, 1)
        c0, c1, cs = (W - 1, -1, -1) if dc > 0 else (0, W, 1)
        sr = 2 if dr > 0 else 3  # the straight jumps from a cell reached moving (dr, dc)
        sc = 0 if dc > 0 else 1
        for r in range(r0, r1, rs):
            for c in range(c0, c1, cs):
                if not (_free(rows, H, r + dr, c + dc) and _free(rows, H, r + dr, c) and _free(rows, H, r, c + dc)):
                    J[r, c, d] = 0
                    continue
                x, y = r + dr, c + dc
                if J[x, y, sr] > 0 or J[x, y, sc] > 0:
                    J[r, c, d] = 1
                else:
                    nx = J[x, y, d]
                    J[r, c, d] = nx + 1 if nx > 0 else nx - 1


#: the largest jump tables built [bytes]; beyond it jps+ refuses (jps needs none)
MAX_TABLE_BYTES = 2**30


def table_bytes(H: int, W: int) -> int:
    return H * W * 8 * (2 if max(H, W) < 32767 else 4)


def jump_tables(rows: np.ndarray, cols: np.ndarray, H: int, W: int) -> np.ndarray:
    """(H, W, 8) jump distances per cell and direction (`DIRS` order) from the rows' and columns'
    `line_stops`."""
    if table_bytes(H, W) > MAX_TABLE_BYTES:
        raise GridError(f"jps+ jump tables for a {H}x{W} grid would take {table_bytes(H, W) / 2**30:.1f} GiB "
                        f"(at most {MAX_TABLE_BYTES / 2**30:g} GiB): use jps, which needs none")
    J = np.empty((H, W, 8), np.int16 if max(H, W) < 32767 else np.int32)
    _straight_tables(rows, H, W, J, True)
    _straight_tables(cols, W, H, J, False)
    _diagonal_tables(rows, H, W, J)
    return J
