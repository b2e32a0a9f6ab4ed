"""Occupancy-grid planning, a task of its own: compiled A* / Dijkstra (`search`), mazes with a
guaranteed path (`mazes`), the size benchmark (`bench`) and the `planarmp grid` commands (`cli`).
It shares only errors, atomic output and figures with the rest of planarmp."""
from .algorithms import ALGORITHMS

__all__ = ["ALGORITHMS", "GridSearcher", "make_maze"]


def __getattr__(name: str):  # the compiled modules load on first use
    if name == "GridSearcher":
        from .search import GridSearcher
        return GridSearcher
    if name == "make_maze":
        from .mazes import make_maze
        return make_maze
    raise AttributeError(name)
