"""The `planarmp bench` command's arguments (light: the sweep itself is imported when it runs)."""
from __future__ import annotations

from .._lazy import lazy_command

#: `--paths auto` records paths for sweeps with fewer runs than this
AUTO_PATHS_BELOW = 1000
#: the file of a bench directory that keeps each scenario's text
SCENARIOS_FILE = "scenarios.json"


def add_bench_command(sub) -> None:
    s = sub.add_parser("bench", help="compare planners on scenarios (OMPL benchmark log, SQLite, CSV, plots)")
    s.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="shipped names or TOML paths")
    s.add_argument("--planners", required=True,
                   help="comma-separated planner configurations: NAME or NAME[KEY=VALUE,...], e.g. "
                        "'ompl:PRM,ompl:PRM[checker=fcl]' (each configuration is its own planner in the results)")
    s.add_argument("--runs", type=int, default=20, help="runs per planner and goal (seeds SEED..SEED+runs-1)")
    s.add_argument("--seed", type=int, default=0, help="seed of the first run")
    s.add_argument("--time-limit", type=float, default=30.0, help="planner time limit per run [s]")
    s.add_argument("--param", action="append", default=[], metavar="PLANNER.KEY=VALUE",
                   help="parameter override for one planner (or KEY=VALUE for every planner declaring KEY)")
    s.add_argument("--hard-timeout", type=float, default=0.0, metavar="SECONDS",
                   help="kill a trial's process after this long (default: time limit + max(5, 50%%) + 15 s; "
                        "with --warm-run twice the time limit stands for the time limit)")
    s.add_argument("--goal", type=int, default=None, help="only this goal index (default: every goal)")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--jobs", type=int, default=1, help="trials run at once on this machine")
    s.add_argument("--resume", action="store_true",
                   help="run only the trials missing from DIR/runs.jsonl (a run made by other planarmp code counts "
                        "as missing)")
    s.add_argument("--resume-any-code", action="store_true",
                   help="with --resume: keep runs made by any version of planarmp's code (runs recorded without a "
                        "code version, or to re-run only some planners after a change)")
    s.add_argument("--scheduler", metavar="ADDRESS", help="run the trials on a Dask distributed scheduler")
    s.add_argument("--paths", choices=("auto", "on", "off"), default="auto",
                   help="keep each run's path in runs.jsonl for viewers such as `planarmp serve` "
                        f"(auto: on for sweeps under {AUTO_PATHS_BELOW} runs)")
    s.add_argument("--warm-run", action="store_true",
                   help="run each trial's planner once, untimed, in the trial's process before the timed run "
                        "(same problem, another seed), so that the timing excludes the process's one-time costs "
                        "(cold caches and lazy set-up; the fork's page faults are pre-paid without it) on every side "
                        "alike")
    s.add_argument("--fresh-process", action="store_true",
                   help="fork a process for every trial (default: each of the --jobs workers runs trial after "
                        "trial; every run seeds itself, so results are the same, but a worker's caches are warm)")
    s.add_argument("--quiet", action="store_true", help="no progress bar, no summary on stdout")
    s.add_argument("--progress", action="store_true",
                   help="cost over time: each run's best cost sampled into the OMPL log and results.db (Planner "
                        "Arena's convergence plot), a table in summary.md (cost at 0.1, 0.3, 1, 3, 10 s; time to "
                        "1.05x the best) and plots/progress-*.png")
    s.set_defaults(fn=lazy_command("planarmp.bench.cli", "cmd_bench"))
