"""OMPL.app's planar problems (`resources/2D/*.cfg` with Collada meshes) as planarmp scenarios.

A problem file names a robot mesh and an environment mesh, a start and a goal pose (x, y, yaw in
radians) and a volume bounding the pose's (x, y).  The conventions, settled by OMPL.app's own
reference solutions (`*.path`: every waypoint is free under these and no other):
- the meshes are Z-up and the planning plane is the file's (x, z) (assimp maps a file point
  (x, y, z) to (x, z, -y)), yaw counter-clockwise in it;
- the robot's origin is the plain mean of the mesh's vertices as assimp loads them (one per
  distinct position and normal in each primitive group, node transforms applied);
- only the pose's (x, y) is bounded by the volume; the workspace here is that volume grown by
  the robot's reach, so a pose the volume allows never pushes the body through a wall.

Each body is its mesh's footprint on the plane: the union of its projected triangles, exactly,
as simple polygons (a footprint with a hole is split across the hole; a hole smaller than the
robot's own area, a pocket no robot fits into, is filled; faces seen edge-on are dropped).  The
importer says in one line what it changed.  `control = kinematic_car` is OMPL.app's kinematic car
(L = 1, steering within 30 degrees: a Reeds-Shepp car of turning radius sqrt 3); a dynamic car is
refused.  The XML is read by the standard library's expat (entity expansion bounded) and nothing
in a file is run.
"""
from __future__ import annotations

import configparser
import math
import os
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import ScenarioError

#: largest mesh file read (bytes)
MAX_BYTES = 50_000_000
#: the kinematic car's turning radius: wheelbase 1 / tan(30 degrees)
KCAR_RADIUS = math.sqrt(3.0)


# ---- the problem file ----------------------------------------------------------------------------
def read_cfg(path: str) -> dict:
    """The problem of an OMPL.app `.cfg`: names, meshes (paths beside it), poses, volume, limit."""
    cp = configparser.ConfigParser(interpolation=None, strict=False)
    try:
        with open(path, encoding="utf-8") as f:
            cp.read_file(f)
    except (OSError, UnicodeDecodeError, configparser.Error) as exc:
        raise ScenarioError(f"{path}: cannot read the problem file: {str(exc).splitlines()[0]}") from None
    if not cp.has_section("problem"):
        raise ScenarioError(f"{path}: no [problem] section")
    pr = cp["problem"]

    def num(key: str) -> float:
        if key not in pr:
            raise ScenarioError(f"{path}: [problem] {key}: missing")
        try:
            v = float(pr[key])
        except ValueError:
            raise ScenarioError(f"{path}: [problem] {key}: not a number: {pr[key]!r}") from None
        if not math.isfinite(v):
            raise ScenarioError(f"{path}: [problem] {key}: not finite")
        return v
    here = os.path.dirname(os.path.abspath(path))
    out = {"name": pr.get("name", os.path.splitext(os.path.basename(path))[0]).strip(),
           "control": pr.get("control", "").strip()}
    for key in ("robot", "world"):
        if not pr.get(key, "").strip():
            raise ScenarioError(f"{path}: [problem] {key}: missing (the {key}'s mesh file)")
        out[key] = os.path.join(here, pr[key].strip())
    if out["control"] not in ("", "kinematic_car"):
        raise ScenarioError(f"{path}: [problem] control = {out['control']}: only geometric problems and the "
                            f"kinematic car are supported (a dynamic car has inertia planarmp's cars do not)")
    out["start"] = [num("start.x"), num("start.y"), num("start.theta")]
    out["goal"] = [num("goal.x"), num("goal.y"), num("goal.theta")]
    lo, hi = [num("volume.min.x"), num("volume.min.y")], [num("volume.max.x"), num("volume.max.y")]
    if not (lo[0] < hi[0] and lo[1] < hi[1]):
        raise ScenarioError(f"{path}: [problem] volume: min must lie below max")
    out["volume"] = (lo, hi)
    out["time_limit"] = float(cp["benchmark"].get("time_limit", "0") or 0) if cp.has_section("benchmark") else 0.0
    return out


# ---- Collada -------------------------------------------------------------------------------------
def _tag(e) -> str:
    return e.tag.rsplit("}", 1)[-1]


def _children(e, name: str):
    return [c for c in e if _tag(c) == name]


def _floats(text: str | None, where: str) -> np.ndarray:
    try:
        a = np.array((text or "").split(), float)
    except ValueError:
        raise ScenarioError(f"{where}: a number list holds something that is not a number") from None
    if not np.isfinite(a).all():
        raise ScenarioError(f"{where}: a number list holds a non-finite value")
    return a


def _transform(node, where: str) -> np.ndarray:
    """The node's own 4x4 transform (its matrix / translate / rotate / scale elements, in order)."""
    T = np.eye(4)
    for c in node:
        t = _tag(c)
        if t == "matrix":
            m = _floats(c.text, where)
            if m.size != 16:
                raise ScenarioError(f"{where}: a <matrix> needs 16 numbers")
            T = T @ m.reshape(4, 4)
        elif t == "translate":
            v = _floats(c.text, where)
            M = np.eye(4)
            M[:3, 3] = v[:3]
            T = T @ M
        elif t == "scale":
            v = _floats(c.text, where)
            T = T @ np.diag([*v[:3], 1.0])
        elif t == "rotate":
            v = _floats(c.text, where)
            ax = v[:3] / (np.linalg.norm(v[:3]) or 1.0)
            a = math.radians(v[3])
            K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
            M = np.eye(4)
            M[:3, :3] = np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K
            T = T @ M
    return T


class _Mesh:
    """A Collada file's triangles in its own (Z-up) frame, node transforms applied, and the
    vertices assimp would load (for the robot's origin)."""

    def __init__(self, path: str):
        try:
            size = os.path.getsize(path)
        except OSError as exc:
            raise ScenarioError(f"{path}: cannot read the mesh: {exc.strerror}") from None
        if size > MAX_BYTES:
            raise ScenarioError(f"{path}: the mesh is {size / 1e6:.0f} MB, above the {MAX_BYTES / 1e6:.0f} MB read")
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as exc:
            raise ScenarioError(f"{path}: not a well-formed Collada (XML) file: {exc}") from None
        if _tag(root) != "COLLADA":
            raise ScenarioError(f"{path}: not a Collada file (its root element is <{_tag(root)}>)")
        self.path = path
        self.ids = {e.get("id"): e for e in root.iter() if e.get("id")}
        self.triangles: list[np.ndarray] = []   # (m, 3, 3) per primitive group
        self.loaded: list[np.ndarray] = []      # assimp's vertices (k, 3) per primitive group
        scene = next((e for e in root if _tag(e) == "scene"), None)
        inst = None if scene is None else next((e for e in scene if _tag(e) == "instance_visual_scene"), None)
        vs = self._ref(inst.get("url") if inst is not None else None, "visual_scene")
        self._depth = 0
        for node in _children(vs, "node"):
            self._node(node, np.eye(4))
        if not self.triangles:
            raise ScenarioError(f"{path}: the mesh has no triangles")

    def _ref(self, url: str | None, what: str):
        e = self.ids.get((url or "").lstrip("#"))
        if e is None or _tag(e) != what:
            raise ScenarioError(f"{self.path}: a reference to a missing <{what}> ({url!r})")
        return e

    def _node(self, node, T: np.ndarray) -> None:
        self._depth += 1
        if self._depth > 64:
            raise ScenarioError(f"{self.path}: nodes nested (or instanced in a cycle) deeper than 64")
        T = T @ _transform(node, self.path)
        for c in node:
            t = _tag(c)
            if t == "node":
                self._node(c, T)
            elif t == "instance_node":
                self._node(self._ref(c.get("url"), "node"), T)
            elif t == "instance_geometry":
                self._geometry(self._ref(c.get("url"), "geometry"), T)
        self._depth -= 1

    def _source(self, sid: str) -> np.ndarray:
        src = self._ref(sid, "source")
        arr = next((c for c in src if _tag(c) == "float_array"), None)
        if arr is None:
            raise ScenarioError(f"{self.path}: source {sid!r} has no float_array")
        a = _floats(arr.text, self.path)
        acc = next((e for e in src.iter() if _tag(e) == "accessor"), None)
        stride = int(acc.get("stride", "3")) if acc is not None else 3
        if stride < 3 or a.size % stride:
            raise ScenarioError(f"{self.path}: source {sid!r}: {a.size} numbers do not make stride-{stride} points")
        return a.reshape(-1, stride)[:, :3]

    def _geometry(self, geo, T: np.ndarray) -> None:
        mesh = next((c for c in geo if _tag(c) == "mesh"), None)
        if mesh is None:
            return
        for prim in mesh:
            kind = _tag(prim)
            if kind not in ("triangles", "polylist", "polygons"):
                continue  # lines and points have no area
            inputs = _children(prim, "input")
            offs = [int(i.get("offset", "0")) for i in inputs]
            width = max(offs) + 1 if offs else 1
            cols: dict[str, tuple[np.ndarray, int]] = {}
            for i, off in zip(inputs, offs):
                sem, src = i.get("semantic"), i.get("source", "")
                if sem == "VERTEX":
                    v = self._ref(src, "vertices")
                    for vi in _children(v, "input"):
                        cols.setdefault(vi.get("semantic"), (self._source(vi.get("source", "")), off))
                elif sem == "NORMAL":
                    cols["NORMAL"] = (self._source(src), off)
            if "POSITION" not in cols:
                raise ScenarioError(f"{self.path}: a <{kind}> without vertex positions")
            ps = _children(prim, "p")
            idx = np.concatenate([_floats(p.text, self.path) for p in ps]) if ps else np.zeros(0)
            if idx.size % width or (idx.size and (idx.min() < 0 or idx.max() != np.floor(idx.max()))):
                raise ScenarioError(f"{self.path}: a <{kind}>'s index list does not match its inputs")
            idx = idx.astype(np.int64).reshape(-1, width)
            counts = self._counts(prim, kind, len(idx))
            pos, po = cols["POSITION"]
            if len(idx) and idx[:, po].max() >= len(pos):
                raise ScenarioError(f"{self.path}: a <{kind}> indexes past its positions")
            P = pos[idx[:, po]] @ T[:3, :3].T + T[:3, 3]
            key = [P]
            if "NORMAL" in cols:
                nrm, no = cols["NORMAL"]
                if len(idx) and idx[:, no].max() >= len(nrm):
                    raise ScenarioError(f"{self.path}: a <{kind}> indexes past its normals")
                key.append(nrm[idx[:, no]])
            uniq = np.unique(np.hstack(key), axis=0)
            self.loaded.append(uniq[:, :3])
            tris = []
            start = 0
            for n in counts:  # fan-triangulate each polygon
                for k in range(1, n - 1):
                    tris.append((start, start + k, start + k + 1))
                start += n
            if tris:
                self.triangles.append(P[np.array(tris)])

    def _counts(self, prim, kind: str, n_idx: int) -> list[int]:
        if kind == "triangles":
            if n_idx % 3:
                raise ScenarioError(f"{self.path}: a <triangles> index count is not a multiple of 3")
            return [3] * (n_idx // 3)
        if kind == "polylist":
            vc = next((c for c in prim if _tag(c) == "vcount"), None)
            counts = [int(x) for x in _floats(vc.text if vc is not None else "", self.path)]
        else:
            counts = [len(_floats(p.text, self.path)) for p in _children(prim, "p")]
            counts = [c // max(1, len(_children(prim, "input"))) for c in counts]
        if sum(counts) != n_idx or min(counts, default=3) < 3:
            raise ScenarioError(f"{self.path}: a <{kind}>'s polygon sizes do not match its index list")
        return counts

    def plane_triangles(self) -> np.ndarray:
        """(m, 3, 2): every triangle on the planning plane (the file's x, z)."""
        return np.concatenate(self.triangles)[:, :, [0, 2]]

    def origin(self) -> np.ndarray:
        """The robot's origin on the plane: the mean of assimp's vertices, (x, z)."""
        return np.concatenate(self.loaded).mean(0)[[0, 2]]


# ---- footprints ----------------------------------------------------------------------------------
def footprint(tris: np.ndarray, tol: float):
    """The union of the triangles (m, 3, 2) with area above tol^2: (geometry, edge-on faces dropped)."""
    import shapely
    a = tris[:, 1] - tris[:, 0]
    b = tris[:, 2] - tris[:, 0]
    area2 = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    keep = area2 > 2 * tol * tol
    polys = shapely.polygons(np.concatenate([tris[keep], tris[keep][:, :1]], 1))
    return shapely.union_all(polys, grid_size=None), int((~keep).sum())


def simple_parts(geom, tol: float, fill_below: float) -> tuple[list[np.ndarray], dict]:
    """The polygons of `geom` as simple CCW vertex arrays: holes of area below `fill_below`
    filled, other holes split away (vertical cuts through them), parts thinner than tol dropped,
    vertices within tol of the line through their neighbours removed."""
    import shapely
    from shapely.geometry import LineString, Polygon
    from shapely.ops import split
    notes = {"holes_split": 0, "pockets_filled": 0, "slivers_dropped": 0}
    todo = [g for g in getattr(geom, "geoms", [geom]) if isinstance(g, Polygon) and not g.is_empty]
    out = []
    while todo:
        p = todo.pop()
        holes = [h for h in p.interiors if Polygon(h).area >= fill_below]
        notes["pockets_filled"] += len(p.interiors) - len(holes)
        p = Polygon(p.exterior, holes)
        if not holes:
            q = shapely.simplify(p, tol, preserve_topology=True)
            if q.is_empty or q.area <= tol * max(q.length, tol) or not isinstance(q, Polygon):
                notes["slivers_dropped"] += 1
                continue
            out.append(q)
            continue
        notes["holes_split"] += 1
        x = Polygon(holes[0]).representative_point().x
        (x0, y0, x1, y1) = p.bounds
        pieces = split(p, LineString([(x, y0 - 1), (x, y1 + 1)]))
        todo.extend(g for g in pieces.geoms if isinstance(g, Polygon))
    arrays = []
    for q in out:
        q = shapely.geometry.polygon.orient(q, 1.0)
        V = np.asarray(q.exterior.coords)[:-1]
        arrays.append(_drop_collinear(V, tol))
    return [V for V in arrays if len(V) >= 3], notes


def _drop_collinear(V: np.ndarray, tol: float) -> np.ndarray:
    """V without vertices within tol of the line through their neighbours (and without repeats)."""
    changed = True
    while changed and len(V) > 3:
        changed = False
        prev, nxt = np.roll(V, 1, 0), np.roll(V, -1, 0)
        e = nxt - prev
        L = np.hypot(e[:, 0], e[:, 1])
        d = np.abs(e[:, 0] * (V[:, 1] - prev[:, 1]) - e[:, 1] * (V[:, 0] - prev[:, 0])) / np.maximum(L, 1e-300)
        bad = np.flatnonzero((d <= tol) | (np.hypot(*(V - prev).T) <= tol))
        if len(bad):
            V = np.delete(V, bad[0], 0)
            changed = True
    return V


# ---- the scenario --------------------------------------------------------------------------------
def _num(x: float) -> str:
    return repr(float(x))


def _poly_toml(V: np.ndarray) -> str:
    return "[" + ", ".join(f"[{_num(x)}, {_num(y)}]" for x, y in V) + "]"


def import_problem(path: str) -> tuple[str, str]:
    """(scenario TOML, one-line report) for the OMPL.app problem file `path`."""
    cfg = read_cfg(path)
    robot_mesh, world_mesh = _Mesh(cfg["robot"]), _Mesh(cfg["world"])
    R = robot_mesh.plane_triangles() - robot_mesh.origin()
    W = world_mesh.plane_triangles()
    (vx0, vy0), (vx1, vy1) = cfg["volume"]
    size = max(vx1 - vx0, vy1 - vy0, float(np.ptp(W.reshape(-1, 2), 0).max()))
    tol = 1e-9 * size
    rgeom, r_edge = footprint(R, tol)
    robot_polys, rnotes = simple_parts(rgeom, tol, fill_below=0.0)
    if not robot_polys:
        raise ScenarioError(f"{cfg['robot']}: the robot has no footprint on the plane (x, z)")
    area = float(rgeom.area)
    wgeom, w_edge = footprint(W, tol)
    obstacles, wnotes = simple_parts(wgeom, tol, fill_below=area)
    reach = float(max(np.hypot(V[:, 0], V[:, 1]).max() for V in robot_polys))
    bounds = ((vx0 - reach, vx1 + reach), (vy0 - reach, vy1 + reach))
    lines = [f"# OMPL.app's {cfg['name']} ({os.path.basename(path)}), imported by `planarmp import omplapp`",
             "format = 1", f"name = {_toml_str(cfg['name'])}",
             f"description = {_toml_str(_description(cfg, reach))}", "",
             "[workspace]", f"bounds = [[{_num(bounds[0][0])}, {_num(bounds[0][1])}], "
                            f"[{_num(bounds[1][0])}, {_num(bounds[1][1])}]]", ""]
    for i, V in enumerate(obstacles):
        lines += ["[[obstacle]]", f"name = \"part {i}\"", f"vertices = {_poly_toml(V)}", ""]
    lines += ["[robot]", "type = \"car\""]
    if len(robot_polys) == 1:
        lines.append(f"shape = {_poly_toml(robot_polys[0])}")
    else:
        lines.append("shapes = [" + ", ".join(_poly_toml(V) for V in robot_polys) + "]")
    if cfg["control"] == "kinematic_car":
        lines += ["steering = \"reeds-shepp\"", f"turning_radius = {_num(KCAR_RADIUS)}"]
    lines.append("")
    for key, table in (("start", "[start]"), ("goal", "[[goal]]")):
        x, y, th = cfg[key]
        lines += [table, f"pose = [{_num(x)}, {_num(y)}, {_num(math.degrees(th))}]", ""]
    toml = "\n".join(lines)
    from .scene import parse_scenario
    parse_scenario(toml, f"{os.path.basename(path)} (imported)")  # every check a scenario gets
    changes = [f"{len(obstacles)} obstacle polygons", f"robot of {len(robot_polys)} polygon(s)"]
    for what, n in (("holes split", wnotes["holes_split"] + rnotes["holes_split"]),
                    ("pockets filled", wnotes["pockets_filled"]),
                    ("slivers dropped", wnotes["slivers_dropped"] + rnotes["slivers_dropped"]),
                    ("edge-on faces dropped", w_edge + r_edge)):
        if n:
            changes.append(f"{n} {what}")
    return toml + "\n", "; ".join(changes)


def _description(cfg: dict, reach: float) -> str:
    (x0, y0), (x1, y1) = cfg["volume"]
    kind = "the kinematic car (Reeds-Shepp, turning radius sqrt 3)" if cfg["control"] else "a rigid body in SE(2)"
    limit = f"; OMPL.app's time limit {cfg['time_limit']:g} s" if cfg["time_limit"] else ""
    return (f"OMPL.app's planar problem {cfg['name']}: {kind}; the pose's volume [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]"
            f" grown by the robot's reach {reach:.4g}{limit}")


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def read_path(path: str) -> np.ndarray:
    """The states (k, 3) of an OMPL.app solution file: one "x y yaw" line per waypoint."""
    try:
        with open(path, encoding="utf-8") as f:
            rows = [ln.split() for ln in f if ln.strip()]
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read the path: {exc}") from None
    for i, r in enumerate(rows):
        if len(r) < 3:
            raise ScenarioError(f"{path}: line {i + 1}: expected x y yaw, got {' '.join(r)!r}")
    try:
        Q = np.array([[float(v) for v in r[:3]] for r in rows])
    except ValueError:
        raise ScenarioError(f"{path}: a waypoint holds something that is not a number") from None
    if len(Q) < 2 or not np.isfinite(Q).all():
        raise ScenarioError(f"{path}: a path needs at least two finite waypoints")
    Q[:, 2] = (Q[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return Q
