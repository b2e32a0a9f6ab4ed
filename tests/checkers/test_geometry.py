import numpy as np
import pytest
import shapely
from oracle import shapely_state_valid

from planarmp import geometry as geo
from planarmp.scenario.scene import Scene
from planarmp.spaces import Arm, Car, Needle
from planarmp.validity import BatchChecker
from planarmp.validity.fcl_checker import FclChecker

rng = np.random.default_rng(7)


def random_convex(n_max=7, scale=1.0):
    while True:
        k = rng.integers(3, n_max + 1)
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        r = rng.uniform(0.3, 1.0)
        P = np.c_[np.cos(ang), np.sin(ang)] * r * scale + rng.uniform(-1, 1, 2)
        try:
            return geo.as_ccw_convex(P)
        except ValueError:
            continue


def test_convexity_validation():
    geo.as_ccw_convex([[0, 0], [1, 0], [0, 1]])
    cw = geo.as_ccw_convex([[0, 0], [0, 1], [1, 0]])
    assert geo.polygon_area2(cw) > 0
    for bad, why in [([[0, 0], [1, 0]], "at least 3"), ([[0, 0], [1, 1], [2, 2]], "collinear"),
                     ([[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]], "not convex"),
                     ([[0, 0], [1, np.nan], [0, 1]], "finite"),
                     ([[0, 0], [1, 0], [2, 0], [1, 1]], "collinear")]:
        with pytest.raises(ValueError, match=why):
            geo.as_ccw_convex(bad)


def test_segment_kernels_match_shapely():
    polys = [random_convex() for _ in range(5)]
    obs = geo.ObstacleSet.from_polygons(polys)
    A = rng.uniform(-2.5, 2.5, (3000, 2))
    B = A + rng.normal(0, 0.8, (3000, 2))
    # touching cases: segments ending exactly at a vertex, or on an edge
    V0 = polys[0]
    A[:50] = V0[0] + rng.normal(0, 1, (50, 2)); B[:50] = V0[0]
    B[50:100] = V0[0] + 0.5 * (V0[1] - V0[0])
    hit = geo.segments_intersect_polygons(A, B, obs)
    dist = geo.segments_polygons_distance(A, B, obs)
    segs = shapely.linestrings(np.stack([A, B], 1))
    for o, P in enumerate(polys):
        sp = shapely.Polygon(P)
        ref = shapely.intersects(segs, sp)
        assert (hit[100:, o] == ref[100:]).all()
        assert np.allclose(dist[:, o], shapely.distance(segs, sp), atol=1e-9)
    # exact contact (a vertex, an edge midpoint) must count as a hit; shapely's own predicate
    # misses some edge-midpoint contacts by rounding, its distance is 0 there
    assert hit[:100, 0].all()
    assert np.allclose(shapely.distance(segs[:100], shapely.Polygon(polys[0])), 0, atol=1e-12)


def test_polygon_kernels_match_shapely():
    polys = [random_convex() for _ in range(4)]
    obs = geo.ObstacleSet.from_polygons(polys)
    bodies = np.stack([random_convex(4, 0.5)[:3] for _ in range(2000)])
    bodies = np.stack([geo.as_ccw_convex(b) for b in bodies])
    hit = geo.polygons_intersect_polygons(bodies, obs)
    dist = geo.polygons_polygons_distance(bodies, obs)
    sb = shapely.polygons(bodies)
    for o, P in enumerate(polys):
        sp = shapely.Polygon(P)
        assert (hit[:, o] == shapely.intersects(sb, sp)).all()
        assert np.allclose(dist[:, o], shapely.distance(sb, sp), atol=1e-9)


def test_point_signed_distance():
    P = geo.as_ccw_convex([[0, 0], [2, 0], [2, 1], [0, 1]])
    d, c = geo.point_polygon_signed_distance(np.array([[1, 0.5], [3, 0.5], [1, 2], [2, 1]]), P)
    assert np.allclose(d, [-0.5, 1.0, 1.0, 0.0])
    assert np.allclose(c, [[1, 0], [2, 0.5], [1, 1], [2, 1]]) or np.allclose(c[1:], [[2, 0.5], [1, 1], [2, 1]])


def ring_polygon(r0, r1):
    a, r = rng.uniform(0, 2 * np.pi), rng.uniform(r0, r1)
    return random_convex(6, 1.2) + r * np.array([np.cos(a), np.sin(a)])


ROBOTS = {
    "arm": (Arm([3.0, 2.5, 2.0, 1.5]), Scene.build([[-6, 6], [-6, 6]], [ring_polygon(2.5, 5) for _ in range(5)])),
    "car": (Car(1.0, 0.3), Scene.build([[-3, 3], [-3, 3]], [random_convex() for _ in range(4)])),
    "needle": (Needle(1.6, 1.0, 0.8, 1.0, [-0.5, 0, 0.5]), Scene.build([[-3, 3], [-3, 3]], [random_convex() for _ in range(4)])),
}


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_fcl_numpy_shapely_agree(kind):
    robot, scene = ROBOTS[kind]
    r = np.random.default_rng(1)
    Q = robot.sample(r, 20000, scene.bounds)
    npk = BatchChecker(robot, scene)
    fc = FclChecker(robot, scene)
    a = npk.valid_mask(Q)
    b = np.array([fc.is_valid(q) for q in Q])
    s = shapely_state_valid(robot, scene, Q)
    assert 0.05 < a.mean() < 0.95  # both classes present
    assert (a == s).all() and (b == s).all() and (npk.valid_mask_numpy(Q) == s).all()
    # clearances: numba kernel vs FCL distance vs shapely distance (valid states)
    idx = np.flatnonzero(a)[:2000]
    c_np = npk.clearance(Q[idx])
    c_fcl = np.array([fc.clearance(q) for q in Q[idx]])
    assert np.allclose(c_np, c_fcl, atol=1e-9)
    # states on both sides of contact: bisect between a valid and an invalid state down to 1e-9
    # of joint or pose motion, then every checker must classify both ends as shapely does
    bad = np.flatnonzero(~a)
    pairs = 0
    for i, j in zip(idx[:200], bad[:200]):
        lo, hi = 0.0, 1.0  # lo valid, hi invalid along the straight interpolation Q[i] -> Q[j]
        qa, qb = Q[i], Q[j]
        for _ in range(60):
            if hi - lo < 1e-9:
                break
            mid = 0.5 * (lo + hi)
            q = robot.interpolate(qa[None], qb[None], np.array([mid]))[0]
            if shapely_state_valid(robot, scene, q[None])[0]:
                lo = mid
            else:
                hi = mid
        ends = robot.interpolate(np.repeat(qa[None], 2, 0), np.repeat(qb[None], 2, 0), np.array([lo, hi]))
        truth = shapely_state_valid(robot, scene, ends)
        if not (truth[0] and not truth[1]):
            continue
        pairs += 1
        assert (npk.valid_mask(ends) == truth).all(), (kind, ends)
        assert [fc.is_valid(q) for q in ends] == list(truth), (kind, ends)
        assert npk.clearance(ends[:1])[0] < 1e-6 * scene.size  # really at contact
    assert pairs >= 100


def test_numba_clearance_equals_numpy_kernels():
    robot, scene = ROBOTS["arm"]
    chk = BatchChecker(robot, scene)
    Q = robot.sample(np.random.default_rng(3), 3000, scene.bounds)
    Q = Q[chk.valid_mask(Q)]
    body = robot.body(Q)
    d = geo.segments_polygons_distance(body[:, :, 0].reshape(-1, 2), body[:, :, 1].reshape(-1, 2), chk.obstacles)
    d = d.reshape(len(Q), robot.dim, -1).min(-1)
    (x0, x1), (y0, y1) = scene.bounds
    J = robot.joints(Q)[:, 1:]
    wall = np.minimum.reduce([J[..., 0] - x0, x1 - J[..., 0], J[..., 1] - y0, y1 - J[..., 1]])
    assert np.allclose(chk.clearance_parts(Q), np.minimum(d, wall), atol=1e-12)
