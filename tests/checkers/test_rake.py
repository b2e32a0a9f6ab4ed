"""The rake certificate (`validity/rake_kernels.py`) on random arm scenes: a motion it certifies
is free by an independent dense check (numpy geometry, not the compiled kernels), a motion it
finds in contact is one the bisection cover rejects too, and on most motions both agree."""
from __future__ import annotations

import numpy as np
import pytest

from planarmp.errors import ScenarioError
from planarmp.scenario.scene import parse_scenario
from planarmp.validity import BatchChecker
from planarmp.validity.kernels import MAX_EVALS
from planarmp.validity.rake_kernels import arm_rake_motions
from planarmp.validity.reference import ReferenceChecker

MOTIONS = 600  # per scene (benchmarks/microseconds.py runs 10,000)


def _random_scene(seed: int):
    """A 4-link arm (self-collision on in odd seeds) among five random triangles and quads (drawn
    again while they block the straight start and goal)."""
    rng = np.random.default_rng(seed)
    for _ in range(100):
        try:
            return _scene_from(rng, seed)
        except ScenarioError:
            continue
    raise AssertionError("no random scene left the start free")


def _scene_from(rng, seed: int):
    obstacles = []
    for k in range(5):
        c = rng.uniform(15, 85, 2)
        n = 3 + k % 2
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        P = c + rng.uniform(4, 12) * np.c_[np.cos(ang), np.sin(ang)]
        obstacles.append("[[obstacle]]\nvertices = [" + ", ".join(f"[{x:.4f}, {y:.4f}]" for x, y in P) + "]\n")
    text = f"""format = 1
name = "rake-{seed}"
[workspace]
bounds = [[0, 100], [0, 100]]
{''.join(obstacles)}
[robot]
type = "arm"
base = [50, 50]
link_lengths = [16, 13, 10, 8]
self_collision = {str(seed % 2 == 1).lower()}
[start]
joints_deg = [0, 0, 0, 0]
[[goal]]
joints_deg = [0, 0, 0, 0]
"""
    return parse_scenario(text, f"rake-{seed}")


def _free_motions(sc, rng, n):
    robot, chk = sc.robot, BatchChecker(sc.robot, sc.scene)
    A = robot.sample(rng, 20 * n, sc.scene.bounds)
    B = robot.normalize(A + rng.uniform(0.05, 1.0, (len(A), 1)) * robot.difference(A, robot.sample(rng, len(A),
                                                                                                sc.scene.bounds)))
    ok = chk.valid_mask(A) & chk.valid_mask(B)
    return np.ascontiguousarray(A[ok][:n]), np.ascontiguousarray(B[ok][:n]), chk


def _rake(sc, chk, A, B):
    r, ob = sc.robot, chk.obstacles
    out, cnt = np.empty(len(A), bool), np.zeros(2, np.int64)
    arm_rake_motions(A, B, r.base, r.lengths, r.self_collision, chk._bounds, chk._G, ob.K, ob.lo, ob.hi,
                     np.ascontiguousarray(r.lever_parts, float), chk.eps, MAX_EVALS, out, cnt)
    return out


def _dense_free(sc, A, B, step):
    """Every state at most `step` of body travel apart along each motion, by numpy geometry."""
    robot, ref = sc.robot, ReferenceChecker(sc.robot, sc.scene)
    k = np.maximum(2, np.ceil(robot.sweep_bound(A, B) / step).astype(int) + 1)
    e = np.repeat(np.arange(len(A)), k)
    t = np.concatenate([np.linspace(0.0, 1.0, n) for n in k])
    bad = ~ref.valid_mask(robot.interpolate(A[e], B[e], t))
    return np.bincount(e[bad], minlength=len(A)) == 0


@pytest.mark.parametrize("seed", range(5))
def test_rake_never_certifies_a_colliding_motion(seed):
    sc = _random_scene(seed)
    A, B, chk = _free_motions(sc, np.random.default_rng(100 + seed), MOTIONS)
    assert len(A) == MOTIONS
    rake = _rake(sc, chk, A, B)
    cover = chk.motions_valid(A, B)
    certified = np.flatnonzero(rake)
    dense = _dense_free(sc, A[certified], B[certified], 2e-3 * sc.scene.size)
    assert dense.all(), "the rake certified a motion the dense check finds colliding"
    assert np.mean(rake == cover) > 0.98  # both exact up to eps: they disagree only at budget or eps edges
    assert 0.1 < rake.mean() < 0.95  # the scenes hold free and blocked motions alike
