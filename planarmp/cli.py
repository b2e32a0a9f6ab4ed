"""The `planarmp` command.  Every error: one line on stderr, exit status 2, no partial output."""
from __future__ import annotations

import argparse
import faulthandler
import os
import signal
import sys

from . import _io
from .errors import PlanarmpError, PlannerError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2
        sys.stderr.write(f"planarmp: error: {message}\n")
        raise SystemExit(2)


def parse_params(items: list[str]) -> dict[str, str]:
    out = {}
    for it in items or []:
        if "=" not in it:
            raise PlannerError(f"--param expects KEY=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def cmd_scenarios(args):
    from .scene import load_scenario, shipped_scenarios
    for name in shipped_scenarios():
        sc = load_scenario(name)
        print(f"{name:16s} {sc.robot.kind:7s} {len(sc.scene.obstacles)} obstacles, {len(sc.goals)} goal(s)")


def cmd_planners(args):
    from .planners import planners
    for name, spec in planners().items():
        print(f"{name}  [{', '.join(spec.robots)}]  {spec.description}")
        for p in spec.all_params:
            rng = f", in {p.range_text()}" if p.range_text() else ""
            print(f"    {p.name} ({p.type.__name__}, default {p.default!r}{rng}): {p.help}")


def cmd_show(args):
    from .scene import load_scenario
    from .viz import plot_problem
    sc = load_scenario(args.scenario)
    plot_problem(sc, args.out)
    print(f"wrote {args.out}")


def cmd_plan(args):
    from .planners import Problem, get, run
    from .planners.registry import check_robot, check_run_settings, check_tables, resolve_params
    from .scene import load_scenario
    sc = load_scenario(args.scenario)
    check_tables(sc.planner_params, f"{sc.source}: ")
    spec = get(args.planner)
    params = parse_params(args.param)
    check_run_settings(args.seed, args.time_limit, "--seed/--time-limit: ")
    check_robot(spec, sc.robot)
    resolve_params(spec, sc.planner_params, params)  # every value checked before anything runs
    outputs = check_outputs(args)
    goals = range(len(sc.goals)) if args.goal is None else [args.goal]
    if args.goal is not None and not 0 <= args.goal < len(sc.goals):
        raise PlannerError(f"--goal {args.goal} out of range (the scenario has {len(sc.goals)} goals)")
    results = []
    for gi in goals:
        res = run(Problem.from_scenario(sc, gi), spec.name, seed=args.seed, time_limit=args.time_limit,
                  params=params, scenario_params=sc.planner_params)
        results.append(res)
        status = (f"ok, length {res.path_length:.4g}, {len(res.states)} states" if res.success
                  else f"FAILED: {res.reason}")
        print(f"{sc.name} goal {gi} {spec.name}: {status} ({res.time_s:.3f} s, "
              f"{res.stats.get('collision_checks', 0)} collision checks)")
    with _io.OutputSet() as outs:  # every output file, or none
        if args.json:
            _io.write_json(outs.tmp(args.json), {"format": 1, "scenario": sc.name, "robot": sc.robot.kind,
                                                 "results": [r.to_json() for r in results]})
        if args.plot:
            from .viz import plot_result
            for r in results:
                plot_result(sc, r, outs.tmp(_per_goal(args.plot, r, len(results))))
        if args.animate:
            from .viz import animate_result
            for r in results:
                if r.success:
                    tmp = outs.tmp(_per_goal(args.animate, r, len(results)))
                    outputs.append(outs.retarget(tmp, animate_result(sc, r, tmp)))
    for out in outputs:
        print(f"wrote {out}")
    return 0 if all(r.success for r in results) else 1


def _per_goal(path: str, res, n: int) -> str:
    """`path`, or with several goals path-goalI.ext."""
    if n == 1:
        return path
    base, ext = os.path.splitext(path)
    return f"{base}-goal{res.goal_index}{ext}"


def check_outputs(args) -> list[str]:
    """Every output path of `plan` checked before planning (format, directory, permissions);
    one-line PlannerError otherwise.  Returns an empty list for the animations written."""
    for flag, kind in (("json", "json"), ("plot", "plot"), ("animate", "animation")):
        path = getattr(args, flag, None)
        if path is not None:
            why = _io.output_problem(path, kind)
            if why:
                raise PlannerError(f"--{flag} {why}")
    return []


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="planarmp", description="Motion planning for planar robots on OMPL")
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    sub.add_parser("scenarios", help="list the shipped scenarios").set_defaults(fn=cmd_scenarios)
    sub.add_parser("planners", help="list planners with their parameters").set_defaults(fn=cmd_planners)
    s = sub.add_parser("show", help="draw a scenario")
    s.add_argument("scenario")
    s.add_argument("--out", required=True)
    s.set_defaults(fn=cmd_show)
    s = sub.add_parser("plan", help="plan on a scenario (every goal, or --goal i)")
    s.add_argument("scenario")
    s.add_argument("--planner", required=True)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--time-limit", type=float, default=60.0)
    s.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    s.add_argument("--goal", type=int, default=None)
    s.add_argument("--json")
    s.add_argument("--plot")
    s.add_argument("--animate", metavar="OUT.mp4|OUT.gif")
    s.set_defaults(fn=cmd_plan)
    from .grid.cli import add_grid_commands
    add_grid_commands(sub)
    from .bench import add_bench_command
    add_bench_command(sub)
    from .web.serve import add_serve_command
    add_serve_command(sub)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rc = args.fn(args)
    except PlanarmpError as exc:
        sys.stderr.write(f"planarmp: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("planarmp: interrupted\n")
        return 130
    return int(rc or 0)


def entry() -> None:
    """The `planarmp` command: `main`, then exit without Python's teardown once OMPL is loaded,
    whose nanobind bindings otherwise print dozens of "leaked ..." lines at every exit (noise:
    the process is ending; every output file is already complete and closed).  `kill -USR1 PID`
    prints every thread's stack to stderr: where a long run is, without stopping it."""
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rc = main()
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    sys.exit(rc)


if __name__ == "__main__":
    entry()
