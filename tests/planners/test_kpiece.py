"""The hand-written KPIECE: its grid bookkeeping, its lazy tree's removals, and its paths (checked
with shapely, densely) on the arm, the self-colliding chain and the car."""
import numpy as np
import pytest
from oracle import assert_path_valid

from planarmp.planners import Problem, run
from planarmp.planners import kpiece_kernels as K
from planarmp.scenario.scene import load_scenario


def _grid(gx=4, gy=4, capacity=16):
    """An empty grid of unit cells from (0, 0) and node arrays for the bookkeeping kernels (a car:
    a state projects to its (x, y))."""
    rb = (np.zeros((4, 2)), True, 1.0, np.array([0.0, 4.0, 0.0, 4.0]))
    arrays = dict(Q=np.zeros((capacity, 3)), parent=np.full(capacity, -1, np.int64),
                  nxt=np.full(capacity, -1, np.int64), node_cell=np.full(capacity, -1, np.int64),
                  grid=np.full((gx, gy), -1, np.int64), cells=np.zeros((gx * gy, 6), np.int64),
                  cellf=np.zeros((gx * gy, 2)), st=np.array([0, 0, 0, 1, -1], np.int64))
    return rb, arrays


def _add(rb, a, i, xy, parent):
    a["Q"][i, :2] = xy
    a["st"][K.N_NODES] += 1
    K.add_node(i, parent, 1.0, rb, a["Q"], a["parent"], a["nxt"], a["node_cell"], a["grid"], np.zeros(2), 1.0,
               a["cells"], a["cellf"], a["st"])


def test_cells_count_their_neighbours_and_the_exterior():
    rb, a = _grid()
    for i, xy in enumerate([(3.5, 2.5), (2.5, 3.5), (1.5, 2.5), (2.5, 1.5)]):  # cells (3, 2), (2, 3), (1, 2), (2, 1)
        _add(rb, a, i, xy, i - 1)
    assert a["st"][K.N_CELLS] == 4
    assert a["cells"][:4, 4].tolist() == [0, 0, 0, 0] and a["st"][K.N_EXTERIOR] == 4  # no two adjacent
    _add(rb, a, 4, (2.2, 2.7), 0)  # cell (2, 2): the four others' neighbour
    c = a["grid"][2, 2]
    assert a["cells"][c, 4] == 4 and a["cells"][:4, 4].tolist() == [1, 1, 1, 1]
    assert a["st"][K.N_EXTERIOR] == 4  # the centre cell is interior (four neighbours), the rest exterior
    # importance: score / ((neighbours + 1) coverage selections)
    s, imp = a["cellf"][c]
    assert imp == pytest.approx(s / (5 * 1 * 1))


def test_removing_a_subtree_takes_out_exactly_its_nodes():
    rb, a = _grid()
    parents = [-1, 0, 1, 1, 0, 3, 4]  # 0 -> 1 -> {2, 3 -> 5}; 0 -> 4 -> 6
    for i, p in enumerate(parents):
        _add(rb, a, i, (0.5 + 0.5 * i, 0.5), p)
    flag = np.full(len(parents), K.CERTIFIED, np.int8)
    counts = a["cells"][:, 3].copy()
    K._remove_subtree(1, len(parents), a["parent"], flag, a["node_cell"], a["cells"], a["cellf"])
    assert [i for i in range(len(parents)) if flag[i] == K.DEAD] == [1, 2, 3, 5]
    K._remove_subtree(4, len(parents), a["parent"], flag, a["node_cell"], a["cells"], a["cellf"])
    assert [i for i in range(len(parents)) if flag[i] != K.DEAD] == [0]
    removed = np.zeros_like(counts)
    for i in range(1, len(parents)):
        removed[a["node_cell"][i]] += 1
    assert (a["cells"][:, 3] == counts - removed).all()  # each node left its cell once
    live_cells = a["cells"][: a["st"][K.N_CELLS], 3] > 0
    assert (a["cellf"][: a["st"][K.N_CELLS], 1][~live_cells] == -1.0).all()  # never selected again


@pytest.mark.parametrize("lazy", ["true", "false"])
def test_kpiece_paths_on_the_seed_arm_are_free(seed_arm, lazy):
    for seed in range(3):
        pb = Problem.from_scenario(seed_arm)
        res = run(pb, "kpiece", seed=seed, time_limit=60, params={"lazy": lazy},
                  scenario_params=seed_arm.planner_params)
        assert_path_valid(pb, res)


def test_kpiece_threads_the_kinematic_chain_horn():
    sc = load_scenario("kinematic-chain-10")
    for seed in range(3):
        pb = Problem.from_scenario(sc)
        res = run(pb, "kpiece", seed=seed, time_limit=60)
        assert_path_valid(pb, res)


def test_a_lazy_tree_that_meets_blocked_motions_removes_them_and_still_returns_a_free_path():
    """With one probe a motion the lazy tree adds often passes through the horn's walls or the
    chain itself; the path it returns is certified all the same."""
    sc = load_scenario("kinematic-chain-10")
    removed = 0
    for seed in range(2):
        pb = Problem.from_scenario(sc)
        res = run(pb, "kpiece", seed=seed, time_limit=60, params={"probes": 1})
        assert_path_valid(pb, res)
        removed += res.stats["removed"]
    assert removed > 0


def test_kpiece_drives_the_car_through_a_gap(seed_car):
    for seed in range(3):
        pb = Problem.from_scenario(seed_car)
        res = run(pb, "kpiece", seed=seed, time_limit=60, scenario_params=seed_car.planner_params)
        assert_path_valid(pb, res)


def test_kpiece_is_deterministic_per_seed(seed_arm):
    a = run(Problem.from_scenario(seed_arm), "kpiece", seed=7, scenario_params=seed_arm.planner_params)
    b = run(Problem.from_scenario(seed_arm), "kpiece", seed=7, scenario_params=seed_arm.planner_params)
    assert a.success and np.array_equal(a.states, b.states)
