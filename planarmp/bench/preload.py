"""Imported once by the benchmark's fork server: loads planarmp, OMPL and the compiled (numba)
kernels that the sweep's trials use (`PLANARMP_WARM_UNITS`, set by `trial.start_server`), so
that each forked trial starts warm.  No planner runs here: OMPL's process-global RNG is never
touched, so every trial still seeds it itself."""
import os

from ..jit.compiled import warm_up
from ..planners.registry import planners
from ..scenario.scene import load_scenario  # noqa: F401  (loaded once, before the fork)

planners()
_units = [tuple(u.split(":", 1)) for u in os.environ.get("PLANARMP_WARM_UNITS", "").split(",") if ":" in u]
try:
    warm_up(_units)
except Exception:  # warming up is best effort: a trial compiles what it needs (outside its timer) anyway
    pass
