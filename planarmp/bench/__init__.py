"""`planarmp bench`: compare any planners on any scenarios, one isolated process per trial.

The package is also callable, `planarmp.bench(scenarios, planners, ...)`: a sweep from Python,
its runs returned as a pandas DataFrame (`frame.bench`)."""
import sys
import types

from .command import add_bench_command


class _CallableModule(types.ModuleType):
    """This package, callable as `planarmp.bench(...)` (`frame.bench`)."""

    def __call__(self, *args, **kwargs):
        from .frame import bench
        return bench(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
__all__ = ["add_bench_command"]
