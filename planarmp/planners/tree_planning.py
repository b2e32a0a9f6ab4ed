"""The Python side of the compiled tree planners (`tree_kernels`): packing a robot and a scene for
the kernels, drawing the targets from the planner's seeded Generator, running the loops in
chunks against the time limit, and turning trees into paths."""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..jit.compiled import on_warm_up
from ..scenario.scene import Scene
from ..spaces.base import Robot
from ..spaces.body import kernel_body
from ..validity.primitives import PackedScene, pack_scene
from . import tree_kernels as _t

CHUNK = 256
#: initial node capacity of a tree's arrays (doubled when full, up to the node budget)
INITIAL = 1024


@dataclass
class TreeRun:
    """What a tree planner grew: success, the path (k, dim), the trees for plots, counters."""

    success: bool
    path: np.ndarray | None
    vertices: np.ndarray
    edges: np.ndarray
    iterations: int
    timed_out: bool
    state_checks: int
    motion_checks: int


class TreeKernel:
    """One robot in one scene, packed for the compiled RRT and RRT-Connect loops."""

    def __init__(self, robot: Robot, scene: Scene, eps: float | None = None, packed: PackedScene | None = None):
        self.robot, self.scene = robot, scene
        self.eps = float(eps if eps is not None else 1e-6 * scene.size)
        bounds, self.G, self.K, self.lo, self.hi = packed if packed is not None else pack_scene(scene)
        n = robot.dim
        if robot.body_kind == "segments":
            self.arm = True
            self.rb = (np.asarray(robot.base, float), np.asarray(robot.lengths, float),
                       np.asarray(robot.lever, float), np.ascontiguousarray(robot.lever_parts, float), bounds,
                       bool(robot.self_collision))
            kb = 3
        else:
            self.arm = False
            local = kernel_body(robot)
            self.rb = (local, bool(robot.walls_in_clearance), float(robot.rho), bounds)
            kb = len(local)
        self.W = (np.empty((n + 1, 2)), np.empty(n), np.empty((3, n)), np.empty((4096, 2)), np.empty((kb, 2)))
        self.ang = np.asarray(robot.angular, bool)
        self.w = np.asarray(robot.metric_weights, float)
        self.p = int(robot.metric_p)
        self.cnt = np.zeros(2, np.int64)
        #: a node's clearance row: the body's, then (arm) each link's, so covers start from them
        self.clear_width = 1 + n if self.arm else 1

    def clearance_cap(self, h: float) -> float:
        """The farthest any body point moves in one extension of metric length h, plus 2 eps:
        arm (weighted L1), the largest lever over its weight; car (L2 with heading weight rho),
        |dxy| + rho |dth| <= sqrt(2) times the metric."""
        if self.arm:
            f = float(np.max(self.rb[2] / self.w))
        else:
            f = float(np.hypot(1.0, self.rb[2] / self.w[2]))
        return h * f * (1.0 + 1e-9) + 2.0 * self.eps

    def _geo(self):
        return self.rb, self.G, self.K, self.lo, self.hi, self.eps

    def _tree(self, root: np.ndarray, capacity: int):
        Q = np.empty((capacity, self.robot.dim))
        parent = np.full(capacity, -1, np.int64)
        clear = np.empty((capacity, self.clear_width))
        Q[0] = root
        c = _t.clearance(self.rb, np.ascontiguousarray(root, float), self.G, self.K, self.lo, self.hi, self.W,
                         self.cnt, np.inf)
        _t.store_clearance(self.rb, c, self.W, clear[0])
        kd = _t.kd_arrays(capacity, self.robot.dim)
        _t.kd_append(kd, 0, Q[0])
        return Q, parent, clear, kd

    def _grow(self, tree, n: int, limit: int):
        """The tree's arrays with twice the capacity (at most `limit`); its k-d tree is rebuilt."""
        Q, parent, clear, _ = tree
        if n < len(Q) or len(Q) >= limit:
            return tree
        cap = min(2 * len(Q), limit)
        Q2, P2, C2 = np.empty((cap, Q.shape[1])), np.full(cap, -1, np.int64), np.empty((cap, clear.shape[1]))
        Q2[:n], P2[:n], C2[:n] = Q[:n], parent[:n], clear[:n]
        kd = _t.kd_arrays(cap, Q.shape[1])
        kd[0][:n] = np.arange(n)  # every node in the unindexed tail (`kd_append`): the loop's next
        kd[8][:, :n] = Q2[:n].T   # extension rebuilds the k-d tree over them
        return Q2, P2, C2, kd

    def rrt(self, start, goal, rng: np.random.Generator, *, step: float, tol: float, max_nodes: int,
            goal_bias: float, deadline: float) -> TreeRun:
        """RRT from start toward goal: extension `step`, goal bias, within `tol` of the goal join
        it with a certified motion."""
        n0 = self.cnt.copy()
        goal = np.ascontiguousarray(goal, float)
        tree = self._tree(start, min(INITIAL, max_nodes + 1))
        n, it, found, appended, timed_out = 1, 0, -1, False, False
        ccap = self.clearance_cap(step)
        bounds = self.scene.bounds
        while n < max_nodes and found < 0:
            if time.perf_counter() > deadline:
                timed_out = True
                break
            tree = self._grow(tree, n, max_nodes + 1)
            Q, parent, clear, kd = tree
            targets = self.robot.sample(rng, CHUNK, bounds)
            use_goal = rng.random(CHUNK) < goal_bias
            n, found, appended, k = _t.rrt_chunk(Q, parent, clear, n, kd, goal, targets, use_goal, step, ccap, tol,
                                                 max_nodes, *self._geo(), self.ang, self.w, self.p, self.W, self.cnt)
            it += k
        path = None
        if found >= 0:
            path = Q[_chain(parent, found)[::-1]]
            if appended:
                path = np.vstack([path, goal])
        d = self.cnt - n0
        return TreeRun(found >= 0, path, Q[:n].copy(), np.stack([parent[1:n], np.arange(1, n)], 1), it, timed_out,
                       int(d[0]), int(d[1]))

    def connect(self, start, goal, rng: np.random.Generator, *, step: float, max_nodes: int,
                deadline: float, sample=None) -> TreeRun:
        """RRT-Connect between start and goal with extension `step` and a node budget over both
        trees; `sample(rng, n)` draws its targets (default: uniform over the space)."""
        n0 = self.cnt.copy()
        ta = self._tree(start, min(INITIAL, max_nodes + 1))
        tb = self._tree(goal, min(INITIAL, max_nodes + 1))
        nA, nB, it, ia, ib, timed_out = 1, 1, 0, -1, -1, False
        ccap = self.clearance_cap(step)
        while nA + nB < max_nodes and ia < 0:
            if time.perf_counter() > deadline:
                timed_out = True
                break
            ta, tb = self._grow(ta, nA, max_nodes + 1), self._grow(tb, nB, max_nodes + 1)
            (QA, PA, CA, kdA), (QB, PB, CB, kdB) = ta, tb
            targets = self.robot.sample(rng, CHUNK, self.scene.bounds) if sample is None else sample(rng, CHUNK)
            nA, nB, ia, ib, k = _t.connect_chunk(QA, PA, CA, nA, kdA, QB, PB, CB, nB, kdB, targets, it, step, ccap,
                                                 max_nodes, *self._geo(), self.ang, self.w, self.p, self.W, self.cnt)
            it += k
        path = None
        if ia >= 0:
            pa, pb = QA[_chain(PA, ia)[::-1]], QB[_chain(PB, ib)]
            path = np.vstack([pa, pb[1:]])
        V = np.vstack([QA[:nA], QB[:nB]])
        E = np.vstack([np.stack([PA[1:nA], np.arange(1, nA)], 1), np.stack([PB[1:nB], np.arange(1, nB)], 1) + nA])
        d = self.cnt - n0
        return TreeRun(ia >= 0, path, V, E, it, timed_out, int(d[0]), int(d[1]))


    def _aox_tree(self, root: np.ndarray, capacity: int, cost):
        from .aox_kernels import AOXTree, rate_at
        dim = self.robot.dim
        T = AOXTree(np.empty((capacity, dim)), np.empty((dim, capacity)), np.zeros(capacity),
                    np.full(capacity, -1, np.int64), np.empty((capacity, self.clear_width)), np.empty(capacity),
                    np.empty(capacity))
        root = np.ascontiguousarray(root, float)
        T.Q[0], T.S[:, 0] = root, root
        c = _t.clearance(self.rb, root, self.G, self.K, self.lo, self.hi, self.W, self.cnt, np.inf)
        _t.store_clearance(self.rb, c, self.W, T.clear[0])
        T.rate[0] = rate_at(cost, c)
        return T

    @staticmethod
    def _aox_grow(T, n: int, limit: int):
        """T with twice the capacity (at most `limit`) once it is full."""
        cap = len(T.g)
        if n < cap or cap >= limit:
            return T
        new = min(2 * cap, limit)
        out = type(T)(np.empty((new, T.Q.shape[1])), np.empty((T.Q.shape[1], new)), np.zeros(new),
                      np.full(new, -1, np.int64), np.empty((new, T.clear.shape[1])), np.empty(new), np.empty(new))
        out.Q[:n], out.S[:, :n], out.g[:n], out.parent[:n] = T.Q[:n], T.S[:, :n], T.g[:n], T.parent[:n]
        out.clear[:n], out.rate[:n] = T.clear[:n], T.rate[:n]
        return out

    def aox(self, start, goal, rng: np.random.Generator, *, c_max: float, sample, step: float, max_nodes: int,
            deadline: float, cost=None) -> TreeRun:
        """One AORRTC search (`aox_kernels`): RRT-Connect in the cost-augmented space, succeeding
        only with a path cheaper than c_max; `sample(rng, n)` draws targets from the informed set;
        `cost`: the objective's `aox_kernels.Cost` (default: path length)."""
        from .aox_kernels import RESAMPLES, Cost, Geometry, Metric, aox_chunk
        cost = Cost(1.0, 0.0, 1.0, 1.0) if cost is None else cost
        n0 = self.cnt.copy()
        cap = min(INITIAL, max_nodes + 1)
        A, B = self._aox_tree(start, cap, cost), self._aox_tree(goal, cap, cost)
        geo = Geometry(self.rb, self.G, self.K, self.lo, self.hi, self.eps, self.W, self.cnt)
        m = Metric(self.ang, self.w, self.p)
        nA, nB, it, ia, ib, timed_out = 1, 1, 0, -1, -1, False
        ccap = self.clearance_cap(step)
        while nA + nB < max_nodes and ia < 0:
            if time.perf_counter() > deadline:
                timed_out = True
                break
            A, B = self._aox_grow(A, nA, max_nodes + 1), self._aox_grow(B, nB, max_nodes + 1)
            targets = sample(rng, CHUNK)
            u, ures = rng.random(CHUNK), rng.random((CHUNK, RESAMPLES))
            nA, nB, ia, ib, k = aox_chunk(A, nA, B, nB, targets, u, ures, it, float(c_max), step, ccap, max_nodes,
                                          geo, m, cost)
            it += k
        path = None
        if ia >= 0:
            path = np.vstack([A.Q[_chain(A.parent, ia)[::-1]], B.Q[_chain(B.parent, ib)][1:]])
        V = np.vstack([A.Q[:nA], B.Q[:nB]])
        E = np.vstack([np.stack([A.parent[1:nA], np.arange(1, nA)], 1),
                       np.stack([B.parent[1:nB], np.arange(1, nB)], 1) + nA])
        d = self.cnt - n0
        return TreeRun(ia >= 0, path, V, E, it, timed_out, int(d[0]), int(d[1]))


def _chain(parent: np.ndarray, i: int) -> list[int]:
    """Node i's chain of parents: i, its parent, ..., the root."""
    out = [int(i)]
    while parent[out[-1]] >= 0:
        out.append(int(parent[out[-1]]))
    return out


def warm_case(kind: str):
    """A tiny scene with a robot of `kind` ("arm" or "car") packed for the tree kernels, and a
    start and goal in it: what the tree planners' warm-up units run on."""
    from ..scenario.scene import Scene
    from ..spaces import Arm, Car
    scene = Scene.build(((0, 10), (0, 10)), [[(4, 4), (6, 4), (5, 6)]])
    robot, a, b = ((Arm([3.0, 3.0], base=(1.0, 1.0)), [0.1, 0.2], [0.3, 0.1]) if kind == "arm" else
                   (Car(1.0, 0.5), [2.0, 2.0, 0.0], [2.5, 2.0, 0.1]))
    return TreeKernel(robot, scene), np.array(a, float), np.array(b, float)


def _warm_tree(kind: str, op: str) -> None:
    tk, a, b = warm_case(kind)
    if op == "aox":
        def uniform(rng, n):
            return tk.robot.sample(rng, n, tk.scene.bounds)
        tk.aox(a, b, np.random.default_rng(0), c_max=10.0, sample=uniform, step=0.5, max_nodes=8, deadline=np.inf)
    elif op == "rrt":
        tk.rrt(a, b, np.random.default_rng(0), step=0.5, tol=0.1, max_nodes=8, goal_bias=0.5,
               deadline=np.inf)
    else:
        tk.connect(a, b, np.random.default_rng(0), step=0.5, max_nodes=8, deadline=np.inf)


@on_warm_up("trees.rrt", ("arm", "car"))
def _warm_rrt(kind: str) -> None:
    _warm_tree(kind, "rrt")


@on_warm_up("trees.connect", ("arm", "car"))
def _warm_connect(kind: str) -> None:
    _warm_tree(kind, "connect")


@on_warm_up("trees.aox", ("arm", "car"))
def _warm_aox(kind: str) -> None:
    _warm_tree(kind, "aox")
