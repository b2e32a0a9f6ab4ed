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
is the octile distance, ties as in `search._before`.  `expansions` counts jump points expanded,
`scanned` every cell a jump visited.
"""
from __future__ import annotations

import numpy as np
from numba import njit

SQRT2 = 1.4142135623730951


@njit(cache=True, inline="always")
def _free(B, H, W, r, c):
    return 0 <= r < H and 0 <= c < W and not B[r * W + c]


@njit(cache=True, inline="always")
def _octile(r, c, gr, gc):
    dr, dc = abs(r - gr), abs(c - gc)
    lo, hi = (dr, dc) if dr < dc else (dc, dr)
    return hi + (SQRT2 - 1.0) * lo


@njit(cache=True)
def _straight(B, H, W, r, c, dr, dc, gr, gc, scanned):
    """Scan from (r, c) along (dr, 0) or (0, dc); returns (row, col) of the jump point or goal
    found, or (-1, -1) at a wall."""
    while True:
        r += dr
        c += dc
        if not _free(B, H, W, r, c):
            return -1, -1
        scanned[0] += 1
        if r == gr and c == gc:
            return r, c
        if dc != 0:  # along a row: forced neighbours above and below
            if (_free(B, H, W, r - 1, c) and not _free(B, H, W, r - 1, c - dc)) or \
                    (_free(B, H, W, r + 1, c) and not _free(B, H, W, r + 1, c - dc)):
                return r, c
        else:  # along a column: forced neighbours left and right
            if (_free(B, H, W, r, c - 1) and not _free(B, H, W, r - dr, c - 1)) or \
                    (_free(B, H, W, r, c + 1) and not _free(B, H, W, r - dr, c + 1)):
                return r, c


@njit(cache=True)
def _diagonal(B, H, W, r, c, dr, dc, gr, gc, scanned):
    """Scan from (r, c) along (dr, dc); returns the jump point or goal found, or (-1, -1)."""
    while True:
        if not (_free(B, H, W, r + dr, c + dc) and _free(B, H, W, r + dr, c) and _free(B, H, W, r, c + dc)):
            return -1, -1
        r += dr
        c += dc
        scanned[0] += 1
        if r == gr and c == gc:
            return r, c
        if _straight(B, H, W, r, c, 0, dc, gr, gc, scanned)[0] >= 0 or \
                _straight(B, H, W, r, c, dr, 0, gr, gc, scanned)[0] >= 0:
            return r, c


@njit(cache=True)
def _jump(B, H, W, r, c, dr, dc, gr, gc, scanned):
    if dr != 0 and dc != 0:
        return _diagonal(B, H, W, r, c, dr, dc, gr, gc, scanned)
    return _straight(B, H, W, r, c, dr, dc, gr, gc, scanned)


@njit(cache=True)
def _directions(B, H, W, r, c, pr, pc, out):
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
            if _free(B, H, W, r + side, c) and not _free(B, H, W, r + side, c - dc):
                out[n, 0], out[n, 1] = side, 0
                out[n + 1, 0], out[n + 1, 1] = side, dc
                n += 2
    else:
        for side in (-1, 1):
            if _free(B, H, W, r, c + side) and not _free(B, H, W, r - dr, c + side):
                out[n, 0], out[n, 1] = 0, side
                out[n + 1, 0], out[n + 1, 1] = dr, side
                n += 2
    return n


@njit(cache=True, inline="always")
def _before(fa, ha, a, fb, hb, b):
    return fa < fb or (fa == fb and (ha < hb or (ha == hb and a < b)))


@njit(cache=True)
def _compact(heap_v, heap_f, heap_h, n, closed, gcost, W, gr, gc):
    """Drop stale heap entries (closed cells, superseded costs), then rebuild the heap order;
    returns the new size (at most one entry per open cell, so it fits)."""
    m = 0
    for i in range(n):
        v = heap_v[i]
        if not closed[v] and heap_f[i] <= gcost[v] + _octile(v // W, v % W, gr, gc) + 1e-9:
            heap_v[m], heap_f[m], heap_h[m] = v, heap_f[i], heap_h[i]
            m += 1
    for start in range(m // 2 - 1, -1, -1):
        x, fx, hx = heap_v[start], heap_f[start], heap_h[start]
        i = start
        while True:
            ch = 2 * i + 1
            if ch >= m:
                break
            if ch + 1 < m and _before(heap_f[ch + 1], heap_h[ch + 1], heap_v[ch + 1], heap_f[ch], heap_h[ch],
                                      heap_v[ch]):
                ch += 1
            if _before(heap_f[ch], heap_h[ch], heap_v[ch], fx, hx, x):
                heap_v[i], heap_f[i], heap_h[i] = heap_v[ch], heap_f[ch], heap_h[ch]
                i = ch
            else:
                break
        heap_v[i], heap_f[i], heap_h[i] = x, fx, hx
    return m


@njit(cache=True)
def jps(B, H, W, s, g, stamp, cur, gcost, parent, closed, heap_v, heap_f, heap_h, scanned):
    """A* over jump points from cell s to g on the flat blocked mask B (H x W).  Returns
    (found, expansions); gcost / parent (the previous jump point) valid where stamp == cur.
    The heap is lazy (a cell may be in it more than once; stale entries are skipped)."""
    gr, gc = g // W, g % W
    stamp[s] = cur
    gcost[s] = 0.0
    parent[s] = -1
    closed[s] = False
    cap = heap_v.shape[0]
    n = 1
    heap_v[0], heap_h[0] = s, _octile(s // W, s % W, gr, gc)
    heap_f[0] = heap_h[0]
    dirs = np.empty((8, 2), np.int64)
    exp = 0
    while n > 0:
        u, fu = heap_v[0], heap_f[0]
        n -= 1
        if n > 0:  # pop: last entry to the root, sift down
            x, fx, hx = heap_v[n], heap_f[n], heap_h[n]
            i = 0
            while True:
                ch = 2 * i + 1
                if ch >= n:
                    break
                if ch + 1 < n and _before(heap_f[ch + 1], heap_h[ch + 1], heap_v[ch + 1], heap_f[ch], heap_h[ch],
                                          heap_v[ch]):
                    ch += 1
                if _before(heap_f[ch], heap_h[ch], heap_v[ch], fx, hx, x):
                    heap_v[i], heap_f[i], heap_h[i] = heap_v[ch], heap_f[ch], heap_h[ch]
                    i = ch
                else:
                    break
            heap_v[i], heap_f[i], heap_h[i] = x, fx, hx
        ur, uc = u // W, u % W
        if closed[u] or fu > gcost[u] + _octile(ur, uc, gr, gc) + 1e-9:
            continue  # stale
        closed[u] = True
        exp += 1
        if u == g:
            return True, exp
        p = parent[u]
        k = _directions(B, H, W, ur, uc, p // W if p >= 0 else -1, p % W if p >= 0 else -1, dirs)
        for d in range(k):
            jr, jc = _jump(B, H, W, ur, uc, dirs[d, 0], dirs[d, 1], gr, gc, scanned)
            if jr < 0:
                continue
            v = jr * W + jc
            ng = gcost[u] + _octile(ur, uc, jr, jc)  # a straight or diagonal line: exactly its cost
            if stamp[v] == cur and (closed[v] or ng >= gcost[v]):
                continue
            stamp[v] = cur
            closed[v] = False
            gcost[v] = ng
            parent[v] = u
            hv = _octile(jr, jc, gr, gc)
            fv = ng + hv
            if n >= cap:  # full of stale entries: keep each open cell's current one, re-heapify
                n = _compact(heap_v, heap_f, heap_h, n, closed, gcost, W, gr, gc)
            i = n
            n += 1
            while i > 0:  # push: sift up
                q = (i - 1) >> 1
                if _before(fv, hv, v, heap_f[q], heap_h[q], heap_v[q]):
                    heap_v[i], heap_f[i], heap_h[i] = heap_v[q], heap_f[q], heap_h[q]
                    i = q
                else:
                    break
            heap_v[i], heap_f[i], heap_h[i] = v, fv, hv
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
