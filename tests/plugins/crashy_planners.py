"""Planners that crash, hang, raise and exit, for the isolation tests of bench and serve (loaded
through PLANARMP_PLUGINS, see `conftest.plugin_env`)."""
import os
import signal
import time

from planarmp.planners.base import Result
from planarmp.planners.registry import register


@register("test:sigkill", ("arm",), description="kills its own process")
def _sigkill(problem, *, time_limit, seed):
    os.kill(os.getpid(), signal.SIGKILL)

@register("test:hang", ("arm",), description="ignores its time limit")
def _hang(problem, *, time_limit, seed):
    time.sleep(600)

@register("test:raise", ("arm",), description="raises")
def _raise(problem, *, time_limit, seed):
    raise RuntimeError("boom")

@register("test:exit", ("arm",), description="exits with status 3")
def _exit(problem, *, time_limit, seed):
    os._exit(3)

@register("test:spin", ("arm",), description="spins and never returns, like a C++ loop that ignores its "
          "limit; declared uninterruptible", interruptible=False)
def _spin(problem, *, time_limit, seed):
    while True:
        pass

@register("test:slow", ("arm",), description="sleeps 30 s, then fails")
def _slow(problem, *, time_limit, seed):
    time.sleep(30)
    return Result.failure("test:slow", "slept")
