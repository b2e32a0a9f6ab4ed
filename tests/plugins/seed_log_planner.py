"""rrt-connect that logs (pid, seed) of every call to the file named by SEED_LOG, for the bench's
seeding tests (loaded through PLANARMP_PLUGINS)."""
import os

from planarmp.planners.registry import register
from planarmp.planners.rrt import solve_rrt_connect


@register("test:logged", ("arm",), description="rrt-connect that logs its seeds")
def _logged(problem, *, time_limit, seed):
    with open(os.environ["SEED_LOG"], "a") as f:
        f.write(f"{os.getpid()} {seed}\n")
    return solve_rrt_connect(problem, time_limit=time_limit, seed=seed, max_nodes=200000, step_deg=0.0, step=0.0)
