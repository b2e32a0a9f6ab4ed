"""Validity checkers: batch (compiled, many states a call), single-state (compiled, OMPL's
callbacks), FCL (a cross-check) and a numpy reference.  Imported on first use, so that loading
a scenario never loads compiled code."""

__all__ = ["StateChecker", "BatchChecker"]


def __getattr__(name: str):
    if name == "BatchChecker":
        from .batch import BatchChecker
        return BatchChecker
    if name == "StateChecker":
        from .state import StateChecker
        return StateChecker
    raise AttributeError(name)
