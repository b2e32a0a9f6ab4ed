"""Probabilistic roadmap, hand-written and batched: any robot with a geometric space.

Plan/query split: `Roadmap.build` samples `samples` collision-free milestones in batches,
links each to its `neighbors` nearest under the robot's metric (a periodic cKDTree for
angles), and certifies all candidate edges in batched calls; `Roadmap.query` joins a start and
a goal to the roadmap with checked edges and returns the shortest path (Dijkstra);
`Roadmap.grow` adds milestones and checks only the edges that touch them (the planner doubles
N this way until the query is answered).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..jit.compiled import on_warm_up
from .base import Param, Problem, Result
from .registry import register


class BudgetExceeded(Exception):
    pass


@dataclass
class Roadmap:
    robot: object
    checker: object
    bounds: tuple
    V: np.ndarray  # (n, dim) milestones
    E: np.ndarray  # (e, 2) certified edges
    W: np.ndarray  # (e,) edge lengths in the robot's metric
    k: int
    samples_drawn: int = 0

    @classmethod
    def build(cls, robot, checker, bounds, samples: int, neighbors: int, rng: np.random.Generator,
              deadline: float = float("inf"), edge_batch: int = 4096) -> "Roadmap":
        V, drawn = sample_free(robot, checker, bounds, samples, rng, deadline)
        return cls.from_milestones(robot, checker, bounds, V, neighbors, deadline, edge_batch, drawn)

    @classmethod
    def from_milestones(cls, robot, checker, bounds, V: np.ndarray, neighbors: int,
                        deadline: float = float("inf"), edge_batch: int = 4096, drawn: int = 0) -> "Roadmap":
        """The roadmap of the given free milestones: each linked to its K nearest, every
        candidate edge certified."""
        pairs = _candidate_pairs(robot, V, bounds, neighbors, deadline)
        E = pairs[_certify(checker, V, pairs, deadline, edge_batch)]
        return cls(robot, checker, bounds, V, E, robot.distance(V[E[:, 0]], V[E[:, 1]]), neighbors, drawn)

    def grow(self, more: int, rng: np.random.Generator, deadline: float = float("inf"),
             edge_batch: int = 4096) -> "Roadmap":
        """This roadmap with `more` free milestones added, incrementally: the K-nearest pairs of
        all milestones are formed again, and only those with a new end are certified (a pair of
        two old milestones that is among the K nearest now was among them before, so it is
        known).  The result holds every edge of `from_milestones` over the same milestones, and
        the old edges that new milestones pushed out of the K nearest as well."""
        Vn, drawn = sample_free(self.robot, self.checker, self.bounds, more, rng, deadline)
        V = np.vstack([self.V, Vn])
        pairs = _candidate_pairs(self.robot, V, self.bounds, self.k, deadline)
        pairs = pairs[pairs.max(1) >= len(self.V)]
        Enew = pairs[_certify(self.checker, V, pairs, deadline, edge_batch)]
        E = np.vstack([self.E, Enew])
        W = np.concatenate([self.W, self.robot.distance(V[Enew[:, 0]], V[Enew[:, 1]])])
        return Roadmap(self.robot, self.checker, self.bounds, V, E, W, self.k, self.samples_drawn + drawn)

    @property
    def components(self) -> np.ndarray:
        n = len(self.V)
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        G = coo_matrix((np.ones(len(self.E)), (self.E[:, 0], self.E[:, 1])), shape=(n, n))
        return connected_components(G, directed=False)[1]

    def _connect(self, q: np.ndarray, into: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Certified edges from q to its k nearest milestones (into: from them to q):
        (milestone indices, lengths)."""
        Q = np.repeat(q[None], len(self.V), 0)
        d = self.robot.distance(self.V, Q) if into else self.robot.distance(Q, self.V)
        idx = np.argsort(d, kind="stable")[:self.k]
        Qk = np.repeat(q[None], len(idx), 0)
        ok = self.checker.motions_valid(self.V[idx], Qk) if into else self.checker.motions_valid(Qk, self.V[idx])
        return idx[ok], d[idx][ok]

    def query(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """Shortest roadmap path start -> goal as states (k, dim), or None if not connected."""
        n = len(self.V)
        s, g = n, n + 1
        si, sd = self._connect(start)
        gi, gd = self._connect(goal, into=True)
        I = [self.E[:, 0], np.full(len(si), s), gi]
        J = [self.E[:, 1], si, np.full(len(gi), g)]
        W = [self.W, sd, gd]
        if self.checker.motion_valid(start, goal):
            I.append(np.array([s])); J.append(np.array([g])); W.append(np.array([self.robot.distance(start, goal)]))
        return shortest_path(np.vstack([self.V, start, goal]), np.concatenate(I), np.concatenate(J),
                             np.concatenate(W), s, g, directed=directed(self.robot))

    def graph(self) -> dict[str, np.ndarray]:
        return {"vertices": self.V, "edges": self.E}


#: candidates per milestone, as a multiple of K, among which a car-like car's K nearest by
#: curve length are chosen (the k-d tree's metric ignores the curves)
CURVE_CANDIDATES = 5


def _curve_neighbours(robot, V, tree, X, p, K, deadline: float = float("inf")) -> np.ndarray:
    """Directed pairs (i, j) for a car-like car: for each milestone its K nearest successors
    and K nearest predecessors by curve length, chosen among its CURVE_CANDIDATES x K nearest
    by the k-d tree's (x, y, rho heading) distance."""
    n = len(V)
    nb = _knn(tree, X, min(CURVE_CANDIDATES * K + 1, n), p, deadline)
    I = np.repeat(np.arange(n), nb.shape[1])
    J = nb.ravel()
    keep = (I != J) & (J < n)
    I, J = I[keep], J[keep]
    out_d, in_d = np.empty(len(I)), np.empty(len(I))
    step = 20_000  # curve lengths in chunks (~0.1 s each), the time limit looked at between them
    for s in range(0, len(I), step):
        if time.perf_counter() > deadline:
            raise BudgetExceeded(f"time limit reached while measuring roadmap curves ({s} of {len(I)} pairs)")
        a, b = I[s:s + step], J[s:s + step]
        out_d[s:s + step] = robot.distance(V[a], V[b])  # i -> j
        in_d[s:s + step] = robot.distance(V[b], V[a])   # j -> i
    chosen = []
    for d, a, b in ((out_d, I, J), (in_d, J, I)):
        order = np.lexsort((d, I))  # by milestone i, then by length
        rank = np.arange(len(order)) - np.searchsorted(I[order], I[order])
        pick = order[rank < K]
        chosen.append(np.stack([a[pick], b[pick]], 1))
    return np.unique(np.vstack(chosen), axis=0)


def _knn(tree, X, k: int, p, deadline: float, chunk: int = 2048) -> np.ndarray:
    """Indices (n, k) of each point's k nearest in the tree, queried in chunks so that the time
    limit is looked at between them (in 8 dimensions 32,000 points take seconds)."""
    out = np.empty((len(X), k), np.int64)
    for i in range(0, len(X), chunk):
        if time.perf_counter() > deadline:
            raise BudgetExceeded(f"time limit reached while finding roadmap neighbours ({i} of {len(X)})")
        _, nb = tree.query(X[i:i + chunk], k=k, p=p)
        out[i:i + chunk] = np.asarray(nb).reshape(-1, k)
    return out


def _candidate_pairs(robot, V: np.ndarray, bounds, K: int, deadline: float = float("inf")) -> np.ndarray:
    """Pairs (i, j) to link: each milestone's K nearest under the robot's metric (unordered,
    i < j), or for a car-like car the directed pairs of `_curve_neighbours`."""
    X, box, p = robot.kdtree_coords(V, bounds)
    from scipy.spatial import cKDTree
    tree = cKDTree(X, boxsize=box)
    if directed(robot):
        return _curve_neighbours(robot, V, tree, X, p, K, deadline)
    nb = _knn(tree, X, min(K + 1, len(V)), p, deadline)
    I = np.repeat(np.arange(len(V)), nb.shape[1])
    J = nb.ravel()
    keep = (I != J) & (J < len(V))
    return np.unique(np.sort(np.stack([I[keep], J[keep]], 1), axis=1), axis=0).reshape(-1, 2)


def _certify(checker, V: np.ndarray, pairs: np.ndarray, deadline: float, edge_batch: int) -> np.ndarray:
    """Which motions V[i] -> V[j] of the pairs are free, checked in batched calls."""
    ok = np.zeros(len(pairs), bool)
    i, batch = 0, min(edge_batch, 256)
    while i < len(pairs):
        if time.perf_counter() > deadline:
            raise BudgetExceeded(f"time limit reached while checking roadmap edges ({i} of {len(pairs)})")
        P = pairs[i:i + batch]
        t0 = time.perf_counter()
        ok[i:i + batch] = checker.motions_valid(V[P[:, 0]], V[P[:, 1]])
        i += len(P)
        # batches of about a tenth of a second: large enough to amortise the call, small
        # enough that the time limit is looked at often (a hard edge may cost milliseconds)
        per_edge = (time.perf_counter() - t0) / max(len(P), 1)
        batch = int(min(edge_batch, max(16, 0.1 / max(per_edge, 1e-9))))
    return ok


def directed(robot) -> bool:
    """Whether a motion a -> b says nothing about b -> a: a car-like car's curves (Dubins cannot
    reverse them at all; a Reeds-Shepp tie may pick another word) make the roadmap directed."""
    return getattr(robot, "curve_kind", None) is not None


def shortest_path(V: np.ndarray, I, J, W, s: int, g: int, directed: bool = False) -> np.ndarray | None:
    """Dijkstra over the graph (I[k] -> J[k], W[k]; both ways unless directed) on vertices V:
    states s -> g, or None."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    G = coo_matrix((np.maximum(W, 1e-12), (I, J)), shape=(len(V), len(V))).tocsr()
    dist, pred = dijkstra(G, directed=directed, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    chain = [g]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    return V[chain[::-1]]


@on_warm_up("roadmap")
def _warm_up(kind: str) -> None:
    """scipy's k-d tree and sparse graphs imported and run once on a five-vertex chain, before any
    timer: their first import takes 0.2-0.5 s."""
    from scipy.spatial import cKDTree
    X = np.arange(10.0).reshape(5, 2)
    cKDTree(X).query(X, k=2)
    shortest_path(X, np.arange(4), np.arange(1, 5), np.ones(4), 0, 4)
    _ = Roadmap(None, None, None, X, np.stack([np.arange(4), np.arange(1, 5)], 1), np.ones(4), 1).components


def sample_free(robot, checker, bounds, n: int, rng: np.random.Generator,
                deadline: float = float("inf")) -> tuple[np.ndarray, int]:
    """n collision-free configurations (and how many were drawn), sampled in batches sized by
    the observed free fraction."""
    got, drawn, batch = [], 0, max(256, 2 * n)
    count = 0
    while count < n:
        if time.perf_counter() > deadline:
            raise BudgetExceeded(f"time limit reached after {count} of {n} free samples")
        Q = robot.sample(rng, batch, bounds)
        F = Q[checker.valid_mask(Q)]
        drawn += batch
        got.append(F)
        count += len(F)
        rate = max(count / drawn, 1e-4)
        batch = int(min(200000, max(256, 1.2 * (n - count) / rate)))
    return np.concatenate(got)[:n], drawn


def default_neighbors(robot) -> int:
    """K when the user gives none: max(15, 4 x dim).  15 is the course report's K for its 4-link arm; in
    higher dimensions a roadmap of fixed K falls apart into components (measured on an 8-link
    arm among pillars: 18/20 runs connect with K = 15, 20/20 with K = 30)."""
    return max(15, 4 * int(robot.dim))


#: the most candidate edges (milestones x neighbours) one roadmap may hold: ~1 GB of edge arrays
MAX_CANDIDATE_EDGES = 20_000_000

#: the roadmap parameters both PRMs (`prm`, `ompl:PRM`) declare
SAMPLES = Param("samples", int, 1000, "number of collision-free milestones (N); with grow, the first roadmap's",
                lo=1, hi=1_000_000)
NEIGHBORS = Param("neighbors", int, 0, "nearest neighbours linked per milestone (K; 0: max(15, 4 x the "
                                       "configuration space dimension): the course report's 15 up to 3 joints, "
                                       "more for more", lo=0, hi=1000)


def roadmap_neighbors(planner: str, robot, samples: int, neighbors: int) -> int:
    """K for a roadmap of `samples` milestones (0: `default_neighbors`); a one-line PlannerError
    when N x K candidate edges exceed the memory budget MAX_CANDIDATE_EDGES."""
    neighbors = neighbors or default_neighbors(robot)
    if samples * neighbors > MAX_CANDIDATE_EDGES:
        from ..errors import PlannerError
        raise PlannerError(f"{planner}: samples x neighbors = {samples * neighbors:g} candidate edges exceeds "
                           f"{MAX_CANDIDATE_EDGES:g} (memory); use fewer samples or neighbors")
    return neighbors


@register("prm", ("arm", "car", "carlike"), (
    SAMPLES,
    NEIGHBORS,
    Param("grow", bool, True, "when the roadmap does not connect start and goal, double N (new milestones "
                              "added to the roadmap, their edges checked) until it does or the time limit "
                              "is reached")),
    "hand-written batched PRM: N free milestones, K nearest neighbours under the robot's metric, "
    "certified batched edge checks, Dijkstra query", kernels=("roadmap",))
def solve_prm(problem: Problem, *, time_limit: float, seed: int, samples: int, neighbors: int, grow: bool) -> Result:
    neighbors = roadmap_neighbors("prm", problem.robot, samples, neighbors)
    deadline = time.perf_counter() + time_limit
    n, rounds, rm = samples, 0, None
    rng = np.random.default_rng(seed)
    while True:
        rounds += 1
        try:
            if rm is None:
                rm = Roadmap.build(problem.robot, problem.checker, problem.scene.bounds, n, neighbors, rng, deadline)
            else:  # doubled incrementally: only the new milestones' edges are checked
                rm = rm.grow(n - len(rm.V), rng, deadline)
        except BudgetExceeded as exc:
            return Result.failure("prm", str(exc) + (f" (round {rounds}, N={n})" if rounds > 1 else ""))
        path = rm.query(problem.start, problem.goal.state)
        stats = {"nodes": len(rm.V), "edges": len(rm.E), "samples_drawn": int(rm.samples_drawn),
                 "components": int(rm.components.max() + 1) if len(rm.V) else 0, "rounds": rounds}
        if path is not None:
            return Result(planner="prm", success=True, states=path, stats=stats, graph=rm.graph())
        if not grow or time.perf_counter() > deadline or 2 * n * neighbors > MAX_CANDIDATE_EDGES:
            return Result.failure("prm", "the roadmap does not connect start and goal "
                                  f"({stats['components']} components, N={n}); try more samples or neighbors",
                                  stats=stats, graph=rm.graph())
        n *= 2
