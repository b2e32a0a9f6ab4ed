"""TPCAP's cases as trajectories (`python benchmarks/tpcap.py DIR --trajectory`): per case and
car-like planner, over --runs seeds in this process (warm: one-time loading excluded), the
trajectory's duration, planning time (the path, then the trajectory), cusps, the largest steering
rate, beside the same path driven stop-and-steer (the path's own curve, every steering jump
steered at rest) and the bound: the time-optimal drive of the trajectory's own curve under |v|
and |a| alone, stopping at its cusps; every trajectory passes the independent check first
(benchmarks/_trajectory_check.py).  Writes benchmarks/results/tpcap-trajectory.md and a v-t / a-t / steer-t
/ steer-rate-t figure per case (benchmarks/results/tpcap-trajectory/CaseN.png).
"""
from __future__ import annotations

import os
import platform
import statistics
import time

import numpy as np
from _trajectory_check import problems

HERE = os.path.dirname(os.path.abspath(__file__))


def bound(sc, traj) -> float:
    """The time-optimal drive of the trajectory's own curve under |v| and |a| alone, at rest at
    its cusps: each stretch between cusps of length l takes 2 sqrt(l / a) below v^2 / a, else
    l / v + v / a."""
    S = np.asarray(traj.samples, float)
    t, V = S[:, 0], S[:, 4]
    travelled = np.r_[0.0, np.cumsum(0.5 * np.abs(V[1:] + V[:-1]) * np.diff(t))]
    cuts = np.searchsorted(t, np.r_[t[0], sorted(traj.cusp_times), t[-1]])
    lim = sc.robot.limits
    total = 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        length = travelled[b] - travelled[a]
        if length <= 0:
            continue
        direction = np.sign(V[a:b + 1].sum()) or 1.0
        v = lim.speed if direction > 0 else lim.reverse
        total += 2 * np.sqrt(length / lim.accel) if length <= v * v / lim.accel else length / v + v / lim.accel
    return float(total)


def run(scenarios: dict, planners: list[str], runs: int, time_limit: float, out_md: str, fig_dir: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import planarmp
    from planarmp.viz import plot_trajectory_panels
    os.makedirs(fig_dir, exist_ok=True)
    rows = []
    for name, sc in scenarios.items():
        for planner in planners:
            planarmp.plan(sc, planner=planner, seed=10_000, time_limit=time_limit)  # warm
            recs = []
            for seed in range(runs):
                t0 = time.perf_counter()
                res = planarmp.plan(sc, planner=planner, seed=seed, time_limit=time_limit)
                wall = time.perf_counter() - t0
                if not res.success or res.trajectory is None:
                    recs.append(None)
                    continue
                tr = res.trajectory
                bad = problems(sc, tr, 0)
                if bad:
                    print(f"{name} {planner} seed {seed}: the independent check refuses the trajectory: "
                          f"{'; '.join(bad)}", flush=True)
                    recs.append(None)
                    continue
                recs.append({"dur": tr.duration, "plan": res.time_s, "traj": res.stats["trajectory_s"], "wall": wall,
                             "cusps": res.stats.get("cusps", 0), "rate": float(np.abs(tr.column("steer_rate")).max()),
                             "sas": tr.stats["stop_and_steer_s"], "bound": bound(sc, tr), "res": res})
            ok = [r for r in recs if r is not None]
            med = (lambda k: statistics.median(r[k] for r in ok)) if ok else (lambda k: float("nan"))
            rows.append((name, planner, len(ok), runs, med("dur"), med("plan"), med("traj"), med("cusps"), med("rate"),
                         med("sas"), med("bound")))
            print(f"{name} {planner}: {len(ok)}/{runs}, duration {med('dur'):.1f} s (stop-and-steer {med('sas'):.1f}, "
                  f"bound {med('bound'):.1f}), planning {med('plan'):.3f} + {med('traj'):.3f} s", flush=True)
            if ok and planner == planners[0]:
                best = min(ok, key=lambda r: r["dur"])
                fig = plot_trajectory_panels(best["res"].trajectory, title=f"{name}: {planner}")
                fig.savefig(os.path.join(fig_dir, f"{name}.png"), dpi=90)
                plt.close(fig)
    with open(out_md, "w") as f:
        f.write("# TPCAP cases as trajectories\n\n")
        f.write(f"`python benchmarks/tpcap.py DIR --trajectory --runs {runs} --time-limit {time_limit:g}` "
                f"({os.cpu_count()}-core {platform.machine()}, Python {platform.python_version()}; TPCAP's car: "
                f"|v| <= 2.5 m/s, |a| <= 1 m/s^2, |steering rate| <= 0.5 rad/s, steering <= 0.75 rad). Medians over "
                f"the runs that parked with a trajectory the independent check accepts (the bicycle model integrated "
                f"from sample to sample, limits re-derived from the samples, the body clear every 2 cm: "
                f"benchmarks/_trajectory_check.py). Duration: the trajectory planarmp returns; stop-and-steer: the same path "
                f"driven on its own curve, stopping at every steering jump; bound: the time-optimal drive of the "
                f"trajectory's own curve under |v| and |a| alone, at rest at its cusps. Planning: the planner's time (hybrid-astar's includes building the trajectories it compares), then the time `make_trajectory` adds (0 when the planner's own trajectory is kept).\n\n")
        f.write("| case | planner | parked | duration [s] | stop-and-steer [s] | bound [s] | path [s] | trajectory [s] "
                "| cusps | max steer rate [rad/s] |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n")
        for name, planner, n, runs_, dur, plan_s, traj_s, cusps, rate, sas, bnd in rows:
            f.write(f"| {name} | {planner} | {n}/{runs_} | {dur:.1f} | {sas:.1f} | {bnd:.1f} | {plan_s:.3f} | "
                    f"{traj_s:.3f} | {cusps:.0f} | {rate:.2f} |\n")
        for planner in planners:
            mine = [r for r in rows if r[1] == planner]
            f.write(f"\n{planner}: {sum(r[2] for r in mine)}/{sum(r[3] for r in mine)} runs parked; sum over the "
                    f"cases of the median duration {sum(r[4] for r in mine):.0f} s (stop-and-steer "
                    f"{sum(r[9] for r in mine):.0f} s, bound {sum(r[10] for r in mine):.0f} s).\n")
    print(f"wrote {out_md}")
