"""The CPU target planarmp's kernels are compiled for, fixed before numba is imported.

numba reads `NUMBA_CPU_NAME` / `NUMBA_CPU_FEATURES` once, when it is imported, so this module is
imported by the package itself.  On an x86-64 Linux machine with the `x86-64-v2` instructions,
kernels are built for that portable target rather than for this exact CPU: the same machine code
then serves every such machine (kernels shipped in a wheel, one cache for a cluster), and the
results of a seed do not depend on which CPU ran them.  Elsewhere, or when the user chose a
target or imported numba first, kernels are built for the host.
"""
from __future__ import annotations

import os
import sys

#: the portable CPU target kernels are compiled for where the host supports it
PORTABLE_CPU = "x86-64-v2"
#: /proc/cpuinfo flags x86-64-v2 requires (cx16, lahf/sahf, popcnt, SSE3, SSSE3, SSE4.1, SSE4.2)
V2_FLAGS = frozenset({"cx16", "lahf_lm", "popcnt", "pni", "ssse3", "sse4_1", "sse4_2"})


def host_runs_portable() -> bool:
    """True on x86-64 Linux when /proc/cpuinfo lists every x86-64-v2 flag."""
    if not sys.platform.startswith("linux") or os.uname().machine.lower() not in ("x86_64", "amd64"):
        return False
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return V2_FLAGS <= set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return False


def pin() -> str | None:
    """Point numba at the portable target; return its name, or None where kernels are built for
    the host."""
    chosen = os.environ.get("NUMBA_CPU_NAME")
    if chosen:
        return chosen if chosen == PORTABLE_CPU and os.environ.get("NUMBA_CPU_FEATURES") == "" else None
    if "numba" in sys.modules or not host_runs_portable():
        return None
    os.environ["NUMBA_CPU_NAME"] = PORTABLE_CPU
    os.environ["NUMBA_CPU_FEATURES"] = ""  # the target's own features, not this CPU's
    return PORTABLE_CPU


TARGET = pin()
