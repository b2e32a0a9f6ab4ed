"""Collision checking: compiled batches (hand-written planners), compiled single states
(OMPL's callbacks and sequential planners) and python-fcl (cross-check, `checker=fcl`)."""
from .batch import NumpyChecker
from .single import CompiledChecker

__all__ = ["CompiledChecker", "NumpyChecker"]
