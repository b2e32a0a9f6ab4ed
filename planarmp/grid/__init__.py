"""Occupancy-grid planning, a task of its own: compiled A* / Dijkstra (`search`), mazes with a
guaranteed path (`mazes`), the size benchmark (`bench`) and the `planarmp grid` commands (`cli`).
It shares only errors, atomic output and figures with the rest of planarmp."""
from .mazes import make_maze
from .search import ALGORITHMS, GridSearcher

__all__ = ["ALGORITHMS", "GridSearcher", "make_maze"]
