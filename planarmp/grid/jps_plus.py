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

The search is `jps`'s own, in the same order (the same pruning, forced neighbours, and pruning
of intermediate diagonal jump points): it expands the same jump points and returns the same
path and cost (tested), while a jump costs one table read instead of a scan.  `scanned` counts
those reads.  The price is the tables: 8 entries per cell (int16 up to 32,767 cells a side, else
int32: 105 MB at 2560^2) and one pass over the map per direction, reported as `prep_s`; it pays
when a static map is queried more than once (`JumpPointMap.prepare(blocked, jump_tables=True)`).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import GridError
from .jps import _directions, _free, _octile, _relax, _sift_down

#: table column of each direction (dr, dc)
DIRS = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


@njit(cache=True, inline="always")
def _dir_index(dr, dc):
    if dr == 0:
        return 0 if dc > 0 else 1
    if dc == 0:
        return 2 if dr > 0 else 3
    if dr > 0:
        return 4 if dc > 0 else 5
    return 6 if dc > 0 else 7


@njit(cache=True, inline="always")
def _bit(L, line, pos, plane):
    return (L[line, pos >> 6, plane] >> np.uint64(pos & 63)) & np.uint64(1) != 0


@njit(cache=True)
def _straight_tables(L, nlines, length, J, along_rows):
    """Straight jump distances along every line of L (`line_stops`: rows, or columns), both ways,
    into J[..., 0 / 1] (rows: +dc / -dc) or J[..., 2 / 3] (columns: +dr / -dr)."""
    fwd, back = (0, 1) if along_rows else (2, 3)
    for line in range(nlines):
        nxt = length  # +1: the nearest stop ahead; past the end, the padding (blocked)
        for pos in range(length - 1, -1, -1):
            if nxt < length and _bit(L, line, nxt, 0):
                v = nxt - pos
            else:
                v = -(nxt - pos - 1)
            if along_rows:
                J[line, pos, fwd] = v
            else:
                J[pos, line, fwd] = v
            if _bit(L, line, pos, 1):
                nxt = pos
        nxt = -1  # -1: the nearest stop behind; before the start, the edge
        for pos in range(length):
            if nxt >= 0 and _bit(L, line, nxt, 0):
                v = pos - nxt
            else:
                v = -(pos - nxt - 1)
            if along_rows:
                J[line, pos, back] = v
            else:
                J[pos, line, back] = v
            if _bit(L, line, pos, 2):
                nxt = pos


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


@njit(cache=True, inline="always")
def _straight(J, r, c, dr, dc, gr, gc, reads):
    """The jump from (r, c) along (dr, 0) or (0, dc) (its first cell free): the goal if within
    its reach, else its jump point, else (-1, -1)."""
    reads[0] += 1
    t = J[r, c, _dir_index(dr, dc)]
    dg = (gc - c) * dc if (dc != 0 and r == gr) else ((gr - r) * dr if (dr != 0 and c == gc) else 0)
    if dg > 0 and dg <= (t if t > 0 else -t):
        return gr, gc
    if t > 0:
        return r + t * dr, c + t * dc
    return -1, -1


@njit(cache=True, inline="always")
def _diagonal_run(J, rows, H, W, u, dr, dc, gr, gc, n, stamp, cur, closed, gcost, parent, heap_v, heap_f, heap_h,
                  reads):
    """`jps._diagonal_run` by table: from one diagonal jump point (or the cell where the
    diagonal crosses the goal's row or column) to the next, the same pushes in the same order."""
    d = _dir_index(dr, dc)
    sr = 2 if dr > 0 else 3
    sc = 0 if dc > 0 else 1
    r, c = u // W, u % W
    p, gp = u, gcost[u]
    while True:
        reads[0] += 1
        t = J[r, c, d]
        reach = t if t > 0 else -t
        a, b = (gr - r) * dr, (gc - c) * dc  # steps to the goal's row, column
        kg = min(a, b)
        if kg >= 1 and kg <= reach:
            k = kg
        elif t > 0:
            k = t
        else:
            return n
        r += k * dr
        c += k * dc
        x = r * W + c
        gx = gp + _octile(p // W, p % W, r, c)
        if r == gr and c == gc:
            return _relax(x, gx, p, n, stamp, cur, closed, gcost, parent, heap_v, heap_f, heap_h, W, gr, gc)
        y1r, y1c = _straight(J, r, c, 0, dc, gr, gc, reads) if J[r, c, sc] != 0 else (-1, -1)
        y2r, y2c = _straight(J, r, c, dr, 0, gr, gc, reads) if J[r, c, sr] != 0 else (-1, -1)
        if y1r < 0 and y2r < 0:
            continue
        if stamp[x] == cur and (closed[x] or gx >= gcost[x]):
            return n
        stamp[x] = cur
        closed[x] = False
        gcost[x] = gx
        parent[x] = p
        if y1r >= 0:
            n = _relax(y1r * W + y1c, gx + abs(y1c - c), x, n, stamp, cur, closed, gcost, parent, heap_v, heap_f,
                       heap_h, W, gr, gc)
        if y2r >= 0:
            n = _relax(y2r * W + y2c, gx + abs(y2r - r), x, n, stamp, cur, closed, gcost, parent, heap_v, heap_f,
                       heap_h, W, gr, gc)
        p, gp = x, gx


@njit(cache=True)
def jps_plus(J, rows, H, W, s, g, stamp, cur, gcost, parent, closed, heap_v, heap_f, heap_h, reads):
    """`jps.jps` with its jumps read from the tables J (`jump_tables`); rows: the rows'
    `line_stops` (forced-neighbour tests).  Returns (found, expansions)."""
    gr, gc = g // W, g % W
    stamp[s] = cur
    gcost[s] = 0.0
    parent[s] = -1
    closed[s] = False
    n = 1
    heap_v[0], heap_h[0] = s, _octile(s // W, s % W, gr, gc)
    heap_f[0] = heap_h[0]
    dirs = np.empty((8, 2), np.int64)
    exp = 0
    while n > 0:
        u, fu = heap_v[0], heap_f[0]
        n -= 1
        if n > 0:
            _sift_down(heap_v, heap_f, heap_h, 0, n, heap_v[n], heap_f[n], heap_h[n])
        ur, uc = u // W, u % W
        if closed[u] or fu > gcost[u] + _octile(ur, uc, gr, gc) + 1e-9:
            continue
        closed[u] = True
        exp += 1
        if u == g:
            return True, exp
        p = parent[u]
        k = _directions(rows, H, ur, uc, p // W if p >= 0 else -1, p % W if p >= 0 else -1, dirs)
        for i in range(k):
            dr, dc = dirs[i, 0], dirs[i, 1]
            if dr != 0 and dc != 0:
                n = _diagonal_run(J, rows, H, W, u, dr, dc, gr, gc, n, stamp, cur, closed, gcost, parent,
                                  heap_v, heap_f, heap_h, reads)
                continue
            if J[ur, uc, _dir_index(dr, dc)] == 0:  # the first cell is blocked
                continue
            jr, jc = _straight(J, ur, uc, dr, dc, gr, gc, reads)
            if jr >= 0:
                n = _relax(jr * W + jc, gcost[u] + abs(jr - ur) + abs(jc - uc), u, n, stamp, cur, closed, gcost,
                           parent, heap_v, heap_f, heap_h, W, gr, gc)
    return False, exp
