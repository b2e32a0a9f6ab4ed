"""The `planarmp grid` commands' arguments (light: the searches are imported when they run)."""
from __future__ import annotations

from .._lazy import lazy_command
from .algorithms import ALGORITHMS

#: the largest maze side `grid bench` builds (8192^2 cells: about 3 GB of search buffers)
MAX_SIZE = 8192


def add_grid_commands(sub):
    g = sub.add_parser("grid", help="occupancy-grid search: plan one map, or benchmark over maze sizes")
    gs = g.add_subparsers(dest="grid_cmd", required=True, parser_class=type(g))
    p = gs.add_parser("plan", help="search one grid map")
    p.add_argument("--map", required=True, help=".npy (True/1 = blocked) or text (#, ., S, G)")
    p.add_argument("--algorithm", required=True, choices=ALGORITHMS)
    p.add_argument("--connectivity", type=int, default=4, choices=(4, 8))
    p.add_argument("--start")
    p.add_argument("--goal")
    p.add_argument("--json")
    p.add_argument("--plot")
    p.set_defaults(fn=lazy_command("planarmp.grid.cli", "cmd_grid_plan"))
    b = gs.add_parser("bench", help="A* and Dijkstra over maze sizes, medians over maze seeds")
    b.add_argument("--sizes", default="10,20,40,80,160,320,640")
    b.add_argument("--kind", default="seed")
    b.add_argument("--connectivity", type=int, default=4, choices=(4, 8))
    b.add_argument("--seeds", type=int, default=10)
    b.add_argument("--repeats", type=int, default=5)
    b.add_argument("--algorithms", default="astar-manhattan,astar-euclidean,dijkstra")
    b.add_argument("--out", required=True)
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(fn=lazy_command("planarmp.grid.cli", "cmd_grid_bench"))
