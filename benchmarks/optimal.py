"""Optimising planners, hand and OMPL's, on the same checker and budget: every run optimises for
`--time-limit` seconds after its first solution is found... within the time limit (`max_time`
set to the limit), best cost recorded over time (`planarmp bench --progress`).

    python benchmarks/optimal.py [--runs 20] [--time-limit 10] [--jobs 2] [--scenarios a,b,...]
                                 [--tpcap DIR]  (TPCAP's cases 1, 7 and 19 from a directory of CaseN.csv)

Writes benchmarks/results/optimal.md (cost at fixed times, time to within 5% of the best cost
any run found) and docs/figures/optimal-*.png (median cost against time per scenario).
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil

from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENARIOS = ["seed-arm", "seed-arm5", "seed-car", "car-slot", "kinematic-chain-10", "parking-parallel"]
PLANNERS = ["aorrtc", "ompl:AORRTC", "ompl:RRTstar", "ompl:InformedRRTstar", "ompl:BITstar"]


def accepting(scenario: str, planners: list[str]) -> list[str]:
    """The planners that plan this scenario's robot (the others refuse it, e.g. aorrtc a car-like car)."""
    from planarmp.planners.registry import check_robot, get
    from planarmp.scenario.scene import load_scenario
    robot = load_scenario(scenario).robot
    out = []
    for p in planners:
        try:
            check_robot(get(p), robot)
        except Exception:
            continue
        out.append(p)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--tpcap", metavar="DIR", help="a directory of TPCAP CaseN.csv: cases 1, 7 and 19 join")
    ap.add_argument("--out", default="out/bench-optimal")
    args = ap.parse_args()
    from planarmp.scenario.tpcap import import_case
    scenarios = args.scenarios.split(",")
    if args.tpcap:
        os.makedirs(args.out + "-scenarios", exist_ok=True)
        for n in (1, 7, 19):
            toml, _ = import_case(os.path.join(args.tpcap, f"Case{n}.csv"))
            path = os.path.join(args.out + "-scenarios", f"Case{n}.toml")
            with open(path, "w") as f:
                f.write(toml)
            scenarios.append(path)
    planners = args.planners.split(",")
    tables, plots = [], []
    for sc in scenarios:
        these = accepting(sc, planners)
        out = os.path.join(args.out, os.path.splitext(os.path.basename(sc))[0])
        params = [f"{p}.max_time={args.time_limit:g}" for p in these]
        sweep([sc], these, args.runs, args.jobs, out, args.time_limit, params=params, extra=["--progress"])
        with open(os.path.join(out, "summary.md")) as f:
            text = f.read()
        lines = text[text.index("Best cost over time"):].splitlines()
        rows = [ln for ln in lines if ln.startswith("| ") and not ln.startswith("| scenario")]
        if not tables:
            tables = [ln for ln in lines if not ln.startswith("| ") or ln.startswith("| scenario")][:4]
        tables += rows
        plots += [(os.path.basename(out), os.path.join(out, "plots", n))
                  for n in os.listdir(os.path.join(out, "plots")) if n.startswith("progress-")]
    table = "\n".join(tables) + "\n"
    md = os.path.join(HERE, "results", "optimal.md")
    with open(md, "w") as f:
        f.write("# Optimising planners: best cost over time\n\n")
        f.write(f"`python benchmarks/optimal.py --runs {args.runs} --time-limit {args.time_limit:g} --jobs {args.jobs}"
                f" --scenarios {args.scenarios}{' --tpcap DIR' if args.tpcap else ''}` ({os.cpu_count()}-core "
                f"{platform.machine()}, Python {platform.python_version()}): each planner optimises until the time "
                f"limit (max_time = the limit), every run in its own worker (`planarmp bench --fresh-process "
                f"--progress`), on planarmp's compiled checker with certified motions. Cost: path length in the "
                f"robot's metric (joint radians summed for the arm, the car's weighted SE(2) distance or curve "
                f"length). OMPL reports its best cost while it optimises in its own metric: the same as "
                f"planarmp's for the arm (joint radians summed) and the car-like car (curve length); for the "
                f"holonomic car OMPL's SE(2) length |dxy| + rho |dtheta| is up to sqrt(2) longer than planarmp's "
                f"sqrt(|dxy|^2 + (rho dtheta)^2), so on seed-car and car-slot OMPL's costs before its time "
                f"limit read high, and only its last point (the returned path, costed in planarmp's metric) "
                f"compares exactly.\n\n")
        f.write(table)
    figs = os.path.join(ROOT, "docs", "figures")
    for scenario, path in plots:  # optimal-SCENARIO-goalK.png
        goal = os.path.basename(path).rsplit("-", 1)[-1]
        shutil.copy(path, os.path.join(figs, f"optimal-{scenario}-{goal}"))
    print(f"wrote {md}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
