"""Planners: hand-written and OMPL-backed, all behind one contract (see base.py)."""
from .base import Param, PlannerSpec, Problem, Result
from .pipeline import PlanRequest, prepare, run, verify
from .registry import get, planners, register

__all__ = ["Param", "PlanRequest", "PlannerSpec", "Problem", "Result", "get", "planners", "prepare", "register", "run",
           "verify"]
