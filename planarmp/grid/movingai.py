"""Grids in the field's own format: Sturtevant's MovingAI benchmark maps and scenarios.

A `.map` file: `type octile`, `height H`, `width W`, `map`, then H rows of W characters; `.`,
`G` and `S` are passable, `@`, `O`, `T` and `W` blocked.  x is the column, y the row, (0, 0) the
top left.  A `.scen` file: `version 1`, then one problem a line, tab-separated: bucket, map,
width, height, start x, start y, goal x, goal y, optimal length (8-connected, diagonals sqrt 2,
no corner cutting: planarmp's 8-connected grids).  Also the benchmark's map kinds as generators
(mazes of corridor width w, rooms of side s joined by doors, random maps of density p), with
scenarios of random problems whose optimal lengths planarmp's Dijkstra computes.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .. import outputs
from ..errors import GridError

PASSABLE, BLOCKED = ".GS", "@OTW"


@dataclass(frozen=True)
class ScenProblem:
    """One scenario line; start and goal are (x, y) = (column, row)."""

    bucket: int
    map: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal: float


def _lines(path: str, what: str, encoding: str) -> list[str]:
    try:
        with open(path, encoding=encoding) as f:
            return f.read().splitlines()
    except FileNotFoundError:
        raise GridError(f"{path}: no such {what} file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GridError(f"{path}: cannot read: {exc}") from None


def read_map(path: str) -> np.ndarray:
    """The map's blocked mask (H, W) bool; GridError (one line) for a bad header, a ragged row or
    an unknown character."""
    lines = _lines(path, "map", "ascii")
    header = {}
    k = 0
    for k, line in enumerate(lines):
        words = line.split()
        if words == ["map"]:
            break
        if len(words) != 2 or words[0] not in ("type", "height", "width"):
            raise GridError(f"{path}: line {k + 1}: expected 'type octile', 'height H', 'width W' or 'map', "
                            f"got {line!r}")
        header[words[0]] = words[1]
    else:
        raise GridError(f"{path}: no 'map' line: not a MovingAI map")
    for key in ("type", "height", "width"):
        if key not in header:
            raise GridError(f"{path}: header lacks '{key}'")
    if header["type"] != "octile":
        raise GridError(f"{path}: map type {header['type']!r} (planarmp reads 'octile')")
    try:
        H, W = int(header["height"]), int(header["width"])
    except ValueError:
        raise GridError(f"{path}: height and width must be integers, got {header['height']!r}, "
                        f"{header['width']!r}") from None
    if H < 1 or W < 1:
        raise GridError(f"{path}: height and width must be positive, got {H} x {W}")
    rows = [ln.rstrip("\r") for ln in lines[k + 1:]]
    while rows and not rows[-1]:
        rows.pop()
    if len(rows) != H:
        raise GridError(f"{path}: height {H}, but {len(rows)} map rows")
    B = np.zeros((H, W), bool)
    for r, row in enumerate(rows):
        if len(row) != W:
            raise GridError(f"{path}: map row {r} (line {k + 2 + r}) has {len(row)} characters, width is {W}")
        a = np.frombuffer(row.encode("ascii"), np.uint8)
        blocked = np.isin(a, np.frombuffer(BLOCKED.encode(), np.uint8))
        bad = ~(blocked | np.isin(a, np.frombuffer(PASSABLE.encode(), np.uint8)))
        if bad.any():
            c = int(np.flatnonzero(bad)[0])
            raise GridError(f"{path}: map row {r}, column {c}: unknown character {row[c]!r} "
                            f"(passable: . G S; blocked: @ O T W)")
        B[r] = blocked
    return B


def map_text(blocked: np.ndarray) -> str:
    B = np.asarray(blocked, bool)
    H, W = B.shape
    rows = ["".join("@" if b else "." for b in row) for row in B]
    return f"type octile\nheight {H}\nwidth {W}\nmap\n" + "\n".join(rows) + "\n"


def write_map(path: str, blocked: np.ndarray) -> None:
    outputs.write_text(path, map_text(blocked))


def read_scen(path: str) -> list[ScenProblem]:
    """The scenario's problems; GridError (one line) for a bad version line or problem line."""
    lines = _lines(path, "scenario", "utf-8")
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):
        raise GridError(f"{path}: line 1: expected 'version 1'")
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        f = line.split("\t") if "\t" in line else line.split()
        if len(f) != 9:
            raise GridError(f"{path}: line {n}: expected 9 fields (bucket, map, width, height, start x, y, goal x, "
                            f"y, optimal), got {len(f)}")
        try:
            b, w, h, sx, sy, gx, gy = (int(f[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            opt = float(f[8])
        except ValueError:
            raise GridError(f"{path}: line {n}: fields 1 and 3-8 must be integers and 9 a number") from None
        if not math.isfinite(opt) or opt < 0:
            raise GridError(f"{path}: line {n}: the optimal length must be a finite number >= 0, got {f[8]!r}")
        out.append(ScenProblem(b, f[1], w, h, (sx, sy), (gx, gy), opt))
    return out


def write_scen(path: str, problems: list[ScenProblem]) -> None:
    lines = ["version 1"] + [f"{p.bucket}\t{p.map}\t{p.width}\t{p.height}\t{p.start[0]}\t{p.start[1]}\t"
                             f"{p.goal[0]}\t{p.goal[1]}\t{p.optimal:.8f}" for p in problems]
    outputs.write_text(path, "\n".join(lines) + "\n")


def scen_map_path(scen: str, given: str | None = None) -> str:
    """The map of a scenario file: `given`, else X.map beside X.map.scen."""
    if given:
        return given
    if scen.endswith(".scen"):
        return scen[:-len(".scen")]
    raise GridError(f"{scen}: cannot tell its map (name it X.map.scen, or pass --map)")


# ---- the benchmark's map kinds --------------------------------------------------------------------
def maze(size: int, width: int, rng: np.random.Generator) -> np.ndarray:
    """A perfect maze (one path between any two cells) of corridors `width` cells wide and walls
    one cell thick, in a size x size grid (blocked border included)."""
    pitch = width + 1
    m = max(1, (size - 1) // pitch)
    B = np.ones((size, size), bool)
    seen = np.zeros((m, m), bool)
    stack = [(int(rng.integers(m)), int(rng.integers(m)))]
    seen[stack[0]] = True

    def open_cell(i, j):
        B[1 + i * pitch:1 + i * pitch + width, 1 + j * pitch:1 + j * pitch + width] = False
    open_cell(*stack[0])
    while stack:
        i, j = stack[-1]
        nbrs = [(i + di, j + dj) for di, dj in ((0, 1), (1, 0), (0, -1), (-1, 0))
                if 0 <= i + di < m and 0 <= j + dj < m and not seen[i + di, j + dj]]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[int(rng.integers(len(nbrs)))]
        seen[a, b] = True
        open_cell(a, b)
        r0, c0 = 1 + min(i, a) * pitch, 1 + min(j, b) * pitch
        if a != i:  # knock down the wall row between the two cells
            B[r0 + width, c0:c0 + width] = False
        else:
            B[r0:r0 + width, c0 + width] = False
        stack.append((a, b))
    return B


def rooms(size: int, side: int, rng: np.random.Generator, door: int | None = None) -> np.ndarray:
    """Rooms of `side` x `side` cells behind one-cell walls, each wall between two rooms with a
    door (`door` cells wide, default side // 8, at least 1) at a random place."""
    door = max(1, side // 8) if door is None else door
    pitch = side + 1
    B = np.zeros((size, size), bool)
    B[::pitch, :] = True
    B[:, ::pitch] = True
    B[-1, :] = B[:, -1] = True
    n = (size - 1 + pitch - 1) // pitch
    for i in range(n):
        for j in range(n):
            r0, c0 = i * pitch + 1, j * pitch + 1
            r1, c1 = min(r0 + side, size - 1), min(c0 + side, size - 1)
            if c1 < size - 1 and c1 - r0 >= 0 and r1 - r0 >= door:  # the wall on the room's right
                k = int(rng.integers(r0, r1 - door + 1))
                B[k:k + door, c1] = False
            if r1 < size - 1 and c1 - c0 >= door:  # the wall below it
                k = int(rng.integers(c0, c1 - door + 1))
                B[r1, k:k + door] = False
    return B


def random_map(size: int, density: float, rng: np.random.Generator) -> np.ndarray:
    """Each cell blocked with probability `density`."""
    return rng.random((size, size)) < density


def make_map(kind: str, size: int, seed: int = 0) -> np.ndarray:
    """kind: 'maze:W' (corridor width W), 'rooms:S' (room side S) or 'random:P' (density P)."""
    name, _, arg = kind.partition(":")
    rng = np.random.default_rng(seed)
    try:
        if name == "maze":
            return maze(size, int(arg), rng)
        if name == "rooms":
            return rooms(size, int(arg), rng)
        if name == "random":
            p = float(arg)
            if not 0 <= p < 1:
                raise ValueError
            return random_map(size, p, rng)
    except ValueError:
        raise GridError(f"bad map kind {kind!r}: maze:W and rooms:S take a positive integer, random:P a density "
                        f"in [0, 1)") from None
    raise GridError(f"unknown map kind {kind!r} (known: maze:W, rooms:S, random:P)")


def random_problems(blocked: np.ndarray, n: int, rng: np.random.Generator, map_name: str) -> list[ScenProblem]:
    """n random problems between free cells of the largest 8-connected region (no corner cutting),
    their optimal lengths from planarmp's Dijkstra; bucket = floor(optimal / 4), as MovingAI's."""
    from .search import GridSearcher
    H, W = blocked.shape
    free = np.flatnonzero(~blocked.ravel())
    if len(free) < 2:
        raise GridError("the map has fewer than two free cells")
    gs = GridSearcher(blocked.shape)
    region = largest_region(blocked)
    cells = np.flatnonzero(region.ravel())
    out = []
    while len(out) < n:
        a, b = rng.choice(cells, 2, replace=False)
        res = gs.search(blocked, (int(a) // W, int(a) % W), (int(b) // W, int(b) % W), "dijkstra", 8)
        if not res.success:
            continue
        out.append(ScenProblem(int(res.cost // 4), map_name, W, H, (int(a) % W, int(a) // W),
                               (int(b) % W, int(b) // W), float(res.cost)))
    return out


def largest_region(blocked: np.ndarray) -> np.ndarray:
    """The largest set of free cells connected by 8-connected moves without corner cutting.  A
    diagonal move needs both orthogonal neighbours free, so it never joins cells that are not
    already 4-connected: the regions are the 4-connected components."""
    from scipy import ndimage
    labels, n = ndimage.label(~blocked)
    if n == 0:
        raise GridError("the map has no free cell")
    sizes = np.bincount(labels.ravel())[1:]
    return labels == 1 + int(np.argmax(sizes))


def write_pair(map_path: str, blocked: np.ndarray, problems: int, seed: int = 0) -> str:
    """X.map and, with `problems` > 0, X.map.scen of that many random problems; returns the scen path."""
    write_map(map_path, blocked)
    scen = map_path + ".scen"
    if problems > 0:
        write_scen(scen, random_problems(blocked, problems, np.random.default_rng(seed), os.path.basename(map_path)))
    return scen
