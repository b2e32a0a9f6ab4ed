"""MovingAI-format grids: A*-octile, Dijkstra, JPS and JPS+ on the benchmark's map kinds.

    python benchmarks/movingai.py [--size 512] [--problems 200] [REAL_DIR ...]

Generates, in MovingAI's format, mazes of corridor width 1, 8 and 32, room maps (rooms of side
32 and 64 joined by doors) and random maps of density 0.1 and 0.3, each with a `.scen` of random
problems whose optimal lengths planarmp's Dijkstra computes; runs every problem with each
algorithm (`planarmp grid bench --scen`, every cost checked against the optimum); and any
directory given holding real MovingAI `X.map` + `X.map.scen` pairs.  Writes
benchmarks/results/movingai.md: median time per query and the speed-up over A*-octile (total
time over all problems) per map; JPS and JPS+ get the map prepared once, reported apart.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
KINDS = ["maze:1", "maze:8", "maze:32", "rooms:32", "rooms:64", "random:0.1", "random:0.3"]
ALGS = ["astar-octile", "dijkstra", "jps", "jps+"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("real", nargs="*", help="directories of real MovingAI X.map + X.map.scen pairs")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--problems", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--results", default=os.path.join(HERE, "results", "movingai.md"))
    args = ap.parse_args()
    from planarmp.grid.movingai import make_map, write_pair
    from planarmp.grid.scen_bench import run_scen_bench
    work = tempfile.mkdtemp(prefix="planarmp-movingai-")
    maps = []
    for kind in KINDS:
        path = os.path.join(work, f"{kind.replace(':', '-')}-{args.size}.map")
        maps.append((kind, write_pair(path, make_map(kind, args.size, args.seed), args.problems, args.seed)))
        print(f"generated {path}", flush=True)
    for d in args.real:
        maps += [(f"{d}: {f}", os.path.join(d, f)) for f in sorted(os.listdir(d)) if f.endswith(".map.scen")]
    lines = [f"# MovingAI-format grids ({platform.machine()}, {os.cpu_count()} cores)", "",
             f"Reproduce: `python benchmarks/movingai.py --size {args.size} --problems {args.problems}`"
             + (" " + " ".join(args.real) if args.real else "") + ". Each map: its problems, every algorithm, "
             "8-connected without corner cutting; a query's time is one `GridSearcher.search` call (Python "
             "overhead included); JPS and JPS+ search a map prepared once (its preparation in the last column).",
             "", "| map | problems | at optimum | " + " | ".join(f"{a} median [ms]" for a in ALGS)
             + " | jps speed-up | jps+ speed-up | prep jps / jps+ [ms] |", "|---|---|---|" + "---|" * (len(ALGS) + 3)]
    for name, scen in maps:
        res = run_scen_bench(scen, None, ALGS, None, quiet=True)
        rows = res["rows"]
        total = {a: sum(r["time_s"] for r in rows if r["algorithm"] == a) for a in ALGS}
        med = {a: float(np.median([r["time_s"] for r in rows if r["algorithm"] == a])) for a in ALGS}
        ok = sum(r["ok"] for r in rows)
        n = len(rows) // len(ALGS)
        lines.append(f"| {name} | {n} | {ok}/{len(rows)} | " + " | ".join(f"{med[a] * 1e3:.3f}" for a in ALGS)
                     + f" | {total['astar-octile'] / total['jps']:.1f}x | {total['astar-octile'] / total['jps+']:.1f}x"
                     f" | {res['prep_s'].get('jps', 0) * 1e3:.1f} / {res['prep_s'].get('jps+', 0) * 1e3:.1f} |")
        print(lines[-1], flush=True)
        for m in res["mismatches"][:5]:
            print(f"  MISMATCH {m}", flush=True)
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
