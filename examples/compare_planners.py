"""Compare hand-written planners with OMPL's through `planarmp bench` (one isolated process
per trial; OMPL benchmark logs, results.db for Planner Arena, runs.csv, plots, summary).

1. the arm (seed-arm): hand prm / rrt against ompl:PRM / ompl:RRT / ompl:RRTConnect,
   rrt and ompl:RRT at the same 10-degree step;
2. the needle (both seed test cases, all goals): needle-lattice, needle-rrt and OMPL's
   control RRT / KPIECE1 / EST.

Usage: python examples/compare_planners.py [OUT_DIR] [--runs N] [--jobs N]"""
import argparse
import os

from planarmp.cli import main as planarmp


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="out/compare")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    common = ["--runs", str(args.runs), "--jobs", str(args.jobs)]
    for name, argv in (
            ("arm", ["seed-arm", "--planners", "prm,rrt,ompl:PRM,ompl:RRT,ompl:RRTConnect",
                     "--param", "rrt.step_deg=10", "--param", "ompl:RRT.step_deg=10",
                     "--param", "rrt.max_nodes=200000", "--time-limit", "120"]),
            ("needle", ["seed-needle-1", "seed-needle-2", "--planners",
                        "needle-lattice,needle-rrt,ompl-control:RRT,ompl-control:KPIECE1,ompl-control:EST",
                        "--time-limit", "20"])):
        out = os.path.join(args.out, name)
        extra = ["--resume"] if os.path.exists(os.path.join(out, "runs.jsonl")) else []
        print(f"\n== {name} ==", flush=True)
        rc = planarmp(["bench", *argv, *common, "--out", out, *extra])
        if rc:
            raise SystemExit(rc)


if __name__ == "__main__":
    main()
