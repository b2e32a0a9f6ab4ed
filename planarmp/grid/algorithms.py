"""The grid search algorithms by name (no compiled code: the command line lists them)."""

ALGORITHMS = ("astar-manhattan", "astar-euclidean", "astar-octile", "dijkstra", "jps", "jps+")
#: the jump point searches: 8-connected only, given a grid or a prepared `jump_map.JumpPointMap`
JUMP = ("jps", "jps+")
