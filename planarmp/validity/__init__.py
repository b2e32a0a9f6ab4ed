"""Collision checking: numpy batches (hand-written planners) and python-fcl (OMPL callbacks)."""
from .batch import NumpyChecker

__all__ = ["NumpyChecker"]
