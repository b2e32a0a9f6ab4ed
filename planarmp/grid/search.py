"""A* (Manhattan, Euclidean, octile) and Dijkstra on occupancy grids, compiled with numba.

* 4-connected: unit moves.  8-connected: diagonal moves cost sqrt(2) and may not cut corners
  (both orthogonal neighbours of a diagonal move must be free).
* Open list: an indexed binary heap with decrease-key, keys stored in the slots.  Tie-breaking rule: the
  smaller f first; on equal f the smaller h (that is, the larger g: deeper nodes first); then
  the smaller cell index.  Every expansion is counted.
* Dijkstra on a 4-connected grid has unit costs, so it runs as breadth-first search (same
  costs, same expansion order by distance, no heap).
* Manhattan is inadmissible with diagonal moves: such results carry optimal=False and a
  warning.  Every other combination returns a cost-optimal path.
* Work buffers belong to a `GridSearcher` for one grid shape and are reused between searches
  (cells are reset lazily with a search stamp, so a search that expands few nodes costs little);
  each cell's cost, parent and stamp share one 16-byte record (`_order.CELL`).
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import GridError
from ..jit.compiled import njit, on_warm_up
from . import jps as _jps
from . import jps_plus as _jps_plus
from ._order import OPEN, cell_records, octile
from ._order import before as _before
from .algorithms import ALGORITHMS, JUMP
from .jump_map import JumpPointMap, _prepare_bits

_HEUR = {"dijkstra": 0, "astar-manhattan": 1, "astar-euclidean": 2, "astar-octile": 3}
SQRT2 = math.sqrt(2.0)


@njit(cache=True, inline="always")
def _h(kind, r, c, gr, gc):
    dr = abs(r - gr)
    dc = abs(c - gc)
    if kind == 1:
        return float(dr + dc)
    if kind == 2:
        return math.sqrt(float(dr * dr + dc * dc))
    if kind == 3:
        return octile(dr, dc)
    return 0.0


@njit(cache=True)
def _neighbour(k, r, c):
    """The k-th neighbour of cell (r, c): the four sides (k < 4), then the four corners."""
    if k == 0:
        return r - 1, c
    if k == 1:
        return r + 1, c
    if k == 2:
        return r, c - 1
    if k == 3:
        return r, c + 1
    if k == 4:
        return r - 1, c - 1
    if k == 5:
        return r - 1, c + 1
    if k == 6:
        return r + 1, c - 1
    return r + 1, c + 1


@njit(cache=True, error_model="numpy")
def _astar(blocked, H, W, s, g, kind, conn8, S, cur, Hp, pos):
    """Returns (found, expansions); S: the cells' records (`_order.CELL`), valid where stamp is +-cur.

    The heap keeps each entry's key (f, h) beside its cell in one slot record (`_order.OPEN`),
    so sifting reads one cache line per slot instead of gathering keys per cell; pos[v] is the
    slot of cell v (decrease-key).  Order: `_before`.  Sift-down and
    sift-up are written out in the loop: as separate numba functions taking arrays they cost
    reference-count calls on every push and pop (about 30% of the time); only the scalar
    comparison `_before` is a helper.
    """
    gr, gc = g // W, g % W
    S[s].stamp = cur
    S[s].g = 0.0
    S[s].parent = -1
    hs = _h(kind, s // W, s % W, gr, gc)
    n = 1
    Hp[0].v = s
    Hp[0].f = hs
    Hp[0].h = hs
    pos[s] = 0
    exp = 0
    nmoves = 8 if conn8 else 4
    while n > 0:
        u = Hp[0].v
        n -= 1
        if n > 0:  # move the last entry to the root and sift it down
            x, fx, hx = Hp[n].v, Hp[n].f, Hp[n].h
            i = 0
            while True:
                c = 2 * i + 1
                if c >= n:
                    break
                if c + 1 < n:
                    d = c + 1
                    if _before(Hp[d].f, Hp[d].h, Hp[d].v, Hp[c].f, Hp[c].h, Hp[c].v):
                        c = d
                if _before(Hp[c].f, Hp[c].h, Hp[c].v, fx, hx, x):
                    Hp[i] = Hp[c]
                    pos[Hp[i].v] = i
                    i = c
                else:
                    break
            Hp[i].v = x
            Hp[i].f = fx
            Hp[i].h = hx
            pos[x] = i
        pos[u] = -1
        S[u].stamp = -cur  # closed
        exp += 1
        if u == g:
            return True, exp
        ur, uc = u // W, u % W
        gu = S[u].g
        for k in range(nmoves):
            vr, vc = _neighbour(k, ur, uc)
            if vr < 0 or vr >= H or vc < 0 or vc >= W:
                continue
            v = vr * W + vc
            if blocked[v]:
                continue
            w = 1.0
            if k >= 4:
                if blocked[ur * W + vc] or blocked[vr * W + uc]:
                    continue  # no corner cutting
                w = 1.4142135623730951
            ng = gu + w
            st = S[v].stamp
            if st != cur and st != -cur:  # not reached yet
                S[v].stamp = cur
                S[v].g = ng
                S[v].parent = u
                hv = _h(kind, vr, vc, gr, gc)
                i = n
                n += 1
            elif ng < S[v].g:
                S[v].g = ng
                S[v].parent = u
                hv = _h(kind, vr, vc, gr, gc)
                if st == -cur:  # closed: only with an inconsistent heuristic (Manhattan, 8-connected)
                    S[v].stamp = cur
                    i = n
                    n += 1
                else:
                    i = pos[v]
            else:
                continue
            fv = ng + hv
            while i > 0:  # sift up from slot i
                p = (i - 1) >> 1
                if _before(fv, hv, v, Hp[p].f, Hp[p].h, Hp[p].v):
                    Hp[i] = Hp[p]
                    pos[Hp[i].v] = i
                    i = p
                else:
                    break
            Hp[i].v = v
            Hp[i].f = fv
            Hp[i].h = hv
            pos[v] = i
    return False, exp


@njit(cache=True)
def _bfs(blocked, H, W, s, g, S, cur, queue):
    S[s].stamp = cur
    S[s].g = 0.0
    S[s].parent = -1
    head, tail = 0, 1
    queue[0] = s
    exp = 0
    dr = np.array([-1, 1, 0, 0])
    dc = np.array([0, 0, -1, 1])
    while head < tail:
        u = queue[head]
        head += 1
        exp += 1
        if u == g:
            return True, exp
        ur, uc = u // W, u % W
        for k in range(4):
            vr, vc = ur + dr[k], uc + dc[k]
            if vr < 0 or vr >= H or vc < 0 or vc >= W:
                continue
            v = vr * W + vc
            if blocked[v] or S[v].stamp == cur:
                continue
            S[v].stamp = cur
            S[v].g = S[u].g + 1.0
            S[v].parent = u
            queue[tail] = v
            tail += 1
    return False, exp


@njit(cache=True)
def _trace(parent, g, out):
    n = 0
    v = g
    while v >= 0:
        out[n] = v
        n += 1
        v = parent[v]
    return n


@dataclass
class GridResult:
    algorithm: str
    connectivity: int
    success: bool
    cost: float
    steps: int
    path_length: float
    expansions: int
    time_s: float
    path: np.ndarray = field(repr=False)  # (k, 2) [row, col] from start to goal
    optimal: bool = True
    #: jps: cells its jumps visited (its `expansions` count jump points only); jps+: jump-table
    #: entries it read (its jumps visit no cells); else None
    scanned: int | None = None
    #: jps, jps+: seconds of this search's map preparation (bit sets; jps+ also its jump tables),
    #: part of time_s; 0.0 when the search was given a prepared `JumpPointMap`; else None
    prep_s: float | None = None

    def to_json(self) -> dict:
        return {"algorithm": self.algorithm, "connectivity": self.connectivity, "success": self.success,
                "cost": self.cost if self.success else None, "steps": self.steps if self.success else None,
                "path_length": self.path_length if self.success else None, "expansions": self.expansions,
                "time_s": self.time_s, "optimal_guaranteed": self.optimal, "path": self.path.tolist(),
                **({} if self.scanned is None else
                   {"table_reads" if self.algorithm == "jps+" else "cells_scanned": self.scanned}),
                **({} if self.prep_s is None else {"prep_s": self.prep_s}),
                **({} if self.success else {"reason": f"no path: the goal is not reachable from the start "
                                                      f"({self.expansions} cells expanded)"})}


#: the last search number a cell's 32-bit stamp can hold (as +cur and -cur)
_LAST_STAMP = 2**31 - 1


class GridSearcher:
    """Searches on grids of one shape, with reusable work buffers."""

    def __init__(self, shape: tuple[int, int]):
        H, W = shape
        N = H * W
        self.shape = (H, W)
        try:
            self.cells = cell_records(N)  # each cell's cost, parent and stamp (`_order.CELL`)
        except ValueError as e:
            raise GridError(str(e)) from None
        self.cur = 0
        self.open = np.empty(N, OPEN)  # the open list's slots: cell and keys
        self.queue = np.empty(N, np.int64)  # breadth-first search's queue
        self.pos = np.empty(N, np.int64)
        self.trace = np.empty(N, np.int64)

    def search(self, blocked: "np.ndarray | JumpPointMap", start, goal, algorithm: str = "astar-euclidean",
               connectivity: int = 4) -> GridResult:
        """One search; `blocked` is the (H, W) mask (True = blocked) or, for jps, a map prepared
        once with `JumpPointMap.prepare` (its preparation is then not part of `time_s`)."""
        if algorithm not in ALGORITHMS:
            raise GridError(f"unknown algorithm {algorithm!r} (known: {', '.join(ALGORITHMS)})")
        if connectivity not in (4, 8):
            raise GridError(f"connectivity must be 4 or 8, got {connectivity}")
        if algorithm in JUMP and connectivity != 8:
            raise GridError(f"{algorithm} searches 8-connected grids only (its jumps and pruning rules are those of "
                            "diagonal moves); use --connectivity 8, or another algorithm on a 4-connected grid")
        prepared = None
        if isinstance(blocked, JumpPointMap):
            if algorithm not in JUMP:
                raise GridError(f"a JumpPointMap is prepared for jps and jps+, not {algorithm}; pass its .blocked")
            if algorithm == "jps+" and blocked.jumps is None:
                raise GridError("this JumpPointMap has no jump tables for jps+: prepare it with "
                                "JumpPointMap.prepare(blocked, jump_tables=True)")
            prepared, blocked = blocked, blocked.blocked
        B = np.ascontiguousarray(blocked, dtype=np.bool_)
        if B.shape != self.shape:
            raise GridError(f"grid shape {B.shape} differs from the searcher's {self.shape}")
        H, W = self.shape
        for name, (r, c) in (("start", start), ("goal", goal)):
            if not (0 <= r < H and 0 <= c < W):
                raise GridError(f"{name} {r},{c} is outside the {H}x{W} grid")
            if B[r, c]:
                raise GridError(f"{name} {r},{c} is a blocked cell")
        optimal = not (algorithm == "astar-manhattan" and connectivity == 8)
        if not optimal:
            warnings.warn("Manhattan distance is inadmissible on an 8-connected grid: the path is not "
                          "guaranteed optimal", stacklevel=2)
        flat = B.ravel()
        s, g = start[0] * W + start[1], goal[0] * W + goal[1]
        if self.cur >= _LAST_STAMP:  # the 32-bit stamps would wrap: forget every earlier search
            self.cells["stamp"] = 0
            self.cur = 0
        self.cur += 1
        t0 = time.perf_counter()
        scanned, prep_s = None, None
        if algorithm in JUMP:
            prep_s = 0.0
            cnt = np.zeros(1, np.int64)
            if prepared is not None:
                rows, cols, J = prepared.rows, prepared.cols, prepared.jumps
            else:  # inside the timing: this search needs them
                rows, cols = _prepare_bits(B)
                J = None
                if algorithm == "jps+":  # read-only as a prepared map's: one compiled jps_plus, not two
                    J = _jps_plus.jump_tables(rows, cols, H, W)
                    J.setflags(write=False)
                prep_s = time.perf_counter() - t0
            work = (self.cells, self.cur, self.open, cnt)
            if algorithm == "jps":
                found, exp = _jps.jps(rows, cols, H, W, s, g, *work)
            else:
                found, exp = _jps.jps_plus(J, rows, H, W, s, g, *work)
            scanned = int(cnt[0])
        elif algorithm == "dijkstra" and connectivity == 4:
            found, exp = _bfs(flat, H, W, s, g, self.cells, self.cur, self.queue)
        else:
            found, exp = _astar(flat, H, W, s, g, _HEUR[algorithm], connectivity == 8, self.cells, self.cur,
                                self.open, self.pos)
        self._last = ("bfs" if algorithm == "dijkstra" and connectivity == 4 else "heap", int(exp))
        if found and algorithm in JUMP:  # jump points expanded to every cell between them
            idx = self.trace[:_jps.expand(self.cells["parent"], g, W, self.trace)].copy()
        elif found:
            n = _trace(self.cells["parent"], g, self.trace)
            idx = self.trace[:n][::-1]
        t = time.perf_counter() - t0
        if not found:
            return GridResult(algorithm, connectivity, False, math.inf, 0, math.inf, int(exp), t,
                              np.zeros((0, 2), int), optimal, scanned, prep_s)
        cost = float(self.cells[g]["g"])
        P = np.stack([idx // W, idx % W], 1)
        d = np.abs(np.diff(P, axis=0))
        steps = len(P) - 1
        length = float(np.hypot(d[:, 0], d[:, 1]).sum())
        return GridResult(algorithm, connectivity, True, cost, steps, length, int(exp), t, P, optimal,
                          scanned, prep_s)


    def expanded_cells(self) -> np.ndarray:
        """Cells (k, 2) [row, col] the last search expanded (for jps: its jump points), in no
        particular order; for drawing what a search explored."""
        H, W = self.shape
        kind, exp = getattr(self, "_last", ("heap", 0))
        if kind == "bfs":  # breadth-first: the first `exp` cells of its queue
            idx = self.queue[:exp]
        else:
            idx = np.flatnonzero(self.cells["stamp"] == -self.cur)
        return np.stack([idx // W, idx % W], 1)


@on_warm_up("grid")
def _warm_up(kind: str) -> None:
    warmup()


def warmup() -> None:
    """Load the compiled kernels (numba cache) so that the next timed search excludes it."""
    B = np.zeros((2, 2), bool)
    gs = GridSearcher((2, 2))
    for alg in ALGORITHMS:
        for conn in ((8,) if alg in JUMP else (4, 8)):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                gs.search(B, (1, 0), (0, 1), alg, conn)
    jm = JumpPointMap.prepare(B, jump_tables=True)
    for alg in JUMP:
        gs.search(jm, (1, 0), (0, 1), alg, 8)


def search(blocked, start, goal, algorithm="astar-euclidean", connectivity=4) -> GridResult:
    """One search on a grid (True = blocked); see GridSearcher for repeated searches."""
    return GridSearcher(np.shape(blocked)).search(blocked, tuple(start), tuple(goal), algorithm, connectivity)
