"""OMPL's C++ exceptions as failed results (no binding import: the OMPL planners register at
start-up without loading OMPL)."""
from __future__ import annotations

import functools


def failures_as_results(name: str):
    """Decorator for a planner's solve: an exception thrown by OMPL's C++ (nanobind raises it as
    RuntimeError) becomes a failed Result carrying OMPL's message, never a traceback."""
    def deco(solve):
        @functools.wraps(solve)
        def guarded(problem, **kw):
            from .base import Result
            try:
                return solve(problem, **kw)
            except RuntimeError as exc:
                msg = " ".join(str(exc).split()) or type(exc).__name__
                return Result.failure(name, f"OMPL raised: {msg}")
        return guarded
    return deco
