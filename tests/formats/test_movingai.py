"""MovingAI maps and scenarios: read, write, generate, and run, checked against an independent
oracle (scipy's Dijkstra on the explicit 8-connected graph without corner cutting)."""
import csv
import json
import math

import numpy as np
import pytest
from conftest import cli
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from planarmp.errors import GridError
from planarmp.grid.movingai import (
    ScenProblem,
    make_map,
    map_text,
    random_problems,
    read_map,
    read_scen,
    write_map,
    write_scen,
)

MAP = """type octile
height 6
width 8
map
..@@....
.G.T..S.
..W.O...
@@@@.@@.
........
T......@
"""


def oracle(B: np.ndarray, start_xy, goal_xy) -> float:
    """Octile distance on the 8-connected grid without corner cutting, by scipy."""
    H, W = B.shape
    I, J, C = [], [], []
    for r in range(H):
        for c in range(W):
            if B[r, c]:
                continue
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = r + dr, c + dc
                    if (dr or dc) and 0 <= rr < H and 0 <= cc < W and not B[rr, cc]:
                        if dr and dc and (B[r, cc] or B[rr, c]):
                            continue
                        I.append(r * W + c)
                        J.append(rr * W + cc)
                        C.append(math.sqrt(2) if dr and dc else 1.0)
    G = coo_matrix((C, (I, J)), shape=(H * W, H * W)).tocsr()
    d = dijkstra(G, indices=start_xy[1] * W + start_xy[0])
    return float(d[goal_xy[1] * W + goal_xy[0]])


def test_a_map_reads_with_movingai_characters_and_coordinates(tmp_path):
    f = tmp_path / "t.map"
    f.write_text(MAP)
    B = read_map(str(f))
    assert B.shape == (6, 8)
    assert not B[1, 1] and not B[1, 6]  # G and S are passable
    assert B[0, 2] and B[1, 3] and B[2, 2] and B[2, 4] and B[5, 0]  # @ T W O T
    g = tmp_path / "back.map"
    write_map(str(g), B)
    assert (read_map(str(g)) == B).all() and g.read_text() == map_text(B)


def test_a_scenario_runs_at_the_oracles_optimum_and_reports_per_problem(tmp_path):
    f = tmp_path / "t.map"
    f.write_text(MAP)
    B = read_map(str(f))
    pairs = [((4, 0), (6, 5)), ((6, 1), (0, 4)), ((7, 0), (4, 3)), ((1, 4), (1, 4))]
    probs = [ScenProblem(int(oracle(B, s, g) // 4), "t.map", 8, 6, s, g, oracle(B, s, g)) for s, g in pairs]
    assert all(math.isfinite(p.optimal) for p in probs)
    write_scen(str(tmp_path / "t.map.scen"), probs)
    assert read_scen(str(tmp_path / "t.map.scen")) == [
        ScenProblem(p.bucket, p.map, p.width, p.height, p.start, p.goal, round(p.optimal, 8)) for p in probs]
    out = tmp_path / "out"
    p = cli("grid", "bench", "--scen", tmp_path / "t.map.scen", "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(out / "queries.csv")))
    assert len(rows) == 4 * len(probs) and {r["algorithm"] for r in rows} == {"astar-octile", "dijkstra", "jps", "jps+"}
    assert set(rows[0]) >= {"algorithm", "cost", "optimal", "time_s", "expansions"}
    assert all(r["ok"] == "True" and abs(float(r["cost"]) - float(r["optimal"])) <= 1e-6 for r in rows)
    summary = (out / "summary.md").read_text()
    assert "16 of 16 queries at the scenario's optimal length" in summary and "jps+" in summary
    assert (out / "time-per-bucket.png").stat().st_size > 1000
    # a wrong optimum is reported per problem, and the command fails
    bad = [ScenProblem(p.bucket, p.map, p.width, p.height, p.start, p.goal, p.optimal + (i == 1)) for i, p in
           enumerate(probs)]
    write_scen(str(tmp_path / "t.map.scen"), bad)
    p = cli("grid", "bench", "--scen", tmp_path / "t.map.scen", "--out", tmp_path / "o2", "--quiet",
            "--algorithms", "astar-octile,jps")
    assert p.returncode == 1
    assert p.stderr.count("\n") == 2 and "problem 1 ((6, 1) -> (0, 4)) astar-octile" in p.stderr


def test_grid_plan_takes_movingai_coordinates_for_a_map(tmp_path):
    f = tmp_path / "t.map"
    f.write_text(MAP)
    out = tmp_path / "r.json"
    p = cli("grid", "plan", "--map", f, "--algorithm", "astar-octile", "--connectivity", "8", "--start", "6,1",
            "--goal", "0,4", "--json", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["path"][0] == [1, 6] and d["path"][-1] == [4, 0]  # [row, col] = [y, x]
    assert abs(d["cost"] - oracle(read_map(str(f)), (6, 1), (0, 4))) < 1e-9


@pytest.mark.parametrize("text,match", [
    ("type octile\nheight 2\nwidth 2\n..\n..\n", "expected 'type octile'"),
    ("type octile\nwidth 2\nmap\n..\n..\n", "header lacks 'height'"),
    ("type octile\nheight 2\nwidth x\nmap\n..\n..\n", "must be integers"),
    ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "map row 1 (line 6) has 2 characters, width is 3"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", "map row 1, column 1: unknown character 'x'"),
    ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "height 3, but 2 map rows"),
    ("type hex\nheight 1\nwidth 1\nmap\n.\n", "map type 'hex'"),
])
def test_bad_maps_are_one_line_errors(tmp_path, text, match):
    f = tmp_path / "bad.map"
    f.write_text(text)
    with pytest.raises(GridError, match=match.replace("(", r"\(").replace(")", r"\)")):
        read_map(str(f))
    p = cli("grid", "plan", "--map", f, "--algorithm", "jps", "--connectivity", "8")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and str(f) in p.stderr


@pytest.mark.parametrize("kind", ["maze:1", "maze:4", "rooms:8", "random:0.3"])
def test_generated_kinds_round_trip_and_their_optima_match_the_oracle(tmp_path, kind):
    B = make_map(kind, 48, seed=3)
    assert B.shape == (48, 48) and 0.05 < B.mean() < 0.95
    f = tmp_path / "g.map"
    p = cli("grid", "maze", "--size", 48, "--kind", kind, "--seed", 3, "--out", f, "--problems", 12)
    assert p.returncode == 0, p.stderr
    assert (read_map(str(f)) == B).all()
    probs = read_scen(str(f) + ".scen")
    assert len(probs) == 12 and all(q.map == "g.map" and (q.width, q.height) == (48, 48) for q in probs)
    for q in probs:
        assert abs(q.optimal - oracle(B, q.start, q.goal)) <= 1e-6 and q.bucket == int(q.optimal // 4)


def test_mazes_have_their_corridor_width_and_rooms_their_doors():
    B = make_map("maze:3", 33, seed=1)
    free_rows = [r for r in range(33) if not B[r].all()]
    assert B[0].all() and B[-1].all() and B[:, 0].all()  # walled
    assert any((~B[r, 1:4]).all() for r in free_rows)  # 3-wide corridors exist
    R = make_map("rooms:8", 37, seed=1)
    assert R[9, 1:9].sum() < 8  # a door in the wall below the first room
    assert len(random_problems(R, 5, np.random.default_rng(0), "r.map")) == 5
