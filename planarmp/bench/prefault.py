"""Copy-on-write pre-faulting for trials forked from the bench's fork server (Linux 5.14+).

A forked process shares its parent's memory until it writes to it; each first write then costs
a page fault and a page copy, and each first read of a file-backed page a fault.  Over a
sub-millisecond query that is most of the time (a car RRT forked cold: ~2 ms against ~0.8 ms in
a warm process).  `prefault()` takes the child's own copy of every resident private writable
mapping and maps the resident read-only ones, before the trial's clock starts: the timed run
then pays what it would in a warm process, minus warm caches, on every side alike, and the
planner itself never runs untimed (so OMPL's RNG is seeded by the timed run, unlike
`--warm-run`).  Costs ~0.1 s a trial, outside the timer.  PLANARMP_BENCH_PREFAULT=0 turns it off.
"""
from __future__ import annotations

import ctypes
import os
import sys

_MADV_POPULATE_READ, _MADV_POPULATE_WRITE = 22, 23
#: a mapping is populated only when mostly resident (populating allocates its absent pages too)
_MIN_RESIDENT = 0.5
#: and only up to this size [bytes]
_MAX_MAPPING = 512 << 20


def enabled() -> bool:
    return sys.platform.startswith("linux") and os.environ.get("PLANARMP_BENCH_PREFAULT", "1") != "0"


def prefault() -> int:
    """Populate this process's resident mappings; returns the bytes populated (0 where the
    kernel or the platform cannot)."""
    if not enabled():
        return 0
    try:
        madvise = ctypes.CDLL(None, use_errno=True).madvise
        madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
        with open("/proc/self/smaps") as f:
            lines = f.readlines()
    except (OSError, AttributeError):
        return 0
    done, cur = 0, None
    for line in lines:
        parts = line.split()
        if len(parts) >= 5 and "-" in parts[0] and ":" in parts[3]:  # a mapping's header line
            lo, hi = (int(x, 16) for x in parts[0].split("-"))
            perms = parts[1]
            advice = _MADV_POPULATE_WRITE if perms.startswith("rw") and perms[3] == "p" else \
                _MADV_POPULATE_READ if perms[0] == "r" else None
            special = len(parts) >= 6 and parts[5] in ("[vvar]", "[vsyscall]", "[vdso]", "[vvar_vclock]")
            cur = None if advice is None or special else (lo, hi, advice)
        elif cur is not None and parts[0] == "Rss:":
            lo, hi, advice = cur
            size, rss = hi - lo, int(parts[1]) * 1024
            if 0 < rss and rss >= _MIN_RESIDENT * size and size <= _MAX_MAPPING:
                if madvise(lo, size, advice) == 0:
                    done += size
            cur = None
    return done
