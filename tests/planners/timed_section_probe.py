"""What a planner's timed solve loads: run by test_conformance as a script.

Reads JSON cases from stdin ([planner, robot label, scenario TOML text, params]); for each, a
forked child of this process (which has imported the declared planners and numba, but loaded no
kernel and imported no planner dependency) plans as `planarmp plan` does: the planner's declared
warm-up units, then its timed solve.  Prints one JSON line per case: the compiled kernels the
solve loaded or compiled, and the modules it imported.  Either is one-time work inside the timer.
"""
# ruff: noqa: I001  (planarmp is imported before numba: it pins numba's compile target)
import dataclasses
import json
import os
import sys

import planarmp  # noqa: F401  (pins the compile target before numba is imported)
from numba.core import dispatcher

from planarmp.planners import pipeline, registry
from planarmp.scenario.scene import parse_scenario

registry._load()  # the declared planners, as a command's registry holds them before its request


def probe(planner: str, toml: str, params: dict) -> dict:
    inside, kernels, modules = [False], set(), []
    original = dispatcher.Dispatcher.compile

    def spy(self, sig):
        if inside[0]:
            kernels.add(f"{self.py_func.__module__}.{self.py_func.__qualname__}")
        return original(self, sig)

    dispatcher.Dispatcher.compile = spy
    req = pipeline.prepare(parse_scenario(toml, "probe.toml"), planner, params=params, time_limit=0.3)
    spec = registry.get(planner)

    def timed_solve(*a, **k):
        before = set(sys.modules)
        inside[0] = True
        try:
            return spec.solve(*a, **k)
        finally:
            inside[0] = False
            modules.extend(sorted(set(sys.modules) - before))

    registry._REGISTRY[planner] = dataclasses.replace(spec, solve=timed_solve)
    res = req.run_goal(0)
    return {"planner": planner, "success": bool(res.success), "kernels": sorted(kernels), "modules": modules}


def main() -> None:
    for planner, label, toml, params in json.load(sys.stdin):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: a clean copy of this process, one case
            os.close(r)
            try:
                out = probe(planner, toml, params)
            except Exception as exc:  # reported, not raised: the parent goes on with the next case
                out = {"planner": planner, "error": f"{type(exc).__name__}: {exc}"}
            os.write(w, json.dumps({"robot": label, **out}).encode())
            os._exit(0)
        os.close(w)
        with os.fdopen(r) as f:
            line = f.read()
        os.waitpid(pid, 0)
        print(line or json.dumps({"planner": planner, "robot": label, "error": "the child died"}), flush=True)


if __name__ == "__main__":
    main()
