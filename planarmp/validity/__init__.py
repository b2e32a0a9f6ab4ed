"""Validity checkers: batch (compiled, many states a call), single-state (compiled, OMPL's
callbacks), FCL (a cross-check) and a numpy reference.  Imported on first use, so that loading
a scenario never loads compiled code."""

__all__ = ["CompiledChecker", "NumpyChecker"]


def __getattr__(name: str):
    if name == "NumpyChecker":
        from .batch import NumpyChecker
        return NumpyChecker
    if name == "CompiledChecker":
        from .single import CompiledChecker
        return CompiledChecker
    raise AttributeError(name)
