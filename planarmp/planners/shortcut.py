"""Random shortcutting for geometric paths: every shortcut is a certified motion check."""
from __future__ import annotations

import numpy as np

from .base import Problem


def shortcut(problem: Problem, Q: np.ndarray, rng: np.random.Generator, rounds: int = 60,
             batch: int = 32, cost=None) -> np.ndarray:
    """Shorten path Q (k, dim) by replacing sub-paths i..j with the straight motion i -> j.

    Each round proposes `batch` random pairs at once, checks them in one batched call, and
    applies the valid non-overlapping ones that save the most length.  A final greedy pass
    tries to jump from each state to the farthest state it sees directly.  `cost(A, B)`: the
    cost of straight motions A[i] -> B[i] to lower instead of their length (an objective's);
    then a shortcut is taken only where it is cheaper, and the greedy pass is left out.
    """
    robot, chk = problem.robot, problem.checker
    Q = np.asarray(Q, float)
    motion_cost = robot.distance if cost is None else cost
    for _ in range(rounds):
        k = len(Q)
        if k < 3:
            break
        i = rng.integers(0, k - 2, batch)
        j = rng.integers(i + 2, k)
        seg = motion_cost(Q[:-1], Q[1:])
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        gain = cum[j] - cum[i] - motion_cost(Q[i], Q[j])
        good = gain > 1e-9
        i, j, gain = i[good], j[good], gain[good]
        if not len(i):
            continue
        ok = chk.motions_valid(Q[i], Q[j])
        i, j, gain = i[ok], j[ok], gain[ok]
        if not len(i):
            continue
        used = np.zeros(k, bool)
        drop = np.zeros(k, bool)
        for a in np.argsort(-gain):
            if used[i[a]:j[a] + 1].any():
                continue
            used[i[a]:j[a] + 1] = True
            drop[i[a] + 1:j[a]] = True
        Q = Q[~drop]
    if cost is not None:
        return Q
    # greedy pass from the start
    out = [0]
    k = len(Q)
    while out[-1] < k - 1:
        a = out[-1]
        cand = np.arange(k - 1, a, -1)
        ok = chk.motions_valid(np.repeat(Q[a:a + 1], len(cand), 0), Q[cand])
        out.append(int(cand[np.argmax(ok)]) if ok.any() else a + 1)
    return Q[out]


def thin(problem: Problem, Q: np.ndarray) -> np.ndarray:
    """Drop states of a long, finely stepped path while keeping every kept motion certified:
    from each kept state jump as far ahead as a doubling-then-bisecting search finds a valid
    straight motion (O(k log k) checks instead of O(k^2))."""
    chk = problem.checker
    Q = np.asarray(Q, float)
    k = len(Q)
    out = [0]
    while out[-1] < k - 1:
        a = out[-1]
        good, jump = a + 1, 1
        while a + 2 * jump < k and chk.motion_valid(Q[a], Q[a + 2 * jump]):
            jump *= 2
            good = a + jump
        lo, hi = good, min(k - 1, a + 2 * jump)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if chk.motion_valid(Q[a], Q[mid]):
                lo = mid
            else:
                hi = mid
        if hi != lo and chk.motion_valid(Q[a], Q[hi]):
            lo = hi
        out.append(lo)
    return Q[out]


def perturb(problem: Problem, Q: np.ndarray, rng: np.random.Generator, scale: float, rounds: int = 40,
            batch: int = 32) -> np.ndarray:
    """Shorten path Q by moving its interior states: each round proposes `batch` random moves of
    random interior states (Gaussian, `scale` in the robot's metric units, shrinking over the
    rounds), keeps those that shorten the two motions meeting at the state, checks both motions
    of each in one batched call and applies the best valid ones that touch no common motion.
    Shortcutting only joins states the path already has; this moves them, e.g. a car's poses
    between cusps, towards a shorter manoeuvre."""
    robot, chk = problem.robot, problem.checker
    Q = np.array(Q, float)
    dim = Q.shape[1]
    for r in range(rounds):
        k = len(Q)
        if k < 3:
            break
        s = scale * (1.0 - r / rounds) + 1e-3 * scale
        i = rng.integers(1, k - 1, batch)
        step = rng.normal(0.0, s, (batch, dim))
        if robot.kind in ("car", "carlike"):
            step[:, 2] /= max(robot.length, 1e-9)  # heading in radians: a body-length lever
        C = Q[i] + step
        C = robot.normalize(C)
        old = robot.distance(Q[i - 1], Q[i]) + robot.distance(Q[i], Q[i + 1])
        new = robot.distance(Q[i - 1], C) + robot.distance(C, Q[i + 1])
        gain = old - new
        good = np.flatnonzero(gain > 1e-9)
        if not len(good):
            continue
        A = np.concatenate([Q[i[good] - 1], C[good]])
        B = np.concatenate([C[good], Q[i[good] + 1]])
        ok = chk.motions_valid(A, B)
        ok = ok[:len(good)] & ok[len(good):]
        good = good[ok]
        taken = np.zeros(k, bool)
        for a in good[np.argsort(-gain[good])]:
            j = i[a]
            if taken[j - 1:j + 2].any():
                continue
            taken[j] = True
            Q[j] = C[a]
    return Q


def polish(problem: Problem, Q: np.ndarray, rng: np.random.Generator, scale: float, cycles: int = 4,
           deadline: float = np.inf, min_gain: float = 0.005) -> np.ndarray:
    """Shortcut Q, then up to `cycles` times move its states (`perturb`, `scale` in the robot's
    metric) and shortcut again, until a cycle shortens the path by less than `min_gain` of its
    length or `deadline` (a `time.perf_counter()` time) passes.  The path is first resampled
    along its motions (about `scale` apart) where the resampled motions are all certified, so
    that there are states to move between its original ones."""
    import time
    robot = problem.robot
    Q = shortcut(problem, Q, rng, rounds=30)
    D = robot.dense(Q, scale, np.radians(20.0)) if hasattr(robot, "dense") else Q
    if len(D) > len(Q) and problem.checker.motions_valid(D[:-1], D[1:]).all():
        Q = D
    before = robot.path_length(Q)
    for _ in range(cycles):
        if time.perf_counter() > deadline:
            break
        Q = shortcut(problem, perturb(problem, Q, rng, scale, rounds=15), rng, rounds=8)
        now = robot.path_length(Q)
        if before - now < min_gain * before:
            break
        before = now
    return Q


def time_shortcut(problem: Problem, Q: np.ndarray, rng: np.random.Generator, rounds: int = 60, batch: int = 32,
                  deadline: float = np.inf) -> np.ndarray:
    """Lower the estimated drive time of a car-like car's path (`trajectory.estimate`: stretches
    rest to rest under the drive limits, every change of steering at the steering rate) by
    replacing sub-paths i..j with the car's curve i -> j.  Each round proposes `batch` random
    pairs, keeps those whose whole path would drive faster, certifies them in one batched call
    and applies the fastest (the estimate is not additive over motions: one at a time).  Where
    `shortcut` lowers length, this lowers cusps and steering reversals, which cost seconds each."""
    import time

    from ..trajectory.estimate import pieces, pieces_time
    robot, chk, lim = problem.robot, problem.checker, problem.robot.limits
    Q = np.asarray(Q, float)
    per = [pieces(robot.curve(a, b)) for a, b in zip(Q[:-1], Q[1:])]
    base = pieces_time(np.vstack(per), lim)
    for _ in range(rounds):
        k = len(Q)
        if k < 3 or time.perf_counter() > deadline:
            break
        i = rng.integers(0, k - 2, batch)
        j = rng.integers(i + 2, k)
        times, curves = np.zeros(batch), [None] * batch
        for n, (a, b) in enumerate(zip(i, j)):
            curves[n] = pieces(robot.curve(Q[a], Q[b]))
            times[n] = pieces_time(np.vstack(per[:a] + [curves[n]] + per[b:]), lim)
        gains = base - times
        good = np.flatnonzero(gains > 1e-6)
        if not len(good):
            continue
        ok = chk.motions_valid(Q[i[good]], Q[j[good]])
        good = good[ok]
        if not len(good):
            continue
        n = good[np.argmax(gains[good])]
        a, b = int(i[n]), int(j[n])
        Q = np.vstack([Q[:a + 1], Q[b:]])
        per = per[:a] + [curves[n]] + per[b:]
        base = times[n]
    return Q
