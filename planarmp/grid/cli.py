"""`planarmp grid plan` and `planarmp grid bench`: occupancy-grid search from the command line."""
from __future__ import annotations

import os
import sys
import warnings

import numpy as np

from .. import outputs
from ..errors import GridError
from .algorithms import ALGORITHMS
from .command import MAX_SIZE
from .search import GridSearcher


def load_map(path: str):
    """-> (blocked (H, W) bool, start or None, goal or None).  .npy (bool or 0/1, True = blocked),
    a MovingAI .map, or text: '#' blocked, '.' free, 'S' start, 'G' goal; rows count from the top."""
    if not os.path.exists(path):
        raise GridError(f"{path}: no such map file")
    if path.endswith(".map"):
        from .movingai import read_map
        return read_map(path), None, None
    if path.endswith(".npy"):
        try:
            A = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise GridError(f"{path}: cannot read .npy: {exc}") from None
        if A.ndim != 2 or A.size == 0:
            raise GridError(f"{path}: expected a non-empty 2-D array, got shape {A.shape}")
        if A.dtype != bool:
            if not np.issubdtype(A.dtype, np.number) or not np.isin(A, (0, 1)).all():
                raise GridError(f"{path}: values must be bool or 0/1")
            A = A.astype(bool)
        return A, None, None
    try:
        lines = [ln.rstrip("\n") for ln in open(path, encoding="utf-8")]
    except (OSError, UnicodeDecodeError) as exc:
        raise GridError(f"{path}: cannot read: {exc}") from None
    lines = [ln for ln in lines if ln.strip()]
    if not lines or len({len(ln) for ln in lines}) != 1:
        raise GridError(f"{path}: rows must be non-empty and of equal length")
    start = goal = None
    B = np.zeros((len(lines), len(lines[0])), bool)
    for r, ln in enumerate(lines):
        for c, ch in enumerate(ln):
            if ch == "#":
                B[r, c] = True
            elif ch == "S":
                if start is not None:
                    raise GridError(f"{path}: more than one S")
                start = (r, c)
            elif ch == "G":
                if goal is not None:
                    raise GridError(f"{path}: more than one G")
                goal = (r, c)
            elif ch != ".":
                raise GridError(f"{path}: line {r + 1}, column {c + 1}: unexpected character {ch!r}")
    return B, start, goal


def _cell(text: str, what: str, xy: bool = False):
    try:
        a, b = (int(v) for v in text.split(","))
        return (b, a) if xy else (a, b)
    except ValueError:
        raise GridError(f"--{what} expects {'X,Y' if xy else 'R,C'}, got {text!r}") from None


def _check_outputs(args) -> None:
    for flag, kind in (("json", "json"), ("plot", "plot")):
        path = getattr(args, flag)
        if path is not None and (why := outputs.output_problem(path, kind)):
            raise GridError(f"--{flag} {why}")


def cmd_grid_plan(args):
    _check_outputs(args)
    B, s, g = load_map(args.map)
    H, W = B.shape
    xy = args.map.endswith(".map")  # MovingAI's x, y: column, row
    start = _cell(args.start, "start", xy) if args.start else (s or (H - 1, 0))
    goal = _cell(args.goal, "goal", xy) if args.goal else (g or (0, W - 1))
    from .search import warmup
    warmup()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = GridSearcher(B.shape).search(B, start, goal, args.algorithm, args.connectivity)
    for w in caught:
        sys.stderr.write(f"planarmp: warning: {w.message}\n")
    if res.success:
        print(f"{args.algorithm} {args.connectivity}-connected: cost {res.cost:.4f}, {res.steps} steps, "
              f"{res.expansions} expansions, {res.time_s * 1e3:.2f} ms")
    else:
        print(f"{args.algorithm}: no path from {start} to {goal} ({res.expansions} expansions)")
    with outputs.OutputSet() as outs:  # both outputs, or none
        if args.json:
            outputs.write_json(outs.tmp(args.json), res.to_json())
        if args.plot:
            _plot(outs.tmp(args.plot), B, res, start, goal, args)
    return 0 if res.success else 1


def _plot(out, B, res, start, goal, args) -> None:
    """The map, the path and the end cells."""
    import matplotlib.pyplot as plt

    from ..viz import save
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(B, cmap="gray_r", interpolation="nearest")
    if res.success:
        ax.plot(res.path[:, 1], res.path[:, 0], "-", color="tab:orange", lw=1.5)
    ax.plot([start[1]], [start[0]], "o", color="tab:green")
    ax.plot([goal[1]], [goal[0]], "*", color="tab:red", ms=12)
    ax.set_title(f"{args.algorithm}, {args.connectivity}-connected: "
                 + (f"cost {res.cost:.1f}, {res.expansions} expanded" if res.success else "no path"))
    save(fig, out)


def cmd_grid_maze(args):
    from .mazes import make_maze
    from .movingai import make_map, write_pair
    if not 4 <= args.size <= MAX_SIZE:
        raise GridError(f"--size must be in [4, {MAX_SIZE}], got {args.size}")
    ext = os.path.splitext(args.out)[1]
    if ext not in (".map", ".npy", ".txt"):
        raise GridError(f"--out {args.out}: unknown map format {ext or '(no suffix)'!r} (use .map, .npy or .txt)")
    if args.problems and ext != ".map":
        raise GridError("--problems writes a MovingAI .scen beside a .map: use --out X.map")
    if not 0 <= args.problems <= 1_000_000:
        raise GridError(f"--problems must be in [0, 1000000], got {args.problems}")
    if (why := outputs.output_problem(args.out, "map")) is not None:
        raise GridError(f"--out {why}")
    B = (make_map(args.kind, args.size, args.seed) if args.kind.split(":")[0] in ("maze", "rooms", "random")
         else make_maze(args.size, args.kind, args.seed))
    if ext == ".map":
        scen = write_pair(args.out, B, args.problems, args.seed)
        print(f"wrote {args.out}" + (f" and {scen} ({args.problems} problems)" if args.problems else ""))
    elif ext == ".npy":
        with outputs.atomic_output(args.out) as tmp:
            np.save(tmp, B)
        print(f"wrote {args.out}")
    else:
        outputs.write_text(args.out, "\n".join("".join("#" if b else "." for b in row) for row in B) + "\n")
        print(f"wrote {args.out}")
    return 0


def cmd_grid_scen(args):
    from .scen_bench import run_scen_bench, table
    algs = (args.algorithms or "astar-octile,dijkstra,jps,jps+").split(",")
    for a in algs:
        if a not in ALGORITHMS:
            raise GridError(f"unknown algorithm {a!r} (known: {', '.join(ALGORITHMS)})")
    if args.scen_map and len(args.scen) > 1:
        raise GridError("--map names one scenario's map: give one --scen with it")
    bad = 0
    for scen in args.scen:
        out_dir = os.path.join(args.out, os.path.basename(scen).replace(".", "_")) if len(args.scen) > 1 else args.out
        res = run_scen_bench(scen, args.scen_map, algs, out_dir, quiet=args.quiet)
        for m in res["mismatches"]:
            sys.stderr.write(f"planarmp: {scen}: {m}\n")
        bad += len(res["mismatches"])
        if not args.quiet:
            print(table(res, algs, os.path.basename(scen)))
    return 1 if bad else 0


def cmd_grid_bench(args):
    from .bench import run_bench
    if (why := outputs.output_dir_problem(args.out)) is not None:
        raise GridError(f"--out {why}")
    if args.scen:
        return cmd_grid_scen(args)
    if args.scen_map:
        raise GridError("--map is for --scen")
    args.algorithms = args.algorithms or "astar-manhattan,astar-euclidean,dijkstra"
    try:
        sizes = [int(v) for v in args.sizes.split(",")]
    except ValueError:
        raise GridError(f"--sizes expects comma-separated integers, got {args.sizes!r}") from None
    for n in sizes:
        if not 4 <= n <= MAX_SIZE:
            raise GridError(f"--sizes: every size must be in [4, {MAX_SIZE}], got {n}")
    if not 1 <= args.seeds <= 100_000:
        raise GridError(f"--seeds must be in [1, 100000], got {args.seeds}")
    if not 1 <= args.repeats <= 1000:
        raise GridError(f"--repeats must be in [1, 1000], got {args.repeats}")
    algs = args.algorithms.split(",")
    for a in algs:
        if a not in ALGORITHMS:
            raise GridError(f"unknown algorithm {a!r} (known: {', '.join(ALGORITHMS)})")
    run_bench(sizes, args.kind, args.connectivity, args.seeds, args.repeats, algs, args.out, quiet=args.quiet)
    return 0
