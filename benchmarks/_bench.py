"""One `planarmp bench` sweep from a benchmark script: run it (resuming a partial one), return its records."""
from __future__ import annotations

import json
import os
import subprocess
import sys


def sweep(scenarios, planners, runs: int, jobs: int, out: str, time_limit: float, params=(), env=None,
          extra=()) -> list[dict]:
    """`planarmp bench SCENARIOS --planners P,... --runs R --jobs J --time-limit T --out OUT
    --fresh-process` (with `--param` for each of `params`); resumes when OUT already holds runs."""
    cmd = [sys.executable, "-m", "planarmp.cli", "bench", *scenarios, "--planners", ",".join(planners),
           "--runs", str(runs), "--jobs", str(jobs), "--time-limit", str(time_limit), "--out", out, "--quiet",
           "--fresh-process"]  # as the published tables were measured
    for p in params:
        cmd += ["--param", p]
    cmd += list(extra)
    if os.path.exists(os.path.join(out, "runs.jsonl")):
        cmd.append("--resume")
    subprocess.run(cmd, check=True, env=env)
    with open(os.path.join(out, "runs.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]
