"""Commands whose implementation is imported only when they run, so that `planarmp --help`
and the listing commands start in a fraction of a second."""
from __future__ import annotations

import importlib
from typing import Callable


def lazy_command(module: str, name: str) -> Callable:
    """A command function that imports `module` and calls its `name` when first run."""
    def run(args):
        return getattr(importlib.import_module(module), name)(args)
    run.__qualname__ = f"{module}.{name}"
    return run


class _LazyModule:
    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr: str):
        return getattr(importlib.import_module(self._name), attr)


def lazy_module(name: str):
    """A stand-in for module `name` that imports it at the first attribute read."""
    return _LazyModule(name)
