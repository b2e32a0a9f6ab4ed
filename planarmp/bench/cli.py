"""`planarmp bench SCENARIO... --planners A,B --runs N --out DIR [--jobs N] [--resume]
[--scheduler ADDRESS]`: every (scenario, goal, planner, run) trial in a worker process."""
from __future__ import annotations

import json
import os
import sys
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import replace

from .. import outputs
from ..errors import PlannerError
from . import trial
from .command import AUTO_PATHS_BELOW, SCENARIOS_FILE
from .ompl_log import build_db, write_log
from .report import plots, summary, write_csv
from .store import RunStore
from .trial import Trial, code_version, fingerprint, run_forked, run_isolated, without_code


def parse_overrides(items, planners) -> dict[str, dict[str, str]]:
    """--param PLANNER.KEY=VALUE (planner names contain no dots) or KEY=VALUE for all."""
    from ..planners import get
    out: dict[str, dict[str, str]] = {p: {} for p in planners}
    for it in items:
        if "=" not in it:
            raise PlannerError(f"--param expects PLANNER.KEY=VALUE, got {it!r}")
        lhs, val = (x.strip() for x in it.split("=", 1))
        planner, _, key = lhs.rpartition(".")
        if planner:
            if planner not in out:
                raise PlannerError(f"--param {it!r}: planner {planner!r} is not in --planners")
            if get(planner).param(key) is None:
                raise PlannerError(f"--param {it!r}: planner {planner!r} has no parameter {key!r}")
            out[planner][key] = val
        else:
            takers = [p for p in planners if get(p).param(key) is not None]
            if not takers:
                raise PlannerError(f"--param {it!r}: no planner in --planners has a parameter {key!r}")
            for p in takers:
                out[p][key] = val
    return out


def parse_configs(text: str) -> list[tuple[str, dict[str, str]]]:
    """'A,B[k=v,k2=v2],C' -> [(A, {}), (B, {k: v, k2: v2}), (C, {})]; commas inside brackets
    separate parameters, not planners."""
    items, depth, cur = [], 0, ""
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
            if depth < 0:
                raise PlannerError(f"--planners {text!r}: unbalanced ']'")
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    if depth != 0:
        raise PlannerError(f"--planners {text!r}: unbalanced '['")
    items.append(cur)
    out = []
    for it in (i.strip() for i in items):
        if not it:
            continue
        name, params = it, {}
        if "[" in it:
            if not it.endswith("]"):
                raise PlannerError(f"--planners: {it!r}: expected NAME[KEY=VALUE,...]")
            name, body = it[:-1].split("[", 1)
            for kv in filter(None, (x.strip() for x in body.split(","))):
                if "=" not in kv:
                    raise PlannerError(f"--planners: {it!r}: expected KEY=VALUE, got {kv!r}")
                k, v = (x.strip() for x in kv.split("=", 1))
                params[k] = v
        out.append((name.strip(), params))
    if not out:
        raise PlannerError("--planners is empty")
    return out


def make_trials(args) -> list[Trial]:
    from ..planners.pipeline import prepare
    from ..planners.registry import check_run_settings, get, resolve_params
    from ..scenario.scene import load_scenario, resolve_scenario
    if args.runs < 1:
        raise PlannerError("--runs must be at least 1")
    if args.jobs < 1:
        raise PlannerError("--jobs must be at least 1")
    if args.runs > 1_000_000:
        raise PlannerError(f"--runs must be at most 1000000, got {args.runs}")
    if args.jobs > 1024:
        raise PlannerError(f"--jobs must be at most 1024, got {args.jobs}")
    check_run_settings(args.seed, args.time_limit, "--seed/--time-limit: ")
    check_run_settings(args.seed + args.runs - 1, args.time_limit, "--seed + --runs - 1: ")
    if not (0 <= args.hard_timeout <= 1e7):  # also refuses nan
        raise PlannerError(f"--hard-timeout must be in [0, 1e7] seconds (0: the default), got {args.hard_timeout!r}")
    configs = parse_configs(args.planners)
    names = list(dict.fromkeys(n for n, _ in configs))
    for n, cp in configs:
        spec = get(n)
        for k in cp:
            if spec.param(k) is None:
                raise PlannerError(f"--planners: planner {n!r} has no parameter {k!r} "
                                   f"(known: {', '.join(p.name for p in spec.all_params)})")
    overrides = parse_overrides(args.param, names)
    configs = [(get(n), {**overrides[n], **cp}) for n, cp in configs]
    if len({(s.name, json.dumps(p, sort_keys=True)) for s, p in configs}) < len(configs):
        raise PlannerError("--planners names the same configuration twice")
    trials, code = [], code_version()
    for ref in args.scenarios:
        sc = load_scenario(ref)  # validates; errors name the file
        shipped = ref in _shipped()
        src = ref if shipped else os.path.abspath(ref)
        content = resolve_scenario(ref)[1]
        text = "" if shipped else content  # sent to the workers: no shared files needed
        for spec, params in configs:
            try:  # every value of every trial checked before any runs, as `plan` checks its one
                req = prepare(sc, spec.name, params=params, seed=args.seed, time_limit=args.time_limit,
                              goal=args.goal, where="--seed/--time-limit: ")
            except PlannerError as exc:
                raise PlannerError(f"{sc.name}: {exc}") from None
            fp = fingerprint(content, resolve_params(spec, sc.planner_params, params), args.time_limit)
            for g in req.goals:
                for r in range(args.runs):
                    trials.append(Trial(src, g, spec.name, r, args.seed + r, float(args.time_limit),
                                        dict(params), float(args.hard_timeout), text, fp, code=code))
    keep = args.paths == "on" or (args.paths == "auto" and len(trials) < AUTO_PATHS_BELOW)
    if keep or args.warm_run:
        trials = [replace(t, record_path=keep, warm_run=args.warm_run) for t in trials]
    # interleave: run 0 of every planner, then run 1, ... so that load drift hits all alike
    order = sorted(range(len(trials)), key=lambda i: (trials[i].run, i))
    return [trials[i] for i in order]


def scenario_texts(trials: list[Trial]) -> dict[str, str]:
    """Each trial's scenario (as records name it) -> its TOML text, so a viewer of the output
    directory can draw every run without reading files elsewhere."""
    from ..scenario.scene import resolve_scenario
    out: dict[str, str] = {}
    for t in trials:
        if t.scenario not in out:
            out[t.scenario] = t.scenario_text or resolve_scenario(t.scenario)[1]
    return out


def _read_json_object(path: str) -> dict:
    """A JSON object file's content, {} when absent or not an object of strings."""
    try:
        with open(path, encoding="utf-8") as f:
            d = json.load(f)
    except (OSError, ValueError):
        return {}
    return {k: v for k, v in d.items() if isinstance(v, str)} if isinstance(d, dict) else {}


def _shipped():
    from ..scenario.scene import shipped_scenarios
    return set(shipped_scenarios())


def _run_local(todo, jobs, on_done, fresh: bool = False):
    """Run the trials `jobs` at a time.  On Ctrl-C: queued trials are cancelled, running ones
    killed (they poll trial.STOP), and KeyboardInterrupt goes on to the caller."""
    if todo:
        from ..jit import compiled
        units = trial.kernel_units(todo)
        est = compiled.estimate_s(units)
        if est > 0:
            sys.stderr.write(f"planarmp: compiling kernels for this machine, once (~{est:.0f} s)\n")
        trial.start_server(units)
    pool = ThreadPoolExecutor(max_workers=jobs)
    try:
        futs = [pool.submit(run_forked, t, fresh) for t in todo]
        for f in as_completed(futs):
            on_done(f.result())
    except KeyboardInterrupt:
        trial.STOP.set()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        trial.close_workers()


def _run_dask(todo, address, on_done):
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise PlannerError("--scheduler needs dask.distributed: pip install 'planarmp[cluster]'") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise PlannerError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
    futs = []
    try:
        futs = [client.submit(run_isolated, t, key=f"planarmp-{i}-{t.key}", pure=False) for i, t in enumerate(todo)]
        for f in dask_completed(futs):
            on_done(f.result())
    except KeyboardInterrupt:
        client.cancel(futs)
        raise
    finally:
        client.close()


def cmd_bench(args) -> int:
    if (why := outputs.output_dir_problem(args.out)) is not None:
        raise PlannerError(f"--out {why}")
    trials = make_trials(args)
    os.makedirs(args.out, exist_ok=True)
    store = RunStore(os.path.join(args.out, "runs.jsonl"))
    if args.resume_any_code and not args.resume:
        raise PlannerError("--resume-any-code completes a sweep: give --resume with it")
    if store.exists() and not args.resume:
        raise PlannerError(f"{args.out} already holds results (runs.jsonl): pass --resume to complete them, "
                           f"or choose another --out")
    for line, why in store.repair():
        sys.stderr.write(f"planarmp: {store.path}:{line}: damaged record ({why}); its trial runs again\n")
    texts = os.path.join(args.out, SCENARIOS_FILE)
    known = _read_json_object(texts)
    outputs.write_json(texts, {**known, **scenario_texts(trials)})
    same = without_code if args.resume_any_code else (lambda key: key)  # which stored run is this trial's
    done = {same(r["key"]) for r in store.load()}
    todo = [t for t in trials if same(t.key) not in done]
    bar = None
    if not args.quiet:
        from tqdm import tqdm
        bar = tqdm(total=len(trials), initial=len(trials) - len(todo), desc="bench", unit="run", file=sys.stderr)

    def on_done(rec):
        if rec is None:  # interrupted before it finished
            return
        store.append(rec)
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(f"{rec['planner']} {'ok' if rec['success'] else rec['status']}", refresh=False)

    interrupted = False
    try:
        if args.scheduler:
            _run_dask(todo, args.scheduler, on_done)
        else:
            _run_local(todo, args.jobs, on_done, args.fresh_process)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    wanted = {same(t.key) for t in trials}
    latest = {}  # a trial's newest record (with --resume-any-code, one run by this code over an older one)
    for r in store.load():
        if same(r["key"]) in wanted:
            latest[same(r["key"])] = r
    records = list(latest.values())
    if interrupted:
        sys.stderr.write(f"planarmp: interrupted: {len(records)} of {len(trials)} trials finished; reports "
                         f"written for them, --resume runs the rest\n")
    if records:
        finish(args.out, records, args.time_limit, quiet=args.quiet, progress=args.progress)
    return 130 if interrupted else 0


def finish(out: str, records: list[dict], time_limit: float, quiet: bool = False, progress: bool = False) -> None:
    """Logs, results.db, runs.csv, summary.md and plots from the records; `progress`: cost over
    time too (in the logs and the db, a table in summary.md, plots/progress-*.png)."""
    logs_dir = os.path.join(out, "logs")
    os.makedirs(logs_dir, exist_ok=True)
    logs = []
    for exp in sorted({(r["scenario"], r["goal_index"]) for r in records}):
        rs = [r for r in records if (r["scenario"], r["goal_index"]) == exp]
        name = f"{os.path.splitext(os.path.basename(exp[0]))[0]}-goal{exp[1]}"
        path = os.path.join(logs_dir, name + ".log")
        write_log(path, name, rs, time_limit, f"planarmp scenario {exp[0]}, goal {exp[1]}", progress=progress)
        logs.append(path)
    build_db(os.path.join(out, "results.db"), logs)
    write_csv(os.path.join(out, "runs.csv"), records)
    table = summary(records)
    if progress:
        from . import progress as prog
        from .report import _groups
        groups = _groups(records)
        table += "\n\nBest cost over time (unsolved runs count as inf):\n\n" + prog.summary(groups, time_limit)
        prog.plot(os.path.join(out, "plots"), groups, time_limit)
    outputs.write_text(os.path.join(out, "summary.md"), table + "\n")
    plots(os.path.join(out, "plots"), records)
    if not quiet:
        print(table)
        print(f"\nwrote {out}/results.db (Planner Arena), runs.csv, runs.jsonl, summary.md, logs/, plots/")
