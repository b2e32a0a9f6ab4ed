"""A grid prepared for Jump Point Search once (`JumpPointMap`): its bit sets for `jps` and, for
`jps+`, its jump tables.  A module of its own, above both searches: `jps` and `jps_plus` import
nothing from each other's callers."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .jps import column_bits, line_bits, line_stops
from .jps_plus import jump_tables as _tables


@dataclass(frozen=True)
class JumpPointMap:
    """A grid prepared for Jump Point Search: its rows' and columns' bit sets with their stop
    bits (`line_stops`), and for `jps+` its jump tables (`jps_plus.jump_tables`).  Preparing
    reads every cell once (~5 ms at 2560^2; the tables take one pass per direction more); a
    search given the prepared map skips it, so a static map queried many times pays it once.
    `prep_s`: seconds the preparation took."""

    blocked: np.ndarray = field(repr=False)  # (H, W) bool, True = blocked; a read-only copy
    rows: np.ndarray = field(repr=False)
    cols: np.ndarray = field(repr=False)
    prep_s: float
    jumps: np.ndarray | None = field(default=None, repr=False)  # (H, W, 8), read-only; None: jps only

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    @classmethod
    def prepare(cls, blocked: np.ndarray, jump_tables: bool = False) -> "JumpPointMap":
        """Prepare `blocked` (True = blocked) for `jps`, and with `jump_tables` for `jps+` too."""
        B = np.array(blocked, dtype=np.bool_, copy=True)
        if B.ndim != 2:
            raise ValueError(f"a grid is 2-D, got shape {B.shape}")
        B.setflags(write=False)
        t0 = time.perf_counter()
        rows, cols = _prepare_bits(B)
        J = None
        if jump_tables:
            J = _tables(rows, cols, *B.shape)
            J.setflags(write=False)
        return cls(B, rows, cols, time.perf_counter() - t0, J)


def _prepare_bits(B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows' and columns' `line_stops` of the blocked mask B."""
    H, W = B.shape
    bits = line_bits(~B)
    return line_stops(bits), line_stops(column_bits(bits, H, W))
