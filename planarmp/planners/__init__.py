"""Planners: hand-written and OMPL-backed, all behind one contract (see base.py)."""
from .base import Param, PlannerSpec, Problem, Result
from .registry import get, planners, register, run, verify

__all__ = ["Param", "PlannerSpec", "Problem", "Result", "get", "planners", "register", "run", "verify"]
