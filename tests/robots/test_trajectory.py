"""Trajectories of car-like cars: drive limits in the scenario, the time-stamped samples
checked independently (`conftest.assert_trajectory_valid`), the CLI's --trajectory."""
import re
from importlib import resources

import numpy as np
import pytest
from conftest import cli
from oracle import assert_trajectory_valid

import planarmp
from planarmp.errors import PlannerError, ScenarioError
from planarmp.scenario.scene import parse_scenario
from planarmp.trajectory import trajectory
from planarmp.trajectory.profile import speeds

LIMITS = "wheelbase = 2.8\n[robot.limits]\nspeed = 2.5\naccel = 1.0\nsteer_rate = 0.5\n"


def with_limits(name: str, limits: str = LIMITS) -> str:
    text = (resources.files("planarmp") / "scenarios" / f"{name}.toml").read_text()
    return re.sub(r"(turning_radius = [0-9.]+\n)", lambda m: m[1] + limits, text, count=1)


def test_drive_limits_are_read_and_bad_ones_are_one_line_errors():
    sc = parse_scenario(with_limits("parking-parallel"), "pp.toml")
    lim = sc.robot.limits
    assert (lim.wheelbase, lim.speed, lim.accel, lim.steer_rate, lim.reverse) == (2.8, 2.5, 1.0, 0.5, 2.5)
    assert lim.max_steer(sc.robot.turning_radius) == pytest.approx(np.arctan(2.8 / sc.robot.turning_radius))
    for limits, words in (
            (LIMITS.replace("speed = 2.5", "speed = -1"), "robot.limits.speed: must be positive"),
            (LIMITS.replace("wheelbase = 2.8\n", ""), "robot.wheelbase: missing required key"),
            (LIMITS.replace("accel = 1.0\n", ""), "robot.limits.accel: missing required key"),
            (LIMITS + "warp = 9\n", "robot.limits.warp: unknown key"),
            (LIMITS.replace("wheelbase = 2.8", "wheelbase = 40"), "robot.wheelbase: must not exceed"),
            ("wheelbase = 2.8\n", "robot.limits: missing required table")):
        with pytest.raises(ScenarioError, match=re.escape(words)) as e:
            parse_scenario(with_limits("parking-parallel", limits), "pp.toml")
        assert "\n" not in str(e.value) and str(e.value).startswith("pp.toml: ")
    holo = (resources.files("planarmp") / "scenarios" / "seed-car.toml").read_text().replace(
        "width = 0.3\n", "width = 0.3\nwheelbase = 0.6\n", 1)
    with pytest.raises(ScenarioError, match="robot.wheelbase: only for a car-like car"):
        parse_scenario(holo, "seed-car")


def test_tpcap_cases_carry_tpcaps_limits():
    from planarmp.scenario import tpcap
    case = {"start": (0.0, 0.0, 0.0), "goal": (10.0, 3.0, 0.0), "obstacles": [], "offset": None,
            "bounds": ((-8.0, 18.0), (-8.0, 11.0))}
    sc = parse_scenario(tpcap.to_toml(case, "c", "c.csv"), "c")
    lim = sc.robot.limits
    assert (lim.wheelbase, lim.speed, lim.accel, lim.steer_rate) == (2.8, 2.5, 1.0, 0.5)
    assert lim.max_steer(sc.robot.turning_radius) == pytest.approx(0.75)


@pytest.mark.parametrize("name,planner", [("parking-parallel", "hybrid-astar"), ("three-point-turn", "hybrid-astar"),
                                          ("parking-parallel", "rrt"), ("dubins-slalom", "hybrid-astar"),
                                          ("parking-garage", "ompl:RRTConnect")])
def test_every_trajectory_passes_the_independent_check(name, planner):
    sc = parse_scenario(with_limits(name), name)
    res = planarmp.plan(sc, planner=planner, seed=2, time_limit=20)
    assert res.success, res.reason
    tr = res.trajectory
    assert tr is not None and tr.duration > 0
    assert_trajectory_valid(sc, 0, tr)
    # the stop-and-steer baseline drives the path's own curve: valid too, and never faster
    base = trajectory(sc.robot, sc.scene, res.states, smooth=False)
    assert_trajectory_valid(sc, 0, base)
    assert tr.duration <= base.duration + 1e-9 and tr.stats["stop_and_steer_s"] == pytest.approx(base.duration)
    for c in tr.cusp_times:  # at rest at each cusp, sampled there
        k = int(np.argmin(np.abs(tr.samples[:, 0] - c)))
        assert abs(tr.samples[k, 0] - c) < 1e-9 and tr.samples[k, 4] == 0
    assert len(tr.cusp_times) == res.stats["cusps"]


def test_the_profile_is_time_optimal_on_a_straight_line():
    """From rest to rest over L at |a| <= A, |v| <= V: L / V + V / A when L >= V^2 / A, else
    2 sqrt(L / A): the profile's times meet the bound, to its sampling (acceleration constant
    between samples 1/400 of L apart)."""
    from planarmp.spaces.limits import DriveLimits
    from planarmp.trajectory.profile import timeline
    lim = DriveLimits(2.8, 2.5, 1.0, 0.5)
    for L in (20.0, 3.0):
        s = np.linspace(0, L, 401)
        P = np.c_[s, np.zeros_like(s), np.zeros_like(s)]
        samples, _ = timeline([(1, s, P, np.zeros_like(s))], lim, 0.05)
        want = L / 2.5 + 2.5 if L >= 2.5 ** 2 else 2 * np.sqrt(L)
        assert want <= samples[-1, 0] <= want * (1 + 1e-4)
        v = speeds(s, np.zeros_like(s), 2.5, 1.0, 0.5)
        assert v.max() == pytest.approx(min(2.5, np.sqrt(L)), rel=1e-3)


def test_the_steering_rate_caps_the_speed_and_a_jump_is_steered_at_rest():
    v = speeds(np.array([0.0, 1.0, 2.0, 2.0, 3.0]), np.array([0.0, 0.0, 0.0, 0.6, 0.6]), 2.5, 1.0, 0.5)
    assert v[2] == 0 and v[3] == 0 and v[1] > 0 and v[4] == 0
    v = speeds(np.linspace(0, 10, 101), np.linspace(0, 0.5, 101), 2.5, 1.0, 0.5)  # 0.05 rad/m: |v| <= 10
    assert v.max() == pytest.approx(2.5, rel=1e-9)
    v = speeds(np.linspace(0, 10, 101), np.linspace(0, 5.0, 101), 2.5, 1.0, 0.5)  # 0.5 rad/m: |v| <= 1
    assert v.max() == pytest.approx(1.0, rel=1e-9)


def test_cli_writes_the_trajectory_and_refuses_a_robot_that_cannot_have_one(tmp_path):
    scene = tmp_path / "pp.toml"
    scene.write_text(with_limits("parking-parallel"))
    out = tmp_path / "t.csv"
    r = cli("plan", scene, "--planner", "hybrid-astar", "--seed", "1", "--trajectory", out, "--json", tmp_path / "r.json")
    assert r.returncode == 0, r.stderr
    head = out.read_text().splitlines()[0]
    assert head == "t,x,y,theta,v,a,steer,steer_rate"
    S = np.loadtxt(out, delimiter=",", skiprows=1)
    sc = parse_scenario(scene.read_text(), "pp")
    import json
    j = json.loads((tmp_path / "r.json").read_text())["results"][0]["trajectory"]
    assert j["columns"][0] == "t" and len(j["samples"]) == len(S)
    from planarmp.trajectory import Trajectory
    assert_trajectory_valid(sc, 0, Trajectory(S))
    for args, words in ((["seed-car", "--planner", "rrt"], "needs a car-like car"),
                        (["parking-parallel", "--planner", "hybrid-astar"], "needs the car's drive limits"),
                        ([scene, "--planner", "hybrid-astar", "--dt", "0.5"], "dt must be in (0, 0.1]")):
        bad = tmp_path / "bad.csv"
        r = cli("plan", *args, "--trajectory", bad)
        assert r.returncode == 2 and words in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert not bad.exists()
    with pytest.raises(PlannerError, match="needs a car-like car"):
        planarmp.plan("seed-car", planner="rrt", trajectory=True)


def test_an_animation_of_a_trajectory_plays_in_real_time():
    from planarmp.viz import MAX_TRAJECTORY_FRAMES, _trajectory_frames
    sc = parse_scenario(with_limits("parking-parallel"), "pp")
    tr = planarmp.plan(sc, planner="hybrid-astar", seed=1, time_limit=20).trajectory
    D, times, speed = _trajectory_frames(tr, 20)
    assert speed == 1.0 and len(D) == int(np.ceil(tr.duration * 20)) + 1 <= MAX_TRAJECTORY_FRAMES
    np.testing.assert_allclose(np.diff(times[:-1]), 0.05)
    np.testing.assert_allclose(D[0], sc.start, atol=1e-9)
    assert np.hypot(*(D[-1, :2] - sc.goals[0].state[:2])) < 0.05 * 2.5  # within a frame's travel


def test_the_drive_time_estimate_is_the_stop_and_steer_drive_of_the_paths_own_curve():
    """`trajectory.estimate`: exact for a straight line (the bang-bang bound); for a path with a
    cusp and arcs, between the bound under |v| and |a| (stopping at cusps) and the stop-and-steer
    drive of its own curve (which also stops at every steering jump)."""
    from planarmp.trajectory.estimate import drive_time, stretch_time
    assert stretch_time(20.0, 2.5, 1.0) == pytest.approx(20.0 / 2.5 + 2.5)
    assert stretch_time(3.0, 2.5, 1.0) == pytest.approx(2 * np.sqrt(3.0))
    sc = parse_scenario(with_limits("parking-parallel"), "pp")
    straight = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0]]) + [sc.start[0], sc.start[1], 0.0]
    assert drive_time(sc.robot, straight) == pytest.approx(2 * np.sqrt(6.0))
    res = planarmp.plan(sc, planner="hybrid-astar", seed=1, time_limit=20, for_time=False)
    assert res.stats["cusps"] >= 1
    own = trajectory(sc.robot, sc.scene, res.states, smooth=False)
    lim = sc.robot.limits
    bound = sum(stretch_time(L, lim.speed, lim.accel) for L in _stretch_lengths(sc.robot, res.states))
    est = drive_time(sc.robot, res.states)
    assert bound + 0.1 < est <= own.duration + 1e-6  # the steering counts, the jumps inside stretches stop no car


def _stretch_lengths(robot, Q):
    from planarmp.trajectory.estimate import pieces
    P = np.vstack([pieces(robot.curve(a, b)) for a, b in zip(Q[:-1], Q[1:])])
    cut = np.flatnonzero(np.diff(P[:, 1]) != 0) + 1
    return [float(P[part, 0].sum()) for part in np.split(np.arange(len(P)), cut)]


def test_hybrid_astar_keeps_the_path_that_drives_faster_and_its_trajectory():
    """With drive limits, hybrid-astar returns whichever of its length-polished path and its
    path shortcut for drive time drives faster, with that trajectory (reused by the result)."""
    sc = parse_scenario(with_limits("parking-parallel"), "pp")
    fast = planarmp.plan(sc, planner="hybrid-astar", seed=3, time_limit=20)
    short = planarmp.plan(sc, planner="hybrid-astar", seed=3, time_limit=20, for_time=False)
    assert fast.success and short.success
    assert fast.trajectory.drives(fast.states, 0.05)
    assert fast.trajectory.duration <= short.trajectory.duration + 1e-9
    assert_trajectory_valid(sc, 0, fast.trajectory)
    assert fast.make_trajectory() is fast.trajectory  # the planner's own, not built again
    assert fast.make_trajectory(dt=0.1) is not fast.trajectory or fast.trajectory.dt == 0.1


def test_hybrid_astars_cusp_and_steering_costs_come_from_the_drive_limits():
    """A cusp costs the distance at full speed of a stop, a start and a lock-to-lock turn of the
    wheels; a steering change that of a turn to full lock; without limits 1 and 0.1; a value given
    is kept."""
    from planarmp.planners.hybrid_astar import _maneuver_costs
    sc = parse_scenario(with_limits("parking-parallel"), "pp")
    lim, R = sc.robot.limits, sc.robot.turning_radius
    turn = np.arctan(2.8 / R) / 0.5
    assert _maneuver_costs(sc.robot, -1, -1) == pytest.approx((2.5 ** 2 / 1.0 + 2 * 2.5 * turn, 2.5 * turn))
    assert lim.max_steer(R) == pytest.approx(np.arctan(2.8 / R))
    assert _maneuver_costs(sc.robot, 3.0, 0.0) == (3.0, 0.0)
    plain = parse_scenario((resources.files("planarmp") / "scenarios" / "parking-parallel.toml").read_text(), "pp")
    assert _maneuver_costs(plain.robot, -1, -1) == (1.0, 0.1)
