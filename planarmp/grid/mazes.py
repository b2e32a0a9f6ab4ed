"""Seeded N x N maze generation with a guaranteed start-goal path.

Start is the bottom-left cell (N-1, 0), goal the top-right cell (0, N-1) (rows count from the
top).  Kinds:
* "seed": the course report's grids, 2N random obstacle cells;
* "density:P": a fraction P of all cells blocked (e.g. density:0.3);
* "perfect": a depth-first-carved perfect maze (exactly one path between any two cells);
* "braided": a perfect maze with a share of its dead ends opened (loops, several routes).
For "seed" and "density" a random-walk path from start to goal is laid first (a biased walk that
can wander, not a monotone staircase), then obstacles are placed only off it.
"""
from __future__ import annotations

import numpy as np

from ..errors import GridError
from ..jit.compiled import njit

KINDS = ("seed", "density:P", "perfect", "braided")


def parse_kind(kind: str) -> tuple[str, float]:
    if kind in ("seed", "perfect", "braided"):
        return kind, 0.0
    if kind.startswith("density:"):
        try:
            p = float(kind.split(":", 1)[1])
        except ValueError:
            raise GridError(f"bad maze kind {kind!r}: density needs a number, e.g. density:0.3") from None
        if not 0 <= p < 1:
            raise GridError(f"bad maze kind {kind!r}: density must be in [0, 1)")
        return "density", p
    raise GridError(f"unknown maze kind {kind!r} (known: seed, density:P, perfect, braided)")


def random_walk_path(n: int, rng: np.random.Generator, bias: float = 0.6) -> np.ndarray:
    """Cells (k, 2) of a random walk from (n-1, 0) to (0, n-1): each move heads toward the goal
    with probability `bias`, otherwise in a random direction (it may wander and loop)."""
    r, c = n - 1, 0
    cells = [(r, c)]
    moves = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]])
    while (r, c) != (0, n - 1):
        if rng.random() < bias:
            opts = [m for m in (0, 1) if (m == 0 and r > 0) or (m == 1 and c < n - 1)]
            m = opts[rng.integers(len(opts))]
        else:
            m = rng.integers(4)
        nr, nc = r + moves[m][0], c + moves[m][1]
        if 0 <= nr < n and 0 <= nc < n:
            r, c = nr, nc
            cells.append((r, c))
    return np.array(cells)


@njit(cache=True)
def _carve(m, seed):
    """Depth-first carving on an m x m lattice; returns passages as a (2m-1)^2 free mask."""
    np.random.seed(seed)
    size = 2 * m - 1
    free = np.zeros((size, size), np.bool_)
    seen = np.zeros((m, m), np.bool_)
    stack = np.empty((m * m, 2), np.int64)
    stack[0, 0], stack[0, 1] = m - 1, 0
    seen[m - 1, 0] = True
    free[2 * (m - 1), 0] = True
    top = 1
    dirs = np.array([[-1, 0], [1, 0], [0, -1], [0, 1]])
    cand = np.empty(4, np.int64)
    while top > 0:
        a, b = stack[top - 1, 0], stack[top - 1, 1]
        k = 0
        for d in range(4):
            na, nb = a + dirs[d, 0], b + dirs[d, 1]
            if 0 <= na < m and 0 <= nb < m and not seen[na, nb]:
                cand[k] = d
                k += 1
        if k == 0:
            top -= 1
            continue
        d = cand[np.random.randint(k)]
        na, nb = a + dirs[d, 0], b + dirs[d, 1]
        seen[na, nb] = True
        free[2 * na, 2 * nb] = True
        free[a + na, b + nb] = True  # the wall cell between (2a,2b) and (2na,2nb)
        stack[top, 0], stack[top, 1] = na, nb
        top += 1
    return free


def make_maze(n: int, kind: str = "seed", seed: int = 0, braid: float = 0.5) -> np.ndarray:
    """Blocked-cell mask (n, n) with a guaranteed path from (n-1, 0) to (0, n-1)."""
    if n < 2:
        raise GridError("maze size must be at least 2")
    base, p = parse_kind(kind)
    rng = np.random.default_rng(seed)
    if base in ("perfect", "braided"):
        B = _perfect_grid(n, rng)
        if base == "braided":
            B = _braid(B, rng, braid)
        return B
    path = random_walk_path(n, rng)
    on_path = np.zeros((n, n), bool)
    on_path[path[:, 0], path[:, 1]] = True
    off = np.flatnonzero(~on_path.ravel())
    count = 2 * n if base == "seed" else int(round(p * n * n))
    count = min(count, len(off))
    B = np.zeros(n * n, bool)
    B[rng.choice(off, size=count, replace=False)] = True
    return B.reshape(n, n)


def _perfect_grid(n: int, rng) -> np.ndarray:
    """Perfect maze on an n x n grid: lattice cells at (n-1-2a, 2b) so the start is a cell; when n
    is even the extra top row / right column are walls except a link to the goal corner."""
    m = (n + 1) // 2
    free_l = _carve(m, int(rng.integers(2**31 - 1)))  # lattice cell (a, b) at (2a, 2b), start at a=m-1, b=0
    size = 2 * m - 1
    free = np.zeros((n, n), bool)
    off = n - size  # 0 when n is odd, 1 when even: shift down so row n-1 holds lattice row m-1
    free[off:, :size] = free_l
    if not free[0, n - 1]:
        # n even: goal (0, n-1) is outside the lattice; open it and the cell linking it to the
        # lattice corner (off, size-1) = (1, n-2)
        free[0, n - 1] = True
        free[1, n - 1] = True
    return ~free


def _braid(B: np.ndarray, rng, share: float) -> np.ndarray:
    """Open a wall at a `share` of the dead ends of a perfect maze."""
    B = B.copy()
    n = len(B)
    free = ~B
    nb = np.zeros_like(B, dtype=int)
    nb[1:] += free[:-1]; nb[:-1] += free[1:]; nb[:, 1:] += free[:, :-1]; nb[:, :-1] += free[:, 1:]
    dead = np.argwhere(free & (nb == 1))
    for r, c in dead[rng.random(len(dead)) < share]:
        opts = [(r + 2 * dr, c + 2 * dc, r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= r + 2 * dr < n and 0 <= c + 2 * dc < n and B[r + dr, c + dc] and not B[r + 2 * dr, c + 2 * dc]]
        if opts:
            _, _, wr, wc = opts[rng.integers(len(opts))]
            B[wr, wc] = False
    return B
