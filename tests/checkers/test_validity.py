import numpy as np
from oracle import dense_states, shapely_state_valid

from planarmp.planners.needle_common import arcs_valid
from planarmp.scenario.scene import Scene
from planarmp.spaces import Arm, Car, Needle
from planarmp.validity import BatchChecker, StateChecker
from planarmp.validity.fcl_checker import FclChecker

SQUARE = [[2, 2], [3, 2], [3, 3], [2, 3]]


def checkers(robot, scene):
    return [BatchChecker(robot, scene), BatchChecker(robot, scene, method="resolution"), FclChecker(robot, scene),
            StateChecker(robot, scene)]


def test_car_grazes_corner_between_valid_states():
    """Both end states are free, a sparse check of the middle misses it, the motion clips a corner."""
    scene = Scene.build([[0, 10], [0, 10]], [SQUARE])
    car = Car(1.0, 0.3)
    a, b = np.array([1.0, 3.1, 0.0]), np.array([4.0, 3.1, 0.0])  # body y in [2.95, 3.25]: clips y <= 3
    c, d = np.array([1.0, 3.2, 0.0]), np.array([4.0, 3.2, 0.0])  # body y >= 3.05: free
    for chk in checkers(car, scene):
        assert chk.is_valid(a) and chk.is_valid(b)
        assert not chk.motion_valid(a, b)
        assert chk.motion_valid(c, d)


def test_rotation_sweeps_into_corner():
    """Pure rotation: endpoints free, the swept rectangle hits the obstacle corner."""
    scene = Scene.build([[0, 10], [0, 10]], [SQUARE])
    car = Car(1.0, 0.3)
    a, b = np.array([1.8, 1.6, 0.0]), np.array([1.8, 1.6, np.pi / 2 - 0.01])
    dense = dense_states(car, np.stack([a, b]), 1e-3)
    assert shapely_state_valid(car, Scene.build([[0, 10], [0, 10]], [SQUARE]), dense[[0, -1]]).all()
    assert not shapely_state_valid(car, scene, dense).all()
    for chk in checkers(car, scene):
        assert not chk.motion_valid(a, b)


def test_arm_link_grazes_vertex():
    """A link passes over an obstacle vertex between two free configurations."""
    scene = Scene.build([[-5, 5], [-5, 5]], [[[1.8, 0.3], [2.2, 0.3], [2.0, 0.05]]])
    arm = Arm([3.0, 1.0])
    a, b = np.array([-0.2, 0.0]), np.array([0.2, 0.0])
    for chk in checkers(arm, scene):
        assert chk.is_valid(a) and chk.is_valid(b) and chk.is_valid(np.zeros(2))  # the midpoint is free too
        assert not chk.motion_valid(a, b)
        assert chk.motion_valid(np.array([-0.3, 0.0]), np.array([-1.0, 0.0]))


def test_random_motions_agree_with_dense_shapely():
    rng = np.random.default_rng(5)
    scene = Scene.build([[0, 10], [0, 10]], [SQUARE, [[6, 6], [8, 6], [7, 8]], [[5, 1], [7, 1], [7, 2]]])
    car = Car(1.0, 0.3)
    npk, fc = BatchChecker(car, scene), FclChecker(car, scene)
    Q = car.sample(rng, 3000, scene.bounds)
    Q = Q[npk.valid_mask(Q)][:600]
    A, B = Q[:300], Q[300:600]
    B = car.normalize(A + 0.25 * car.difference(A, B))
    ok = npk.motions_valid(A, B)
    okf = np.array([fc.motion_valid(a, b) for a, b in zip(A, B)])
    dense_ok = np.array([shapely_state_valid(car, scene, dense_states(car, np.stack([a, b]), 2e-3)).all()
                         for a, b in zip(A, B)])
    assert 0.1 < ok.mean() < 0.95
    # certified: never accepts a colliding motion; may reject one passing within eps
    assert not (ok & ~dense_ok).any() and not (okf & ~dense_ok).any()
    assert (ok == dense_ok).mean() > 0.99 and (ok == okf).all()


def test_needle_arcs():
    scene = Scene.build([[0, 50], [0, 50]], [[[10, 2], [12, 2], [12, 6], [10, 6]]])
    nd = Needle(1.6, 1.0, 0.8, 1.0, np.radians([-30, 0, 30]))
    chk = BatchChecker(nd, scene)
    S = np.array([[0.0, 0.0, 0.0], [0.0, 4.0, 0.0], [5.0, 49.5, 0.0], [1.0, 3.0, 0.0]])
    om = np.radians([0.0, 0.0, 30.0, 30.0])
    T = np.array([10.0, 15.0, 3.0, 2.0])
    ok = arcs_valid(chk, S, om, T)
    # along y=0 straight: free; along y=4 straight into the box: collides; turning left near the
    # top wall: the tip leaves the bounds; a short left turn: free
    assert ok.tolist() == [True, False, False, True]
