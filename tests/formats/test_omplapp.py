"""`planarmp import omplapp`: small problem files in OMPL.app's formats (written here) against
shapely on the geometry they describe; OMPL.app's own files when a directory of them is given
(PLANARMP_OMPLAPP_DIR=.../resources/2D): every reference waypoint free."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import shapely
from oracle import shapely_state_valid

from planarmp.scenario.omplapp import import_problem
from planarmp.scenario.scene import parse_scenario
from planarmp.validity.batch import BatchChecker

FACES = {  # a box's faces as corner indices (bits: x, y, z), outward
    "-x": (0, 4, 6, 2), "+x": (1, 3, 7, 5), "-y": (0, 1, 5, 4), "+y": (2, 6, 7, 3), "-z": (0, 2, 3, 1),
    "+z": (4, 5, 7, 6)}


def _box_triangles(x0, x1, z0, z1, y0=-1.0, y1=0.0, drop=()):
    """A box's triangles and normals in the file's frame (the plane is x, z; y is height)."""
    C = np.array([[(x0, x1)[i & 1], (y0, y1)[i >> 1 & 1], (z0, z1)[i >> 2 & 1]] for i in range(8)])
    P, N = [], []
    for name, (a, b, c, d) in FACES.items():
        if name in drop:
            continue
        n = {"x": 0, "y": 1, "z": 2}[name[1]]
        normal = np.zeros(3)
        normal[n] = 1.0 if name[0] == "+" else -1.0
        for tri in ((a, b, c), (a, c, d)):
            P += [C[i] for i in tri]
            N += [normal] * 3
    return np.array(P), np.array(N)


def _dae(path, boxes, matrix=None, drop=()):
    """A Collada file of boxes (x0, x1, z0, z1), Z up, one primitive group, under one node."""
    P, N = zip(*[_box_triangles(*b, drop=drop if i == 0 else ()) for i, b in enumerate(boxes)])
    P, N = np.vstack(P), np.vstack(N)
    m = " ".join(f"{v:.9g}" for v in (np.eye(4) if matrix is None else np.asarray(matrix)).ravel())
    pos = " ".join(f"{v:.9g}" for v in P.ravel())
    nrm = " ".join(f"{v:.9g}" for v in N.ravel())
    idx = " ".join(f"{i} {i}" for i in range(len(P)))
    path.write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="{P.size}">{pos}</float_array>
      <technique_common><accessor source="#pa" count="{len(P)}" stride="3"/></technique_common></source>
    <source id="n"><float_array id="na" count="{N.size}">{nrm}</float_array>
      <technique_common><accessor source="#na" count="{len(N)}" stride="3"/></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="{len(P) // 3}"><input semantic="VERTEX" source="#v" offset="0"/>
      <input semantic="NORMAL" source="#n" offset="1"/><p>{idx}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="top"><matrix>{m}</matrix>
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
""")


def _cfg(path, robot, world, start, goal, volume=(-10, 10, -10, 10), control=None):
    extra = f"control = {control}\n" if control else ""
    path.write_text(f"[problem]\nname = test\nrobot = {robot}\nworld = {world}\n{extra}"
                    f"start.x = {start[0]}\nstart.y = {start[1]}\nstart.theta = {start[2]}\n"
                    f"goal.x = {goal[0]}\ngoal.y = {goal[1]}\ngoal.theta = {goal[2]}\n"
                    f"volume.min.x = {volume[0]}\nvolume.max.x = {volume[1]}\n"
                    f"volume.min.y = {volume[2]}\nvolume.max.y = {volume[3]}\n\n[benchmark]\ntime_limit = 5\n")
    return str(path)


#: an L of two overlapping boxes, a frame (a footprint with a hole) and a closed pocket 0.4 wide (no
#: robot fits into it)
WORLD = [(-2, 2, -1, 0), (1, 2, -1, 4), (-9, 9, 8, 9), (-9, 9, -9, -8), (-9, -8, -9, 9), (8, 9, -9, 9),
         (4, 5, -6, -5.7), (4, 5, -5.3, -5), (4, 4.3, -6, -5), (4.7, 5, -6, -5)]
#: the robot: a 1 x 0.5 box whose mesh sits around (3, 1) (its origin is the vertices' mean)
ROBOT = [(2.5, 3.5, 0.75, 1.25)]


def _intended(tmp_path, **kw):
    """The scenario of WORLD / ROBOT imported, and the shapely geometry they describe."""
    _dae(tmp_path / "world.dae", WORLD, drop=kw.pop("drop", ()))
    _dae(tmp_path / "robot.dae", ROBOT)
    cfg = _cfg(tmp_path / "p.cfg", "robot.dae", "world.dae", (-5, -5, 0.3), (5, 6, -1.2), **kw)
    text, report = import_problem(cfg)
    return parse_scenario(text, "imported"), report


def _random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(-10, 10, (n, 2)), rng.uniform(-np.pi, np.pi, n)]


def _shapely_valid(Q):
    """The intended geometry's validity: the body (the 1 x 0.5 box about the pose) against the
    union of WORLD's boxes (the pocket's inside included: no robot fits there)."""
    world = shapely.union_all([shapely.box(x0, z0, x1, z1) for x0, x1, z0, z1 in WORLD] + [shapely.box(4, -6, 5, -5)])
    local = np.array([[0.5, -0.25], [0.5, 0.25], [-0.5, 0.25], [-0.5, -0.25]])
    c, s = np.cos(Q[:, 2:]), np.sin(Q[:, 2:])
    P = np.stack([Q[:, :1] + c * local[:, 0] - s * local[:, 1], Q[:, 1:2] + s * local[:, 0] + c * local[:, 1]], -1)
    return ~shapely.intersects(shapely.polygons(P), world)


def test_an_imported_problem_has_the_geometry_its_meshes_describe(tmp_path):
    sc, report = _intended(tmp_path)
    assert "1 holes split" in report and "1 pockets filled" in report
    assert sc.robot.shape is not None
    np.testing.assert_allclose(sorted(map(tuple, sc.robot.shape)), [(-0.5, -0.25), (-0.5, 0.25), (0.5, -0.25),
                                                                   (0.5, 0.25)], atol=1e-9)
    np.testing.assert_allclose(sc.start, [-5, -5, 0.3])
    np.testing.assert_allclose(sc.goals[0].state, [5, 6, -1.2])
    Q = _random_states(20_000)
    Q = Q[np.abs(Q[:, :2]).max(1) < 7.5]  # inside the frame: the workspace beyond it is the volume's growth
    want = _shapely_valid(Q)
    assert 0.3 < want.mean() < 0.95
    np.testing.assert_array_equal(BatchChecker(sc.robot, sc.scene).valid_mask(Q), want)
    np.testing.assert_array_equal(shapely_state_valid(sc.robot, sc.scene, Q), want)
    # the imported polygons are simple and their union is the footprint, exactly
    union = shapely.union_all([shapely.Polygon(P) for P in sc.scene.outlines])
    world = shapely.union_all([shapely.box(x0, z0, x1, z1) for x0, x1, z0, z1 in WORLD] + [shapely.box(4, -6, 5, -5)])
    assert union.symmetric_difference(world).area < 1e-9


def test_a_missing_face_changes_nothing_and_transforms_apply(tmp_path):
    sc, _ = _intended(tmp_path)
    missing, _ = _intended(tmp_path / "..", drop=("+y",))  # the L's top face is gone: its bottom still covers it
    Q = _random_states(5000, 1)
    np.testing.assert_array_equal(BatchChecker(sc.robot, sc.scene).valid_mask(Q),
                                  BatchChecker(missing.robot, missing.scene).valid_mask(Q))
    # a node matrix (scale 2, then a shift) applies to the mesh before the footprint is drawn
    M = np.array([[2, 0, 0, 1], [0, 2, 0, 0], [0, 0, 2, -3], [0, 0, 0, 1]], float)
    _dae(tmp_path / "w2.dae", [(-1, 1, -1, 1)], matrix=M)
    _dae(tmp_path / "robot.dae", ROBOT)
    text, _ = import_problem(_cfg(tmp_path / "q.cfg", "robot.dae", "w2.dae", (-6, 0, 0), (6, 0, 0)))
    (P,) = parse_scenario(text, "scaled").scene.outlines
    assert shapely.Polygon(P).symmetric_difference(shapely.box(-1, -5, 3, -1)).area < 1e-9


def test_the_kinematic_car_is_a_reeds_shepp_car(tmp_path):
    sc, _ = _intended(tmp_path, control="kinematic_car")
    assert sc.robot.kind == "carlike" and sc.robot.steering == "reeds-shepp"
    assert sc.robot.turning_radius == pytest.approx(1 / math.tan(math.radians(30)))


def test_a_body_of_several_parts_comes_in_as_shapes(tmp_path):
    _dae(tmp_path / "world.dae", WORLD)
    _dae(tmp_path / "robot.dae", [(0, 1, 0, 0.2), (0, 1, 0.5, 0.7), (0, 1, 1.0, 1.2)])
    text, report = import_problem(_cfg(tmp_path / "p.cfg", "robot.dae", "world.dae", (-5, -5, 0), (5, 6, 0)))
    sc = parse_scenario(text, "bars")
    assert "robot of 3 polygon(s)" in report and len(sc.robot.shapes) == 3
    assert np.vstack(sc.robot.shapes).mean(0) == pytest.approx([0, 0], abs=1e-9)


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "planarmp", *args], capture_output=True, text=True, cwd=cwd,
                          env={**os.environ, "PYTHONPATH": os.getcwd()})


@pytest.mark.parametrize("defect,words", [
    ("dynamic", "control = dynamic_car: only geometric problems and the kinematic car"),
    ("xml", "not a well-formed Collada (XML) file"),
    ("key", "[problem] goal.theta: missing"),
    ("mesh", "cannot read the mesh"),
    ("entities", "not a well-formed Collada (XML) file"),
])
def test_broken_problems_are_one_line_errors(tmp_path, defect, words):
    _dae(tmp_path / "world.dae", WORLD)
    _dae(tmp_path / "robot.dae", ROBOT)
    cfg = _cfg(tmp_path / "p.cfg", "robot.dae", "world.dae", (-5, -5, 0), (5, 6, 0),
               control="dynamic_car" if defect == "dynamic" else None)
    text = (tmp_path / "p.cfg").read_text()
    if defect == "xml":
        (tmp_path / "world.dae").write_text("<COLLADA><library_geometries>")
    elif defect == "key":
        (tmp_path / "p.cfg").write_text(text.replace("goal.theta = 0\n", ""))
    elif defect == "mesh":
        (tmp_path / "p.cfg").write_text(text.replace("world.dae", "nowhere.dae"))
    elif defect == "entities":  # entity expansion ("billion laughs") is refused by expat, not expanded
        lol = "".join(f'<!ENTITY l{i} "{"&l%d;" % (i - 1) * 10 if i else "lol"}">' for i in range(10))
        (tmp_path / "world.dae").write_text(f'<?xml version="1.0"?><!DOCTYPE c [{lol}]><COLLADA>&l9;</COLLADA>')
    r = _cli("import", "omplapp", cfg, "-o", str(tmp_path / "out.toml"))
    assert r.returncode == 2, r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "out.toml").exists()


def test_a_reference_path_becomes_a_checked_result_file(tmp_path):
    _dae(tmp_path / "world.dae", WORLD)
    _dae(tmp_path / "robot.dae", ROBOT)
    cfg = _cfg(tmp_path / "p.cfg", "robot.dae", "world.dae", (-5, -5, 0), (5, 6, 0))
    assert _cli("import", "omplapp", cfg, "-o", str(tmp_path / "s.toml")).returncode == 0
    (tmp_path / "good.path").write_text("-5 -5 0\n-5 3 1.0\n5 6 0\n")
    r = _cli("import", "omplapp-path", str(tmp_path / "good.path"), "--scenario", str(tmp_path / "s.toml"),
             "-o", str(tmp_path / "good.json"))
    assert r.returncode == 0 and "3 waypoints, all free" in r.stderr, r.stderr
    res = json.loads((tmp_path / "good.json").read_text())["results"][0]
    np.testing.assert_allclose(res["states"], [[-5, -5, 0], [-5, 3, 1.0], [5, 6, 0]])
    (tmp_path / "bad.path").write_text("-5 -5 0\n0 -0.5 0\n5 6 0\n")  # the middle one inside the L
    r = _cli("import", "omplapp-path", str(tmp_path / "bad.path"), "--scenario", str(tmp_path / "s.toml"),
             "-o", str(tmp_path / "bad.json"))
    assert r.returncode == 1 and "1 in collision (the first: waypoint 1)" in r.stderr, r.stderr


OMPLAPP = os.environ.get("PLANARMP_OMPLAPP_DIR")


@pytest.mark.skipif(not OMPLAPP, reason="PLANARMP_OMPLAPP_DIR (OMPL.app's resources/2D) not given")
@pytest.mark.parametrize("name", ["Maze_planar", "BugTrap_planar", "RandomPolygons_planar", "Barriers",
                                  "UniqueSolutionMaze"])
def test_omplapp_reference_waypoints_are_free(name):
    from planarmp.scenario.omplapp import read_path
    text, _ = import_problem(os.path.join(OMPLAPP, f"{name}.cfg"))
    sc = parse_scenario(text, name)
    Q = read_path(os.path.join(OMPLAPP, f"{name}.path"))
    assert shapely_state_valid(sc.robot, sc.scene, Q).all()
    assert BatchChecker(sc.robot, sc.scene).valid_mask(Q).all()
