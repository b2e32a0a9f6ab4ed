import json
import warnings

import numpy as np
import pytest
from conftest import cli
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as sp_dijkstra

from planarmp.errors import GridError
from planarmp.grid.mazes import make_maze
from planarmp.grid.search import ALGORITHMS, GridSearcher


def oracle_cost(B, s, g, conn):
    H, W = B.shape
    idx = np.arange(H * W).reshape(H, W)
    I, J, Wt = [], [], []
    moves = [(0, 1, 1.0), (1, 0, 1.0)] + ([(1, 1, np.sqrt(2)), (1, -1, np.sqrt(2))] if conn == 8 else [])
    for dr, dc, w in moves:
        for r in range(H):
            for c in range(W):
                r2, c2 = r + dr, c + dc
                if not (0 <= r2 < H and 0 <= c2 < W) or B[r, c] or B[r2, c2]:
                    continue
                if dr and dc and (B[r, c2] or B[r2, c]):
                    continue
                I.append(idx[r, c]); J.append(idx[r2, c2]); Wt.append(w)
    G = coo_matrix((Wt, (I, J)), shape=(H * W, H * W)).tocsr()
    return sp_dijkstra(G, directed=False, indices=idx[s])[idx[g]]


def check_moves(B, path, conn, s, g):
    assert tuple(path[0]) == s and tuple(path[-1]) == g
    for (r1, c1), (r2, c2) in zip(path[:-1], path[1:]):
        dr, dc = abs(r2 - r1), abs(c2 - c1)
        assert not B[r2, c2] and (dr, dc) != (0, 0) and max(dr, dc) == 1
        if dr and dc:
            assert conn == 8 and not B[r1, c2] and not B[r2, c1]


KINDS = ["seed", "density:0.3", "perfect", "braided"]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("conn", [4, 8])
def test_costs_match_scipy_oracle(kind, conn):
    rng = np.random.default_rng(0)
    for trial in range(40):
        n = int(rng.integers(5, 24))
        B = make_maze(n, kind, seed=trial)
        s, g = (n - 1, 0), (0, n - 1)
        ref = oracle_cost(B, s, g, conn)
        assert np.isfinite(ref), "a maze must have a start-goal path"
        gs = GridSearcher(B.shape)
        for alg in ALGORITHMS:
            if alg in ("jps", "jps+") and conn == 4:
                with pytest.raises(GridError, match="8-connected"):
                    gs.search(B, s, g, alg, conn)
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = gs.search(B, s, g, alg, conn)
            assert r.success
            check_moves(B, r.path, conn, s, g)
            steps = np.abs(np.diff(r.path, axis=0)).sum(1)
            assert r.cost == pytest.approx(np.where(steps == 2, np.sqrt(2), 1.0).sum())
            if r.optimal:
                assert r.cost == pytest.approx(ref), (alg, conn, n)
            else:
                assert alg == "astar-manhattan" and conn == 8 and r.cost >= ref - 1e-9


def test_random_grids_with_unreachable_goals():
    rng = np.random.default_rng(1)
    gs = GridSearcher((15, 15))
    for _ in range(60):
        B = rng.random((15, 15)) < 0.4
        B[14, 0] = B[0, 14] = False
        ref = oracle_cost(B, (14, 0), (0, 14), 4)
        for alg in ALGORITHMS:
            if alg in ("jps", "jps+"):  # 8-connected only: their own tests below
                continue
            r = gs.search(B, (14, 0), (0, 14), alg, 4)
            assert r.success == np.isfinite(ref)
            if r.success:
                assert r.cost == pytest.approx(ref)


def test_manhattan_on_8_warns():
    B = make_maze(20, "seed", seed=3)
    with pytest.warns(UserWarning, match="inadmissible"):
        r = GridSearcher(B.shape).search(B, (19, 0), (0, 19), "astar-manhattan", 8)
    assert r.optimal is False


def test_bad_cells():
    B = np.zeros((5, 5), bool)
    B[0, 4] = True
    gs = GridSearcher(B.shape)
    with pytest.raises(GridError, match="blocked"):
        gs.search(B, (4, 0), (0, 4), "dijkstra", 4)
    with pytest.raises(GridError, match="outside"):
        gs.search(B, (5, 0), (0, 3), "dijkstra", 4)


def test_a_star_expands_no_more_than_dijkstra():
    B = make_maze(80, "density:0.3", seed=2)
    gs = GridSearcher(B.shape)
    d = gs.search(B, (79, 0), (0, 79), "dijkstra", 8)
    for alg in ("astar-euclidean", "astar-octile"):
        assert gs.search(B, (79, 0), (0, 79), alg, 8).expansions <= d.expansions


def test_grid_plan_cli(tmp_path):
    m = tmp_path / "m.txt"
    m.write_text("S..#\n.#..\n...G\n")
    out = tmp_path / "r.json"
    p = cli("grid", "plan", "--map", str(m), "--algorithm", "astar-euclidean", "--json", str(out), "--plot", str(tmp_path / "p.png"))
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    assert r["success"] and r["cost"] == 5 and r["path"][0] == [0, 0] and r["path"][-1] == [2, 3]
    np.save(tmp_path / "b.npy", np.array([[1, 0], [0, 1]]))
    p = cli("grid", "plan", "--map", str(tmp_path / "b.npy"), "--algorithm", "dijkstra", "--json", str(tmp_path / "u.json"))
    assert p.returncode == 1 and json.loads((tmp_path / "u.json").read_text())["success"] is False
    for bad, msg in [("S.x\n...\n", "unexpected character"), ("S..\n..\n", "equal length")]:
        m.write_text(bad)
        p = cli("grid", "plan", "--map", str(m), "--algorithm", "dijkstra", "--json", str(tmp_path / "z.json"))
        assert p.returncode == 2 and msg in p.stderr and len(p.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "z.json").exists()
    p = cli("grid", "plan", "--map", str(tmp_path / "b.npy"), "--algorithm", "dijkstra", "--start", "0,0")
    assert p.returncode == 2 and "blocked" in p.stderr


def test_grid_bench_cli(tmp_path):
    p = cli("grid", "bench", "--sizes", "10,20", "--seeds", "2", "--repeats", "2", "--out", str(tmp_path), "--quiet")
    assert p.returncode == 0, p.stderr
    lines = (tmp_path / "grid.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 2 * 3
    for f in ("steps", "path_length", "time_s", "score", "expansions"):
        assert (tmp_path / f"{f}.png").stat().st_size > 1000


def assert_same_search(plus, r):
    """jps+ reads its jumps from tables but is jps's search: the same jump points expanded, the
    same path and cost."""
    assert (plus.algorithm, plus.success, plus.expansions) == ("jps+", r.success, r.expansions)
    assert np.array_equal(plus.path, r.path) and (plus.cost == r.cost or not r.success)
    assert plus.scanned > 0 and plus.prep_s > 0


@pytest.mark.parametrize("kind", ["seed", "density:0.1", "density:0.3", "perfect", "braided"])
@pytest.mark.parametrize("n", [10, 33, 64, 127])
def test_jps_returns_the_oracle_cost_with_legal_moves_and_fewer_expansions(kind, n):
    rng = np.random.default_rng(n)
    gs = GridSearcher((n, n))
    totals = [0, 0]  # expansions: jps, astar-octile
    for seed in range(3):
        B = make_maze(n, kind, seed=seed)
        free = np.argwhere(~B)
        pairs = [((n - 1, 0), (0, n - 1))] + [tuple(map(tuple, free[rng.choice(len(free), 2, replace=False)]))
                                              for _ in range(3)]
        for s, g in pairs:
            ref = oracle_cost(B, s, g, 8)
            r = gs.search(B, s, g, "jps", 8)
            a = gs.search(B, s, g, "astar-octile", 8)
            assert r.success == np.isfinite(ref)
            assert_same_search(gs.search(B, s, g, "jps+", 8), r)
            if not r.success:
                continue
            check_moves(B, r.path, 8, s, g)  # the full cell sequence, every move legal
            steps = np.abs(np.diff(r.path, axis=0)).sum(1)
            assert r.cost == pytest.approx(ref, abs=1e-9)
            assert r.cost == pytest.approx(np.where(steps == 2, np.sqrt(2), 1.0).sum())
            assert r.steps == len(r.path) - 1 and r.path_length == pytest.approx(r.cost)
            totals[0] += r.expansions
            totals[1] += a.expansions
    if n >= 64 and kind in ("seed", "density:0.1"):  # open grids: far fewer nodes enter the open list
        assert totals[0] < 0.5 * totals[1]


def test_jps_on_random_grids_with_unreachable_goals():
    rng = np.random.default_rng(7)
    gs = GridSearcher((20, 20))
    for _ in range(80):
        B = rng.random((20, 20)) < rng.uniform(0.2, 0.5)
        free = np.argwhere(~B)
        s, g = map(tuple, free[rng.choice(len(free), 2, replace=False)])
        ref = oracle_cost(B, s, g, 8)
        r = gs.search(B, s, g, "jps", 8)
        assert r.success == np.isfinite(ref)
        assert_same_search(gs.search(B, s, g, "jps+", 8), r)
        if r.success:
            check_moves(B, r.path, 8, s, g)
            assert r.cost == pytest.approx(ref)


def test_jps_pruning_intermediate_jump_points_keeps_costs_optimal_on_open_grids():
    """Open grids are where diagonal runs expand intermediate jump points on the spot (and
    where a later, cheaper path to one of them must reopen it): 250 random grids."""
    rng = np.random.default_rng(11)
    for _ in range(250):
        h, w = rng.integers(8, 40, 2)
        B = rng.random((h, w)) < rng.uniform(0.0, 0.15)
        free = np.argwhere(~B)
        s, g = map(tuple, free[rng.choice(len(free), 2, replace=False)])
        ref = oracle_cost(B, s, g, 8)
        gs = GridSearcher((h, w))
        r = gs.search(B, s, g, "jps", 8)
        assert r.success == np.isfinite(ref)
        assert_same_search(gs.search(B, s, g, "jps+", 8), r)
        if r.success:
            check_moves(B, r.path, 8, s, g)
            steps = np.abs(np.diff(r.path, axis=0)).sum(1)
            assert r.cost == pytest.approx(ref, abs=1e-9)
            assert r.cost == pytest.approx(np.where(steps == 2, np.sqrt(2), 1.0).sum(), abs=1e-9)


def test_classic_jps_forced_neighbour_would_cut_a_corner_here():
    """Moving right along row 1 past a blocked cell above (0, 2): classic JPS (corner cutting
    allowed) makes the cell diagonally ahead, (0, 3), a forced neighbour and steps there from
    (1, 2) -- a diagonal move past the blocked (0, 2), illegal under planarmp's rule.  Under the
    rule used here the forced neighbour is (0, 3) only by way of (1, 3); the path goes round."""
    B = np.zeros((3, 6), bool)
    B[0, 2] = True
    s, g = (1, 0), (0, 3)
    r = GridSearcher(B.shape).search(B, s, g, "jps", 8)
    check_moves(B, r.path, 8, s, g)
    assert r.cost == pytest.approx(oracle_cost(B, s, g, 8))
    classic_step = ((1, 2), (0, 3))
    (r1, c1), (r2, c2) = classic_step
    assert B[r2, c1]  # the move the classic rule would take cuts the blocked corner
    assert tuple(map(tuple, r.path)).count((1, 2)) == 1 and ((1, 2), (0, 3)) not in set(zip(map(tuple, r.path[:-1]),
                                                                                              map(tuple, r.path[1:])))


@pytest.mark.parametrize("shape", [(1, 1), (5, 8), (63, 64), (64, 64), (65, 130), (130, 65), (200, 333)])
def test_jps_column_bits_are_the_transposed_grids_row_bits(shape):
    from planarmp.grid.jps import column_bits, line_bits
    free = np.random.default_rng(shape[0]).random(shape) >= 0.3
    rows = line_bits(free)
    want = line_bits(np.ascontiguousarray(free.T))
    got = column_bits(rows, *shape)
    assert got.dtype == np.uint64 and np.array_equal(got, want)
    # bit j of word k of line i is cell 64 k + j; the padding is blocked
    i, j = shape[0] // 2, shape[1] - 1
    assert bool((rows[i, j // 64] >> np.uint64(j % 64)) & np.uint64(1)) == free[i, j]
    assert rows[:, -1].max() == 0 and got[:, -1].max() == 0


def test_jps_on_a_prepared_map_searches_exactly_as_with_its_own_preparation():
    """A JumpPointMap is prepared once; searches on it return what a search preparing its own
    bits returns (path, cost, expansions, cells scanned), with no preparation in their time.
    The map is a frozen copy, and other algorithms refuse it."""
    from planarmp.grid.jump_map import JumpPointMap
    rng = np.random.default_rng(5)
    for kind, n in (("seed", 90), ("density:0.3", 64), ("perfect", 41)):
        B = make_maze(n, kind, seed=1)
        jm = JumpPointMap.prepare(B)
        assert jm.shape == B.shape and jm.prep_s > 0 and not jm.blocked.flags.writeable
        gs = GridSearcher(B.shape)
        free = np.argwhere(~B)
        for _ in range(5):
            s, g = map(tuple, free[rng.choice(len(free), 2, replace=False)])
            own, on_map = gs.search(B, s, g, "jps", 8), gs.search(jm, s, g, "jps", 8)
            assert own.prep_s > 0 and on_map.prep_s == 0.0
            assert own.to_json()["prep_s"] == own.prep_s and "prep_s" not in gs.search(B, s, g, "dijkstra", 8).to_json()
            assert (on_map.success, on_map.cost, on_map.expansions, on_map.scanned) == \
                (own.success, own.cost, own.expansions, own.scanned)
            assert np.array_equal(on_map.path, own.path)
            if own.success:
                assert on_map.cost == pytest.approx(oracle_cost(B, s, g, 8), abs=1e-9)
        B[:] = True  # the prepared map kept its own copy
        assert not jm.blocked.all()
    with pytest.raises(GridError, match="prepared for jps and jps\\+, not astar-octile"):
        GridSearcher((41, 41)).search(jm, (0, 0), (1, 1), "astar-octile", 8)


def _naive_straight(free, r, c, dr, dc):
    """The jump from (r, c) along (dr, 0) or (0, dc), walked cell by cell: +k at the first cell
    with a forced neighbour (beside it free, the cell behind that one blocked), -k after k free
    cells before a wall."""
    H, W = free.shape
    ok = lambda a, b: 0 <= a < H and 0 <= b < W and free[a, b]
    k = 0
    while ok(r + dr, c + dc):
        r, c, k = r + dr, c + dc, k + 1
        for side in (-1, 1):
            sr, sc = (side, 0) if dr == 0 else (0, side)
            if ok(r + sr, c + sc) and not ok(r + sr - dr, c + sc - dc):
                return k
    return -k


def _naive_diagonal(free, straight, r, c, dr, dc):
    """The diagonal jump, walked: +k at the first cell whose straight jumps along dc or dr find a
    jump point (`straight`: the cells' walked straight jumps), -k after k legal moves."""
    H, W = free.shape
    ok = lambda a, b: 0 <= a < H and 0 <= b < W and free[a, b]
    k = 0
    while ok(r + dr, c + dc) and ok(r + dr, c) and ok(r, c + dc):
        r, c, k = r + dr, c + dc, k + 1
        if straight[(r, c, 0, dc)] > 0 or straight[(r, c, dr, 0)] > 0:
            return k
    return -k


@pytest.mark.parametrize("shape", [(1, 1), (3, 7), (17, 9), (30, 50), (9, 140)])
def test_jps_plus_tables_hold_the_jumps_walked_cell_by_cell(shape):
    """Every entry of the tables against the jump walked cell by cell (rows over 64 cells cross
    the bit sets' word boundaries)."""
    from planarmp.grid.jps_plus import DIRS
    from planarmp.grid.jump_map import JumpPointMap
    rng = np.random.default_rng(shape[1])
    for density in (0.0, 0.1, 0.35):
        B = rng.random(shape) < density
        free = ~B
        J = JumpPointMap.prepare(B, jump_tables=True).jumps
        assert J.shape == shape + (8,) and J.dtype == np.int16 and not J.flags.writeable
        cells = [tuple(rc) for rc in np.argwhere(free)]
        straight = {(r, c, dr, dc): _naive_straight(free, r, c, dr, dc) for r, c in cells
                    for dr, dc in DIRS if dr == 0 or dc == 0}
        for r, c in cells:
            for d, (dr, dc) in enumerate(DIRS):
                want = straight[(r, c, dr, dc)] if dr == 0 or dc == 0 else _naive_diagonal(free, straight, r, c, dr, dc)
                assert J[r, c, d] == want, (density, r, c, (dr, dc))


def test_jps_plus_on_a_prepared_map_is_its_own_search_without_the_preparation():
    from planarmp.grid.jump_map import JumpPointMap
    rng = np.random.default_rng(9)
    B = make_maze(80, "seed", seed=2)
    jm = JumpPointMap.prepare(B, jump_tables=True)
    gs = GridSearcher(B.shape)
    free = np.argwhere(~B)
    for _ in range(8):
        s, g = map(tuple, free[rng.choice(len(free), 2, replace=False)])
        own, on_map = gs.search(B, s, g, "jps+", 8), gs.search(jm, s, g, "jps+", 8)
        assert on_map.prep_s == 0.0 and own.prep_s > 0
        assert (on_map.success, on_map.cost, on_map.expansions, on_map.scanned) == \
            (own.success, own.cost, own.expansions, own.scanned)
        assert np.array_equal(on_map.path, own.path)
        assert on_map.cost == pytest.approx(oracle_cost(B, s, g, 8), abs=1e-9)
        js = on_map.to_json()
        assert js["table_reads"] == on_map.scanned and "cells_scanned" not in js
    with pytest.raises(GridError, match="no jump tables for jps\\+"):
        gs.search(JumpPointMap.prepare(B), (0, 0), (1, 1), "jps+", 8)
    with pytest.raises(GridError, match="8-connected"):
        gs.search(jm, (0, 0), (1, 1), "jps+", 4)


def test_jps_plus_refuses_tables_past_its_memory_limit(monkeypatch):
    from planarmp.grid import jps_plus
    B = np.zeros((40, 40), bool)
    monkeypatch.setattr(jps_plus, "MAX_TABLE_BYTES", 40 * 40 * 16 - 1)
    with pytest.raises(GridError, match="jps\\+ jump tables for a 40x40 grid would take .* use jps"):
        GridSearcher(B.shape).search(B, (0, 0), (39, 39), "jps+", 8)
    assert GridSearcher(B.shape).search(B, (0, 0), (39, 39), "jps", 8).success


def test_a_grid_too_large_for_32_bit_cell_indices_is_refused_before_any_allocation():
    with pytest.raises(GridError, match="32 bits; 2500000000 cells are too many"):
        GridSearcher((50000, 50000))  # 2.5 G cells: the records would take 40 GB; refused at once


def test_search_numbers_wrap_before_the_32_bit_stamps_do():
    """A searcher numbers its searches in its cells' 32-bit stamps; at the last number it forgets
    every earlier search instead of wrapping into stamps that would mark cells as reached."""
    from planarmp.grid import search as S
    B = make_maze(30, "density:0.3", seed=2)
    s, g = (29, 0), (0, 29)
    ref = {a: GridSearcher(B.shape).search(B, s, g, a, 8) for a in ("astar-octile", "jps", "dijkstra")}
    gs = GridSearcher(B.shape)
    gs.search(B, s, g, "astar-octile", 8)
    gs.cur = S._LAST_STAMP - 1  # the next search is the last one a stamp can hold
    for a, r in ref.items():
        got = gs.search(B, s, g, a, 8)
        assert (got.cost, got.expansions, got.path.tolist()) == (r.cost, r.expansions, r.path.tolist()), a
        assert 1 <= gs.cur <= S._LAST_STAMP
    assert gs.cur == 2  # the last number was used once, then the numbering started over
