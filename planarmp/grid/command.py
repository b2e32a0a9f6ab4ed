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
    p.add_argument("--map", required=True, help=".npy (True/1 = blocked), a MovingAI .map, or text (#, ., S, G)")
    p.add_argument("--algorithm", required=True, choices=ALGORITHMS)
    p.add_argument("--connectivity", type=int, default=4, choices=(4, 8))
    p.add_argument("--start", help="R,C (row, column); for a .map: X,Y in MovingAI's coordinates (column, row)")
    p.add_argument("--goal", help="as --start")
    p.add_argument("--json")
    p.add_argument("--plot")
    p.set_defaults(fn=lazy_command("planarmp.grid.cli", "cmd_grid_plan"))
    m = gs.add_parser("maze", help="write a map: the course report's mazes (kind seed), or MovingAI's kinds "
                                   "(maze:W, rooms:S, random:P)")
    m.add_argument("--size", type=int, required=True, help="cells per side")
    m.add_argument("--kind", default="seed", help="seed, perfect, braided, density:P, or maze:W, rooms:S, random:P")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--out", required=True, help="X.map (MovingAI), X.npy or X.txt")
    m.add_argument("--problems", type=int, default=0,
                   help="also write X.map.scen: this many random problems with their optimal lengths (.map only)")
    m.set_defaults(fn=lazy_command("planarmp.grid.cli", "cmd_grid_maze"))
    b = gs.add_parser("bench", help="A* and Dijkstra over maze sizes, or every problem of MovingAI scenarios")
    b.add_argument("--sizes", default="10,20,40,80,160,320,640")
    b.add_argument("--kind", default="seed")
    b.add_argument("--connectivity", type=int, default=4, choices=(4, 8))
    b.add_argument("--seeds", type=int, default=10)
    b.add_argument("--repeats", type=int, default=5)
    b.add_argument("--algorithms", default=None,
                   help="comma-separated (default: astar-manhattan,astar-euclidean,dijkstra; with --scen: "
                        "astar-octile,dijkstra,jps,jps+)")
    b.add_argument("--scen", action="append", metavar="X.map.scen",
                   help="run a MovingAI scenario (repeatable): every problem, costs checked against its optima")
    b.add_argument("--map", dest="scen_map", metavar="X.map", help="the scenario's map (default: beside it)")
    b.add_argument("--out", required=True, help="output directory")
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(fn=lazy_command("planarmp.grid.cli", "cmd_grid_bench"))
