"""Loading compiled (numba) kernels before any timer starts.

numba loads a kernel from its on-disk cache (or compiles it) on its first call, which costs
~0.2 s in a fresh process.  Modules with kernels register a function that calls each kernel
once on a tiny input; `warm_up` runs those not yet run, so that `run` can time planners
without it (and report it as `load_s`), for hand-written and OMPL planners alike.
"""
from __future__ import annotations

import time
from typing import Callable

_pending: list[Callable[[], None]] = []


def on_warm_up(fn: Callable[[], None]) -> Callable[[], None]:
    """Decorator: `fn` calls the module's kernels once; it runs at the next `warm_up`."""
    _pending.append(fn)
    return fn


def warm_up() -> float:
    """Run every registered warm-up not yet run; return the seconds spent (0 when none)."""
    t0 = time.perf_counter()
    ran = False
    while _pending:
        _pending.pop(0)()
        ran = True
    return time.perf_counter() - t0 if ran else 0.0
