"""Jump Point Search (Harabor and Grastien, AAAI 2011) for planarmp's 8-connected grids, where a
diagonal move needs both orthogonal neighbours free (no corner cutting).

A* over jump points: from a node, each direction left after pruning is scanned cell by cell
("jumping") until a cell that an optimal path must turn at (a jump point), the goal, or a wall;
only jump points enter the open list.  The rules for this move model:

* a diagonal move was legal, so both cells beside it were free: nothing behind a diagonal move
  can be reached better through its end, and it has no forced neighbours.  From a node reached
  diagonally (dr, dc) the search continues along dr, along dc and diagonally.
* a straight move (dc along a row, say) has a forced neighbour beside it, (r +- 1, c), where the
  cell behind that one, (r +- 1, c - dc), is blocked: the only way there as cheap is through
  (r, c).  Such a node is a jump point; from it the search continues straight, to the side
  (r +- 1, c), and diagonally (dr = +-1, dc) when that move is legal.
* a diagonal scan stops at a cell from which one of its two straight scans finds a jump point.

The classic rules (corner cutting allowed) instead put the forced neighbour diagonally ahead,
(r +- 1, c + dc), when (r +- 1, c) is blocked: that move cuts the blocked cell's corner and is
illegal here (tests show both).  Costs are 1 and sqrt 2 as in the other searches, the heuristic
is the octile distance, ties as in every grid search (`_order.before`).  `expansions` counts jump points expanded,
`scanned` every cell a jump visited.

Speed: straight scans go 64 cells per word over bit sets of the rows and columns whose stop
cells (blocked, or beside a forced neighbour) are precomputed in one pass over the words, per
search or once per map (`JumpPointMap`; the columns' bits by 64 x 64 bit-block transposes of
the rows'), each word's free and stop bits side by side; diagonal runs expand their
intermediate jump points on the spot instead of through the open list (Harabor and Grastien,
ICAPS 2014); the scans and runs are inlined into the search, since numba passes each array
argument of a call with a reference count (~0.1 us for a scan's, as much as a short scan); a
cell's cost, parent and stamp share one record and an open-list slot is one record
(`_order.CELL`, `_order.OPEN`), since a jump lands far from the last cell touched.

`jps_plus` is the same search with every jump read from JPS+ tables instead of scanned
(`jps_plus.py` builds the tables and says what they hold).
"""
from __future__ import annotations

import numpy as np

from ..jit.compiled import njit
from ._order import before as _before
from ._order import octile


@njit(cache=True, inline="always")
def _free(R, H, r, c):
    """Is cell (r, c) inside and free?  R: the rows' `line_stops`; bits past a row's end are
    blocked (padding), so only c < 0 needs a test."""
    return 0 <= r < H and c >= 0 and (R[r, c >> 6, 0] >> np.uint64(c & 63)) & np.uint64(1) != 0


@njit(cache=True, inline="always")
def _octile(r, c, gr, gc):
    return octile(abs(r - gr), abs(c - gc))


# ---- bit-parallel straight scans: 64 cells per step ------------------------------------------------
# A line (a row, or a column of the transposed grid) is a bit set of its free cells; a scan along
# it looks for its first stop ahead: a blocked cell, or a cell with a forced neighbour (a free
# cell on a neighbouring line whose predecessor on that line, behind the scan, is blocked).
@njit(cache=True, inline="always")
def _lsb(x):
    """Index of the lowest set bit of a nonzero uint64."""
    n = 0
    for sh in (32, 16, 8, 4, 2, 1):
        m = (np.uint64(1) << np.uint64(sh)) - np.uint64(1)
        if x & m == 0:
            x >>= np.uint64(sh)
            n += sh
    return n


@njit(cache=True, inline="always")
def _msb(x):
    """Index of the highest set bit of a nonzero uint64."""
    n = 0
    for sh in (32, 16, 8, 4, 2, 1):
        if x >> np.uint64(sh) != 0:
            x >>= np.uint64(sh)
            n += sh
    return n


@njit(cache=True, inline="always")
def _word(bits, line, k, nlines):
    if line < 0 or line >= nlines or k < 0 or k >= bits.shape[1]:
        return np.uint64(0)
    return bits[line, k]


@njit(cache=True, inline="always")
def _scan_line(L, line, pos, d, goal_pos):
    """First stop after `pos` along `line` in direction d (+1 / -1): (position, is a jump point)
    -- the goal (goal_pos >= 0 when the goal is on this line) or a forced cell -- or
    (blocked position, False).  L: the lines' bits (`line_stops`)."""
    one = np.uint64(1)
    plane = 1 if d > 0 else 2
    nw = L.shape[1]
    k = (pos + d) >> 6
    while 0 <= k < nw:
        stop = L[line, k, plane]
        base = k << 6
        if d > 0:
            lo = pos + 1 - base  # keep bits >= lo
            if lo > 0:
                stop &= ~((one << np.uint64(lo)) - one)
        else:
            hi = pos - 1 - base  # keep bits <= hi
            if hi < 63:
                stop &= (one << np.uint64(hi + 1)) - one
        if stop != 0:
            q = base + (_lsb(stop) if d > 0 else _msb(stop))
            if goal_pos >= 0 and (goal_pos - pos) * d > 0 and (q - goal_pos) * d >= 0:
                if (L[line, goal_pos >> 6, 0] >> np.uint64(goal_pos & 63)) & one != 0:
                    return goal_pos, True
            if (L[line, k, 0] >> np.uint64(q - base)) & one == 0:
                return q, False
            return q, True
        k += d
    # off the line's start with no stop: every cell ahead was free
    if goal_pos >= 0 and (goal_pos - pos) * d > 0:
        return goal_pos, True
    return -1, False


@njit(cache=True)
def _line_stops(bits, out):
    """out[:, :, 0] = bits; [:, :, 1] / [:, :, 2]: where a scan along +1 / -1 stops: a blocked cell, or a
    free cell beside which a neighbouring line's cell is free but its predecessor behind the
    scan is blocked (a forced neighbour).  One pass over the words, once per search."""
    one = np.uint64(1)
    nlines, nw = bits.shape
    for line in range(nlines):
        for k in range(nw):
            F = bits[line, k]
            U = _word(bits, line - 1, k, nlines)
            D = _word(bits, line + 1, k, nlines)
            Up = (U << one) | (_word(bits, line - 1, k - 1, nlines) >> np.uint64(63))
            Dp = (D << one) | (_word(bits, line + 1, k - 1, nlines) >> np.uint64(63))
            Um = (U >> one) | (_word(bits, line - 1, k + 1, nlines) << np.uint64(63))
            Dm = (D >> one) | (_word(bits, line + 1, k + 1, nlines) << np.uint64(63))
            out[line, k, 0] = F
            out[line, k, 1] = ~F | (U & ~Up) | (D & ~Dp)
            out[line, k, 2] = ~F | (U & ~Um) | (D & ~Dm)


def line_stops(bits: np.ndarray) -> np.ndarray:
    """(lines, words, 3): per word of a line, its free bits and its stop bits along +1 and -1,
    side by side so that a scan reads one cache line for all three."""
    out = np.empty(bits.shape + (3,), np.uint64)
    _line_stops(bits, out)
    return out


@njit(cache=True, inline="always")
def _straight_bits(rows, cols, H, W, r, c, dr, dc, gr, gc, scanned):
    """Scan from (r, c) along (0, dc) or (dr, 0), 64 cells per word; returns (row, col) of the
    jump point or goal found, or (-1, -1) at a wall."""
    if dc != 0:
        q, jump = _scan_line(rows, r, c, dc, gc if r == gr else -1)
        if q < 0:
            return -1, -1
        scanned[0] += abs(q - c)
        return (r, q) if jump else (-1, -1)
    q, jump = _scan_line(cols, c, r, dr, gr if c == gc else -1)
    if q < 0:
        return -1, -1
    scanned[0] += abs(q - r)
    return (q, c) if jump else (-1, -1)


@njit(cache=True)
def _directions(rows, H, r, c, pr, pc, out):
    """Directions to scan from (r, c) reached from its parent (pr, pc) (pr < 0: the start);
    fills out (8, 2), returns their number."""
    n = 0
    if pr < 0:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr != 0 or dc != 0:
                    out[n, 0], out[n, 1] = dr, dc
                    n += 1
        return n
    dr = (r > pr) - (r < pr)
    dc = (c > pc) - (c < pc)
    if dr != 0 and dc != 0:
        out[0, 0], out[0, 1] = dr, 0
        out[1, 0], out[1, 1] = 0, dc
        out[2, 0], out[2, 1] = dr, dc
        return 3
    out[0, 0], out[0, 1] = dr, dc
    n = 1
    if dc != 0:
        for side in (-1, 1):
            if _free(rows, H, r + side, c) and not _free(rows, H, r + side, c - dc):
                out[n, 0], out[n, 1] = side, 0
                out[n + 1, 0], out[n + 1, 1] = side, dc
                n += 2
    else:
        for side in (-1, 1):
            if _free(rows, H, r, c + side) and not _free(rows, H, r - dr, c + side):
                out[n, 0], out[n, 1] = 0, side
                out[n + 1, 0], out[n + 1, 1] = dr, side
                n += 2
    return n


@njit(cache=True, inline="always")
def _known(S, v, cur, g):
    """Is cell v closed, or open at a cost <= g, in search cur?"""
    st = S[v].stamp
    return st == -cur or (st == cur and g >= S[v].g)


@njit(cache=True, inline="always")
def _record(S, v, cur, g, p):
    """Record cell v as open in search cur, at cost g from p."""
    S[v].g = g
    S[v].parent = p
    S[v].stamp = cur


@njit(cache=True, inline="always")
def _put(Hp, i, v, f, h):
    """Heap slot i := cell v with keys (f, h)."""
    Hp[i].v = v
    Hp[i].f = f
    Hp[i].h = h


@njit(cache=True, inline="always")
def _sift_down(Hp, i, n, x, fx, hx):
    """Place the entry (x, fx, hx) at slot i of the n-entry heap, moving it down into order."""
    while True:
        ch = 2 * i + 1
        if ch >= n:
            break
        if ch + 1 < n and _before(Hp[ch + 1].f, Hp[ch + 1].h, Hp[ch + 1].v, Hp[ch].f, Hp[ch].h, Hp[ch].v):
            ch += 1
        if _before(Hp[ch].f, Hp[ch].h, Hp[ch].v, fx, hx, x):
            Hp[i] = Hp[ch]
            i = ch
        else:
            break
    _put(Hp, i, x, fx, hx)


@njit(cache=True)
def _compact(Hp, n, S, cur, W, gr, gc):
    """Drop stale heap entries (closed cells, superseded costs), then rebuild the heap order;
    returns the new size (at most one entry per open cell, so it fits)."""
    m = 0
    for i in range(n):
        v = Hp[i].v
        if S[v].stamp != -cur and Hp[i].f <= S[v].g + _octile(v // W, v % W, gr, gc) + 1e-9:
            Hp[m] = Hp[i]
            m += 1
    for start in range(m // 2 - 1, -1, -1):
        _sift_down(Hp, start, m, Hp[start].v, Hp[start].f, Hp[start].h)
    return m


@njit(cache=True, inline="always")
def _relax(v, ng, p, n, S, cur, Hp, W, gr, gc):
    """Reach cell v at cost ng from jump point p: record it and push it unless it is known
    as cheaply; returns the heap's new size."""
    if _known(S, v, cur, ng):
        return n
    _record(S, v, cur, ng, p)
    hv = _octile(v // W, v % W, gr, gc)
    fv = ng + hv
    if n >= Hp.shape[0]:  # full of stale entries: keep each open cell's current one, re-heapify
        n = _compact(Hp, n, S, cur, W, gr, gc)
    i = n
    n += 1
    while i > 0:  # push: sift up
        q = (i - 1) >> 1
        if _before(fv, hv, v, Hp[q].f, Hp[q].h, Hp[q].v):
            Hp[i] = Hp[q]
            i = q
        else:
            break
    _put(Hp, i, v, fv, hv)
    return n


@njit(cache=True, inline="always")
def _open_start(s, g, W, S, cur, Hp):
    """Start a search at cell s toward g: s's record, and a heap holding s alone (its size)."""
    _record(S, s, cur, 0.0, -1)
    hs = _octile(s // W, s % W, g // W, g % W)
    _put(Hp, 0, s, hs, hs)
    return 1


@njit(cache=True, inline="always")
def _pop(n, S, cur, Hp, W, gr, gc):
    """Pop the heap's first entry: (its cell, or -1 when stale; the heap's new size)."""
    u, fu = Hp[0].v, Hp[0].f
    n -= 1
    if n > 0:  # last entry to the root, sift down
        _sift_down(Hp, 0, n, Hp[n].v, Hp[n].f, Hp[n].h)
    if S[u].stamp == -cur or fu > S[u].g + _octile(u // W, u % W, gr, gc) + 1e-9:
        return -1, n
    return u, n


@njit(cache=True, inline="always")
def _diagonal_jump_point(x, gx, p, r, c, y1r, y1c, y2r, y2c, n, S, cur, Hp, W, gr, gc):
    """Expand diagonal jump point x = (r, c), reached at cost gx from p, on the spot: record it
    and push what its straight jumps found (y1, y2; row -1: nothing).  Returns the heap's new
    size, or -1 when x is known as cheaply (its own expansion covers what lies beyond it)."""
    if _known(S, x, cur, gx):
        return -1
    _record(S, x, cur, gx, p)  # open, though not in the open list: open to a cheaper path later
    if y1r >= 0:
        n = _relax(y1r * W + y1c, gx + abs(y1c - c), x, n, S, cur, Hp, W, gr, gc)
    if y2r >= 0:
        n = _relax(y2r * W + y2c, gx + abs(y2r - r), x, n, S, cur, Hp, W, gr, gc)
    return n


@njit(cache=True, inline="always")
def _diagonal_run(rows, cols, H, W, u, dr, dc, gr, gc, n, S, cur, Hp, scanned):
    """Scan diagonally from jump point u.  Each diagonal jump point x met (a cell whose straight
    scans find jump points) is expanded on the spot instead of entering the open list (pruning
    intermediate jump points, Harabor and Grastien 2014): x is recorded with its cost and
    parent, the jump points its straight scans found are pushed with x as their parent, and the
    scan goes on diagonally, as x's own expansion would.  If x is later reached more cheaply it
    enters the open list then and is expanded again.  Returns the heap's new size."""
    r, c = u // W, u % W
    p, gp = u, S[u].g
    while True:
        if not (_free(rows, H, r + dr, c + dc) and _free(rows, H, r + dr, c) and _free(rows, H, r, c + dc)):
            return n
        r += dr
        c += dc
        scanned[0] += 1
        x = r * W + c
        gx = gp + _octile(p // W, p % W, r, c)
        if r == gr and c == gc:
            return _relax(x, gx, p, n, S, cur, Hp, W, gr, gc)
        y1r, y1c = _straight_bits(rows, cols, H, W, r, c, 0, dc, gr, gc, scanned) if _free(rows, H, r, c + dc) \
            else (-1, -1)
        y2r, y2c = _straight_bits(rows, cols, H, W, r, c, dr, 0, gr, gc, scanned) if _free(rows, H, r + dr, c) \
            else (-1, -1)
        if y1r < 0 and y2r < 0:
            continue
        m = _diagonal_jump_point(x, gx, p, r, c, y1r, y1c, y2r, y2c, n, S, cur, Hp, W, gr, gc)
        if m < 0:
            return n  # x is known as cheaply: its own expansion covers what lies beyond it
        n = m
        p, gp = x, gx


#: the JPS+ tables' column of each direction (dr, dc)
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
def _table_straight(J, r, c, dr, dc, gr, gc, reads):
    """JPS+: the jump from (r, c) along (dr, 0) or (0, dc) (its first cell free), read from the
    tables J: the goal if within its reach, else its jump point, else (-1, -1)."""
    reads[0] += 1
    t = J[r, c, _dir_index(dr, dc)]
    dg = (gc - c) * dc if (dc != 0 and r == gr) else ((gr - r) * dr if (dr != 0 and c == gc) else 0)
    if dg > 0 and dg <= (t if t > 0 else -t):
        return gr, gc
    if t > 0:
        return r + t * dr, c + t * dc
    return -1, -1


@njit(cache=True, inline="always")
def _table_diagonal_run(J, rows, H, W, u, dr, dc, gr, gc, n, S, cur, Hp, reads):
    """JPS+: `_diagonal_run` by table, from one diagonal jump point (or the cell where the
    diagonal crosses the goal's row or column) to the next: the same pushes in the same order."""
    d = _dir_index(dr, dc)
    sr = 2 if dr > 0 else 3
    sc = 0 if dc > 0 else 1
    r, c = u // W, u % W
    p, gp = u, S[u].g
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
            return _relax(x, gx, p, n, S, cur, Hp, W, gr, gc)
        y1r, y1c = _table_straight(J, r, c, 0, dc, gr, gc, reads) if J[r, c, sc] != 0 else (-1, -1)
        y2r, y2c = _table_straight(J, r, c, dr, 0, gr, gc, reads) if J[r, c, sr] != 0 else (-1, -1)
        if y1r < 0 and y2r < 0:
            continue
        m = _diagonal_jump_point(x, gx, p, r, c, y1r, y1c, y2r, y2c, n, S, cur, Hp, W, gr, gc)
        if m < 0:
            return n
        n = m
        p, gp = x, gx


@njit(cache=True)
def jps(rows, cols, H, W, s, g, S, cur, Hp, scanned):
    """A* over jump points from cell s to g of the H x W grid whose rows' and columns' bits are
    `rows` and `cols` (`line_stops`).  Returns
    (found, expansions); S: the cells' records (`_order.CELL`), valid where stamp is +-cur.
    The heap is lazy (a cell may be in it more than once; stale entries are skipped).
    `jps_plus` is this loop with table jumps."""
    gr, gc = g // W, g % W
    n = _open_start(s, g, W, S, cur, Hp)
    dirs = np.empty((8, 2), np.int64)
    exp = 0
    while n > 0:
        u, n = _pop(n, S, cur, Hp, W, gr, gc)
        if u < 0:
            continue  # stale
        ur, uc = u // W, u % W
        S[u].stamp = -cur
        exp += 1
        if u == g:
            return True, exp
        p = S[u].parent
        k = _directions(rows, H, ur, uc, p // W if p >= 0 else -1, p % W if p >= 0 else -1, dirs)
        for d in range(k):
            dr, dc = dirs[d, 0], dirs[d, 1]
            if dr != 0 and dc != 0:
                n = _diagonal_run(rows, cols, H, W, u, dr, dc, gr, gc, n, S, cur, Hp, scanned)
                continue
            if not _free(rows, H, ur + dr, uc + dc):
                continue
            jr, jc = _straight_bits(rows, cols, H, W, ur, uc, dr, dc, gr, gc, scanned)
            if jr >= 0:
                n = _relax(jr * W + jc, S[u].g + abs(jr - ur) + abs(jc - uc), u, n, S, cur, Hp, W, gr, gc)
    return False, exp


@njit(cache=True)
def jps_plus(J, rows, H, W, s, g, S, cur, Hp, reads):
    """JPS+: `jps` with its jumps read from the tables J (`jps_plus.jump_tables`; `reads` counts
    the entries read); rows: the rows' `line_stops`, for the forced-neighbour tests."""
    gr, gc = g // W, g % W
    n = _open_start(s, g, W, S, cur, Hp)
    dirs = np.empty((8, 2), np.int64)
    exp = 0
    while n > 0:
        u, n = _pop(n, S, cur, Hp, W, gr, gc)
        if u < 0:
            continue  # stale
        ur, uc = u // W, u % W
        S[u].stamp = -cur
        exp += 1
        if u == g:
            return True, exp
        p = S[u].parent
        k = _directions(rows, H, ur, uc, p // W if p >= 0 else -1, p % W if p >= 0 else -1, dirs)
        for d in range(k):
            dr, dc = dirs[d, 0], dirs[d, 1]
            if dr != 0 and dc != 0:
                n = _table_diagonal_run(J, rows, H, W, u, dr, dc, gr, gc, n, S, cur, Hp, reads)
                continue
            if J[ur, uc, _dir_index(dr, dc)] == 0:  # the first cell is blocked
                continue
            jr, jc = _table_straight(J, ur, uc, dr, dc, gr, gc, reads)
            if jr >= 0:
                n = _relax(jr * W + jc, S[u].g + abs(jr - ur) + abs(jc - uc), u, n, S, cur, Hp, W, gr, gc)
    return False, exp


@njit(cache=True)
def expand(parent, g, W, out):
    """The full cell sequence (flat indices) from the start to g, filling the straight and
    diagonal runs between consecutive jump points; returns its length."""
    m = 0
    v = g
    while v >= 0:  # jump points, goal first
        out[m] = v
        m += 1
        v = parent[v]
    # out[:m] reversed are the jump points from the start; write the cells after them
    tmp = out[:m][::-1].copy()
    n = 0
    for i in range(m - 1):
        r, c = tmp[i] // W, tmp[i] % W
        r1, c1 = tmp[i + 1] // W, tmp[i + 1] % W
        dr = (r1 > r) - (r1 < r)
        dc = (c1 > c) - (c1 < c)
        while r != r1 or c != c1:
            out[n] = r * W + c
            n += 1
            r += dr
            c += dc
    out[n] = tmp[m - 1]
    return n + 1


def line_bits(free: np.ndarray) -> np.ndarray:
    """(rows, words) uint64: bit j of word k of row i is free[i, 64 k + j] (padding blocked)."""
    H, W = free.shape
    nw = (W + 63) // 64 + 1  # one spare word of padding: a scan always meets a blocked bit
    packed = np.packbits(free, axis=1, bitorder="little")  # bits past the row's end are 0
    out = np.zeros((H, nw * 8), np.uint8)
    out[:, :packed.shape[1]] = packed
    return out.view("<u8").astype(np.uint64, copy=False)


def column_bits(rows: np.ndarray, H: int, W: int) -> np.ndarray:
    """The columns' bit sets (W, words) from the rows' (`line_bits`), transposed 64 x 64 bits at
    a time: ~30x faster than transposing the grid and packing it again."""
    cols = np.zeros((W, (H + 63) // 64 + 1), np.uint64)
    _transpose_bits(rows, H, W, cols)
    return cols


_MASKS = np.array([0x00000000FFFFFFFF, 0x0000FFFF0000FFFF, 0x00FF00FF00FF00FF, 0x0F0F0F0F0F0F0F0F,
                   0x3333333333333333, 0x5555555555555555], np.uint64)


@njit(cache=True)
def _transpose_bits(rows, H, W, cols):
    a = np.empty(64, np.uint64)
    for k in range((H + 63) // 64):
        for w in range((W + 63) // 64):
            for i in range(64):
                a[i] = rows[64 * k + i, w] if 64 * k + i < H else np.uint64(0)
            j = 32
            for m in _MASKS:  # swap the off-diagonal j x j blocks: bit b | j of row r <-> bit b of row r | j
                sj = np.uint64(j)
                for r in range(64):
                    if r & j == 0:
                        t = ((a[r] >> sj) ^ a[r + j]) & m
                        a[r + j] ^= t
                        a[r] ^= t << sj
                j //= 2
            for i in range(64):
                if 64 * w + i < W:
                    cols[64 * w + i, k] = a[i]


