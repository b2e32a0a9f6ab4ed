"""Any simple polygon as an obstacle: split exactly into convex parts, drawn and named as one."""
import numpy as np
import pytest
import shapely
from oracle import assert_path_valid, shapely_state_valid

from planarmp.errors import ScenarioError
from planarmp.planners import Problem, run
from planarmp.scenario.polygons import convex_parts, is_convex_ccw, simple_ccw
from planarmp.scenario.scene import Goal, Scene, parse_scenario
from planarmp.spaces import Arm, Car

U_SHAPE = [(4, 2), (8, 2), (8, 8), (7, 8), (7, 3), (5, 3), (5, 8), (4, 8)]
L_SHAPE = [(11, 2), (16, 2), (16, 3.5), (12.5, 3.5), (12.5, 9), (11, 9)]


def _random_star(rng, n):
    """A random star-shaped (so simple) polygon with n vertices."""
    ang = (np.arange(n) + rng.uniform(0, 0.8, n)) * 2 * np.pi / n  # gaps below pi: simple
    r = rng.uniform(0.2, 1.0, n)
    return np.c_[r * np.cos(ang), r * np.sin(ang)] * rng.uniform(0.5, 20) + rng.uniform(-50, 50, 2)


def _check_exact(P):
    parts = convex_parts(simple_ccw(P))
    assert all(is_convex_ccw(Q) for Q in parts)
    poly = shapely.Polygon(P)
    union = shapely.unary_union([shapely.Polygon(Q) for Q in parts])
    assert abs(sum(shapely.Polygon(Q).area for Q in parts) - poly.area) <= 1e-9 * poly.area  # no overlap
    assert shapely.symmetric_difference(union, poly).area <= 1e-9 * poly.area
    assert union.equals(poly) or shapely.normalize(union).equals_exact(shapely.normalize(poly), 1e-7 * poly.length)
    return parts


def test_random_simple_polygons_split_exactly_into_convex_parts():
    rng = np.random.default_rng(3)
    sizes = []
    for _ in range(300):
        n = int(rng.integers(3, 40))
        P = _random_star(rng, n)
        try:
            simple_ccw(P)
        except ValueError as exc:  # a star can still have near-collinear vertices
            assert "collinear" in str(exc)
            continue
        sizes.append(len(_check_exact(P)))
    assert len(sizes) > 250 and max(sizes) > 3


@pytest.mark.parametrize("P,n", [(U_SHAPE, 3), (L_SHAPE, 2), ([(0, 0), (10, 0), (10, 0.01), (0, 0.01)], 1)])
def test_u_l_and_sliver_shapes(P, n):
    assert len(_check_exact(P)) == n


@pytest.mark.parametrize("P,match", [
    ([(0, 0), (2, 2), (2, 0), (0, 2)], "self-intersecting"),  # a bow-tie
    ([(0, 0), (4, 0), (4, 4), (2, -1), (0, 4)], "self-intersecting"),
    ([(0, 0), (1, 1), (2, 2)], "collinear"),
    ([(0, 0), (1, 0), (1, 0), (0, 1)], "repeats vertex 1"),
    ([(0, 0), (1, 0), (2, 0), (1, 1)], "three collinear"),
])
def test_bad_polygons_say_what_is_wrong(P, match):
    with pytest.raises(ValueError, match=match):
        simple_ccw(P)


def test_a_non_convex_obstacle_is_one_named_obstacle_in_a_scenario(tmp_path):
    text = f"""format = 1
name = "bay"
[workspace]
bounds = [[0, 20], [0, 12]]
[[obstacle]]
name = "U bay"
vertices = {[list(p) for p in U_SHAPE]}
[robot]
type = "car"
length = 1.0
width = 0.4
[start]
pose = [6, 5, 90]
[[goal]]
pose = [18, 10, 0]
"""
    sc = parse_scenario(text, "bay.toml")
    assert sc.scene.names == ("U bay",) and len(sc.scene.outlines) == 1 and len(sc.scene.obstacles) == 3
    assert sc.scene.part_names == ("U bay",) * 3 and sc.scene.part_of == (0, 0, 0)
    bad = text.replace(str([list(p) for p in U_SHAPE]), "[[0, 0], [2, 2], [2, 0], [0, 2]]")
    with pytest.raises(ScenarioError, match=r"bay.toml: obstacle 0 \('U bay'\) vertices: polygon is self-intersecting"):
        parse_scenario(bad, "bay.toml")
    inside = text.replace("pose = [6, 5, 90]", "pose = [7.5, 5, 90]")
    with pytest.raises(Exception, match="in collision with 'U bay'"):
        parse_scenario(inside, "bay.toml")


def test_planning_out_of_a_u_and_around_an_l():
    scene = Scene.build(((0, 20), (0, 12)), [U_SHAPE, L_SHAPE], ["U", "L"])
    car = Car(0.8, 0.4)
    pb = Problem(scene, car, np.array([6.0, 4.5, np.pi / 2]), Goal(state=np.array([14.5, 6.0, 0.0])))
    Q = np.c_[np.random.default_rng(0).uniform(0, 20, 5000), np.random.default_rng(1).uniform(0, 12, 5000),
              np.random.default_rng(2).uniform(-3, 3, 5000)]
    assert (pb.checker.valid_mask(Q) == shapely_state_valid(car, scene, Q)).all()
    for planner in ("rrt-connect", "prm", "ompl:RRTConnect"):
        assert_path_valid(pb, run(pb, planner, seed=2, time_limit=30))
    arm = Arm([3.0, 3.0, 3.0], base=(9.5, 6.0))  # between the U and the L: its links reach into both
    A = np.random.default_rng(4).uniform(-np.pi, np.pi, (5000, 3))
    want = shapely_state_valid(arm, scene, A)
    assert 0.05 < want.mean() < 0.9 and (Problem(scene, arm, A[0], Goal(state=A[1])).checker.valid_mask(A) == want).all()


def _ring(n, seed, radial=0.5):
    """A star-shaped polygon of n vertices at even angles, random radii: simple, non-convex."""
    rng = np.random.default_rng(seed)
    th = np.arange(n) * 2 * np.pi / n
    r = 1 + radial * rng.random(n)
    return np.c_[r * np.cos(th), r * np.sin(th)]


@pytest.mark.parametrize("n", [129, 400, 5000])
def test_large_polygons_take_geoss_path_and_split_exactly(n):
    from planarmp.scenario import polygons
    assert n > polygons.ALL_PAIRS_MAX  # GEOS decides; the split is the same exact kind
    parts = _check_exact(_ring(n, n))
    assert len(parts) > 1


def test_large_and_small_paths_give_the_same_verdict_and_name_a_real_crossing():
    from planarmp.scenario import polygons
    rng = np.random.default_rng(7)
    crossings = 0
    for trial in range(60):
        n = int(rng.integers(polygons.ALL_PAIRS_MAX + 1, 300))
        P = _ring(n, trial)
        if trial % 2:  # two vertices swapped: edges cross somewhere
            i, j = rng.choice(n, 2, replace=False)
            P[[i, j]] = P[[j, i]]
        scale = float(np.ptp(P, axis=0).max())
        brute = polygons._pairs_touching(P, *np.triu_indices(n, 2), 1e-12 * scale * scale)
        found = polygons.first_crossing(P)
        assert (brute is None) == (found is None), trial
        if found is not None:
            crossings += 1
            a, b = found
            edge = [shapely.LineString([P[k], P[(k + 1) % n]]) for k in (a, b)]
            assert b >= a + 2 and not (a == 0 and b == n - 1) and edge[0].intersects(edge[1])
            with pytest.raises(ValueError, match=rf"self-intersecting \(edge {a}-{a + 1} meets edge {b}-{(b + 1) % n}\)"):
                simple_ccw(P)
    assert crossings >= 25


def test_a_vertex_cap_refuses_a_scenario_before_checking_its_polygons():
    verts = [[float(x), float(y)] for x, y in _ring(40, 1) * 2 + 5]
    text = (f'format = 1\nname = "big"\n[workspace]\nbounds = [[0, 10], [0, 10]]\n[[obstacle]]\nvertices = {verts}\n'
            '[robot]\ntype = "car"\nlength = 0.5\nwidth = 0.3\n[start]\npose = [0.5, 0.5, 0]\n[[goal]]\npose = [9.5, 9.5, 0]\n')
    assert len(parse_scenario(text, "big.toml", max_vertices=40).scene.outlines[0]) == 40
    with pytest.raises(ScenarioError, match=r"^big.toml: obstacle: 40 vertices in all, more than the 39 allowed here$"):
        parse_scenario(text, "big.toml", max_vertices=39)
