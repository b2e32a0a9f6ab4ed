"""The `planarmp` command.  Every error: one line on stderr, exit status 2, no partial output."""
from __future__ import annotations

import argparse
import faulthandler
import os
import signal
import sys

from .. import outputs
from ..errors import PlanarmpError, PlannerError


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


#: the problems `planarmp scenarios --make` writes
MAKERS = ("kinematic-chain",)


def cmd_scenarios(args):
    if args.make is not None:
        return _make_scenario(args)
    if args.links is not None or args.out is not None:
        raise PlannerError("--links and -o go with --make")
    from ..scenario.scene import load_scenario, shipped_scenarios
    for name in shipped_scenarios():
        sc = load_scenario(name)
        print(f"{name:18s} {sc.robot.kind:7s} {len(sc.scene.outlines)} obstacles, {len(sc.goals)} goal(s)")


def _make_scenario(args):
    """Write a generated problem's scenario (to -o, or stdout); it is parsed first, so that
    what is written always loads."""
    from ..scenario.kinematic_chain import scenario_toml
    from ..scenario.scene import parse_scenario
    if args.links is None:
        raise PlannerError("--make kinematic-chain needs --links N")
    if args.out and (why := outputs.output_problem(args.out, "scenario")):
        raise PlannerError(f"-o {why}")
    try:
        text = scenario_toml(args.links)
    except ValueError as exc:
        raise PlannerError(str(exc)) from None
    parse_scenario(text, f"kinematic-chain-{args.links}.toml")
    if args.out:
        outputs.write_text(args.out, text)
        sys.stderr.write(f"planarmp: wrote {args.out}\n")
    else:
        sys.stdout.write(text)
    return 0


def cmd_planners(args):
    from ..planners import planners
    for name, spec in planners().items():
        print(f"{name}  [{', '.join(spec.robots)}]  {spec.description}")
        for p in spec.all_params:
            rng = f", in {p.range_text()}" if p.range_text() else ""
            print(f"    {p.name} ({p.type.__name__}, default {p.default!r}{rng}): {p.help}")


def cmd_show(args):
    from ..scenario.scene import load_scenario
    from ..viz import plot_problem
    sc = load_scenario(args.scenario)
    plot_problem(sc, args.out)
    print(f"wrote {args.out}")


def load_kernels(units) -> None:
    """Load the compiled kernels of `units` before any timer starts; when they must be compiled
    (a fresh install, a changed source), say so first, and show a progress bar past 3 s."""
    from ..jit import compiled
    todo = compiled.pending(units)
    est = compiled.estimate_s(todo)
    if not todo:
        return
    if est <= 0:
        compiled.warm_up(todo)
        return
    sys.stderr.write(f"planarmp: compiling kernels for this machine, once (~{est:.0f} s)\n")
    sys.stderr.flush()
    from tqdm import tqdm
    with tqdm(total=len(todo), desc="compiling", unit="unit", file=sys.stderr, delay=3, leave=False) as bar:
        def report(unit, seconds, fresh):
            bar.set_postfix_str(f"{unit[0]} ({unit[1]})", refresh=False)
            bar.update(1)
        compiled.warm_up(todo, report)


def cmd_plan(args):
    from ..planners.pipeline import prepare
    from ..scenario.scene import load_scenario
    req = prepare(load_scenario(args.scenario), args.planner, params=parse_params(args.param), seed=args.seed,
                  time_limit=args.time_limit, goal=args.goal, where="--seed/--time-limit: ")
    written = check_outputs(args)
    if args.trajectory:
        from ..trajectory.build import check_drivable
        check_drivable(req.scenario.robot, args.dt, where="--trajectory: ")
    load_kernels(req.units)
    sc, results = req.scenario, []
    for gi in req.goals:
        res = req.run_goal(gi)
        if args.trajectory and res.success:
            res.make_trajectory(dt=args.dt)
        results.append(res)
        status = (f"ok, length {res.path_length:.4g}, {len(res.states)} states" if res.success
                  else f"FAILED: {res.reason}")
        if res.trajectory is not None:
            status += f", trajectory {res.trajectory.duration:.2f} s"
        print(f"{sc.name} goal {gi} {req.spec.name}: {status} ({res.time_s:.3f} s, "
              f"{res.stats.get('collision_checks', 0)} collision checks)")
    with outputs.OutputSet() as outs:  # every output file, or none
        if args.json:
            outputs.write_json(outs.tmp(args.json), {"format": 1, "scenario": sc.name, "robot": sc.robot.kind,
                                                 "results": [r.to_json() for r in results]})
        if args.trajectory:
            for r in results:
                if r.trajectory is not None:
                    target = _per_goal(args.trajectory, r, len(results))
                    r.trajectory.to_csv(outs.tmp(target))
                    written.append(target)
        if args.plot:
            from ..viz import plot_result
            for r in results:
                plot_result(sc, r, outs.tmp(_per_goal(args.plot, r, len(results))))
        if args.animate:
            from ..viz import animate_result
            for r in results:
                if r.success:
                    tmp = outs.tmp(_per_goal(args.animate, r, len(results)))
                    written.append(outs.retarget(tmp, animate_result(sc, r, tmp)))
    for out in written:
        print(f"wrote {out}")
    return 0 if all(r.success for r in results) else 1


def cmd_warmup(args):
    from ..jit import compiled
    if args.all:
        units = compiled.all_units()
    else:
        from ..planners import get
        kernels = ["state-checker", *(k for p in args.planner or () for k in get(p).kernels)]
        kinds = args.robot or ["arm", "car", "carlike", "needle"]
        units = list(dict.fromkeys(u for kind in kinds for u in compiled.units_for(kernels, kind)))
    print(f"kernel cache: {compiled.cache_dir()}")
    built = []
    for unit in units:
        if unit not in compiled.pending(units):
            print(f"  loaded   {unit[0]:14s} {unit[1]:8s}")

    def report(unit, seconds, fresh):
        built.append(fresh)
        print(f"  {'compiled' if fresh else 'cached  '} {unit[0]:14s} {unit[1]:8s} {seconds:6.1f} s", flush=True)

    t = compiled.warm_up(units, report)
    if args.all:
        compiled.mark_all_built()
    print(f"{len(units)} kernel units ready ({sum(built)} compiled) in {t:.1f} s")
    return 0


def cmd_import_tpcap(args):
    from ..scenario.tpcap import import_case
    return _write_imported(args.out, args.case, import_case)


def cmd_import_omplapp(args):
    from ..scenario.omplapp import import_problem
    return _write_imported(args.out, args.problem, import_problem)


def _write_imported(out: str | None, source: str, convert) -> int:
    """A scenario imported from `source` by `convert(source) -> (toml, report)`: to `out`, or to
    standard output; the report on standard error.  A bad -o fails before anything is read."""
    if out and (why := outputs.output_problem(out, "scenario")):
        raise PlannerError(f"-o {why}")
    toml, report = convert(source)
    if out:
        outputs.write_text(out, toml)
        sys.stderr.write(f"planarmp: {source}: {report}; wrote {out}\n")
    else:
        sys.stdout.write(toml)
        sys.stderr.write(f"planarmp: {source}: {report}\n")
    return 0


def cmd_import_omplapp_path(args):
    """An OMPL.app solution file as a result file, its waypoints and motions checked."""
    import numpy as np

    from ..planners.base import Result
    from ..scenario.omplapp import read_path
    from ..scenario.scene import load_scenario
    from ..validity.batch import BatchChecker
    if why := outputs.output_problem(args.out, "json"):
        raise PlannerError(f"-o {why}")
    sc = load_scenario(args.scenario)
    Q = read_path(args.path)
    if sc.robot.kind not in ("car", "carlike"):
        raise PlannerError(f"--scenario {args.scenario}: an OMPL.app path is of an SE(2) body, not a {sc.robot.kind}")
    chk = BatchChecker(sc.robot, sc.scene)
    free = chk.valid_mask(Q)
    motions = chk.motions_valid(Q[:-1], Q[1:])
    length = float(np.sum(sc.robot.distance(Q[:-1], Q[1:])))
    res = Result(planner="omplapp-path", success=True, states=Q, path_length=length,
                 stats={"source": os.path.basename(args.path), "waypoints_free": int(free.sum()),
                        "motions_certified": int(motions.sum())})
    outputs.write_json(args.out, {"format": 1, "scenario": sc.name, "robot": sc.robot.kind,
                                  "results": [res.to_json()]})
    bad = np.flatnonzero(~free)
    verdict = "all free" if not len(bad) else f"{len(bad)} in collision (the first: waypoint {int(bad[0])})"
    sys.stderr.write(f"planarmp: {args.path}: {len(Q)} waypoints, {verdict}; {int(motions.sum())} of {len(motions)} "
                     f"motions certified free; length {length:.6g}; wrote {args.out}\n")
    return 1 if len(bad) else 0


def _per_goal(path: str, res, n: int) -> str:
    """`path`, or with several goals path-goalI.ext."""
    if n == 1:
        return path
    base, ext = os.path.splitext(path)
    return f"{base}-goal{res.goal_index}{ext}"


def check_outputs(args) -> list[str]:
    """Every output path of `plan` checked before planning (format, directory, permissions);
    one-line PlannerError otherwise.  Returns an empty list for the animations written."""
    for flag, kind in (("json", "json"), ("plot", "plot"), ("animate", "animation"), ("trajectory", "trajectory")):
        path = getattr(args, flag, None)
        if path is not None:
            why = outputs.output_problem(path, kind)
            if why:
                raise PlannerError(f"--{flag} {why}")
    return []


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="planarmp", description="Motion planning for planar robots on OMPL")
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    s = sub.add_parser("scenarios", help="list the shipped scenarios, or write a generated one (--make)")
    s.add_argument("--make", choices=MAKERS, help="write this problem's scenario (to -o, or stdout)")
    s.add_argument("--links", type=int, help="kinematic-chain: the number of links N (>= 3)")
    s.add_argument("-o", "--out", metavar="SCENARIO.toml", help="--make: the scenario file (default: print it)")
    s.set_defaults(fn=cmd_scenarios)
    sub.add_parser("planners", help="list planners with their parameters").set_defaults(fn=cmd_planners)
    s = sub.add_parser("show", help="draw a scenario")
    s.add_argument("scenario", help="a shipped scenario's name or a .toml file")
    s.add_argument("--out", required=True, metavar="OUT.png", help="the picture (.png, .svg, .pdf)")
    s.set_defaults(fn=cmd_show)
    s = sub.add_parser("plan", help="plan on a scenario (every goal, or --goal i)")
    s.add_argument("scenario", help="a shipped scenario's name or a .toml file")
    s.add_argument("--planner", required=True, help="a planner's name (`planarmp planners` lists them)")
    s.add_argument("--seed", type=int, default=0, help="the run's seed (default 0): the same seed, the same path")
    s.add_argument("--time-limit", type=float, default=60.0, metavar="S", help="seconds per goal (default 60)")
    s.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a planner parameter (repeatable); overrides the scenario's [planner.NAME] table")
    s.add_argument("--goal", type=int, default=None, metavar="I", help="plan only goal I (default: every goal)")
    s.add_argument("--json", metavar="OUT.json", help="write the result (scenario-format.md's result format)")
    s.add_argument("--plot", metavar="OUT.png", help="draw the scene and the path")
    s.add_argument("--animate", metavar="OUT.mp4|OUT.gif", help="animate the robot along the path")
    s.add_argument("--trajectory", metavar="OUT.csv",
                   help="a car-like car with drive limits: write the time-stamped trajectory "
                        "(t,x,y,theta,v,a,steer,steer_rate); also in --json; --plot/--animate show it")
    s.add_argument("--dt", type=float, default=0.05, metavar="S",
                   help="--trajectory: seconds between samples, in (0, 0.1] (default 0.05)")
    s.set_defaults(fn=cmd_plan)
    imp = sub.add_parser("import", help="write a scenario from another benchmark's problem file")
    isub = imp.add_subparsers(dest="import_kind", required=True, parser_class=_Parser)
    s = isub.add_parser("tpcap", help="a TPCAP parking case (CaseN.csv): rear-axle poses, TPCAP's car")
    s.add_argument("case", metavar="CaseN.csv")
    s.add_argument("-o", "--out", metavar="OUT.toml", help="the scenario file (default: print it)")
    s.set_defaults(fn=cmd_import_tpcap)
    s = isub.add_parser("omplapp", help="an OMPL.app planar problem (PROBLEM.cfg and its Collada meshes)")
    s.add_argument("problem", metavar="PROBLEM.cfg")
    s.add_argument("-o", "--out", metavar="OUT.toml", help="the scenario file (default: print it)")
    s.set_defaults(fn=cmd_import_omplapp)
    s = isub.add_parser("omplapp-path", help="an OMPL.app solution (X.path) as a result file, checked")
    s.add_argument("path", metavar="X.path")
    s.add_argument("--scenario", required=True, help="the imported scenario (.toml) the path solves")
    s.add_argument("-o", "--out", required=True, metavar="OUT.json", help="the result file")
    s.set_defaults(fn=cmd_import_omplapp_path)
    s = sub.add_parser("warmup", help="compile the kernels ahead of time (a container image, a cluster worker)")
    s.add_argument("--all", action="store_true", help="every kernel of every planner, robot and the grids")
    s.add_argument("--robot", action="append", choices=("arm", "car", "carlike", "needle"),
                   help="only this robot kind's checkers (repeatable; default: every robot)")
    s.add_argument("--planner", action="append", metavar="NAME", help="also this planner's kernels (repeatable)")
    s.set_defaults(fn=cmd_warmup)
    from ..grid.command import add_grid_commands
    add_grid_commands(sub)
    from ..bench import add_bench_command
    add_bench_command(sub)
    from ..web.serve import add_serve_command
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
    """The `planarmp` command: `main`, then the interpreter's exit handlers, and an exit without
    its teardown of every module and object: numba's and LLVM's take 0.15 s, a quarter of a warm
    plan, and OMPL's nanobind bindings print dozens of "leaked ..." lines there (noise: the
    process is ending; every output file is already complete and closed).  `kill -USR1 PID`
    prints every thread's stack to stderr: where a long run is, without stopping it."""
    import atexit
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    try:
        rc = main()
    except BrokenPipeError:  # the reader left (`planarmp planners | head -1`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        rc = 1
    if "threading" in sys.modules:  # as the interpreter's own exit: wait for non-daemon threads first
        import threading
        for t in threading.enumerate():
            if t is not threading.main_thread() and not t.daemon:
                t.join()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except OSError:
            pass
    os._exit(rc)


if __name__ == "__main__":
    entry()
