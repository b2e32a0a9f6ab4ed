"""What the web app's workers do: each request that parses user data, plans or searches runs
here, in a process of its own with a time limit, and replies with its JSON already serialised
(so the server's event loop never holds the interpreter for a large reply).

A job is a dict with a `kind` ("parse", "plan", "grid", "bench-run") and the request's fields,
already checked for shape by the app; the reply is {"ok": True, "body": bytes} or
{"ok": False, "error": one line, "status": HTTP status}."""
from __future__ import annotations

from typing import Any

#: the most obstacle vertices, in all, one scenario sent to this server may have
MAX_VERTICES = 100_000


class JobError(Exception):
    """A request that cannot be served, with its HTTP status."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


def do(job: dict) -> dict[str, Any]:
    """Run one job in this process; never raises."""
    from .. import jsonable
    from ..errors import PlanarmpError, PlannerError
    try:
        out = _KINDS[job["kind"]](job)
        return {"ok": True, "body": jsonable.dumps(out).encode()}
    except JobError as exc:
        return {"ok": False, "error": str(exc), "status": exc.status}
    except PlannerError as exc:
        return {"ok": False, "error": str(exc), "status": 422}
    except PlanarmpError as exc:
        return {"ok": False, "error": str(exc), "status": 400}
    except Exception as exc:  # a planner's bug is a message, not a dead worker
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}".splitlines()[0], "status": 422}


def scenario_of(job: dict):
    """The scenario a job carries (TOML text, parsed under the vertex cap) or names (a shipped
    name, which the app checked)."""
    from ..scenario.scene import load_scenario, parse_scenario
    if job.get("text"):
        return parse_scenario(job["text"], job.get("source") or "<pasted scenario>", max_vertices=MAX_VERTICES)
    return load_scenario(job["scenario"])


def _parse(job: dict) -> dict:
    from .shapes import scene_json
    return scene_json(scenario_of(job))


def _plan(job: dict) -> dict:
    from ..planners.pipeline import prepare
    from .shapes import result_json
    sc = scenario_of(job)
    if job["goal"] >= len(sc.goals):
        raise JobError(f"goal {job['goal']} out of range ({sc.name} has {len(sc.goals)} goals)")
    req = prepare(sc, job["planner"], params=job["params"], seed=job["seed"], time_limit=job["time_limit"],
                  goal=job["goal"])
    res = req.run_goal(req.goals[0])
    if res.success and getattr(sc.robot, "limits", None) is not None:  # a car that states what it can drive
        res.make_trajectory()
    return result_json(sc, res)


def _grid(job: dict) -> dict:
    import warnings

    from ..grid.mazes import make_maze
    from ..grid.search import GridSearcher
    n = job["size"]
    B = make_maze(n, job["maze"], job["seed"])
    start, goal = (n - 1, 0), (0, n - 1)
    gs = GridSearcher(B.shape)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = gs.search(B, start, goal, job["algorithm"], job["connectivity"])
    cells = gs.expanded_cells()
    out = res.to_json()
    out.update(size=n, start=list(start), goal=list(goal), warnings=[str(w.message) for w in caught],
               blocked=["".join("1" if b else "0" for b in row) for row in B], expanded=cells.tolist())
    return out


def _bench_run(job: dict) -> dict:
    """A bench run's record, its scene and (when recorded) its path drawn."""
    import numpy as np

    from ..planners.base import Result
    from ..scenario.scene import load_scenario, parse_scenario, shipped_scenarios
    from .shapes import draw_json, scene_json
    rec, text = job["record"], job["scenario_text"]
    if text is not None:
        sc = parse_scenario(text, str(rec["scenario"]), max_vertices=MAX_VERTICES)
    elif rec["scenario"] in shipped_scenarios():
        sc = load_scenario(rec["scenario"])
    else:
        raise JobError(f"this directory does not hold the text of scenario {rec['scenario']!r} "
                       f"(bench it again with this planarmp to record it)", 404)
    out = {"record": {k: v for k, v in rec.items() if k != "path"}, "scene": scene_json(sc), "draw": None}
    path = rec.get("path")
    if isinstance(path, dict):
        def arr(k, dtype=float):
            return None if path.get(k) is None else np.asarray(path[k], dtype)
        res = Result(planner=str(rec["planner"]), success=True, states=arr("states"), controls=arr("controls"),
                     durations=arr("durations"), dense_states=arr("dense_states"))
        out["draw"] = draw_json(sc, res, graph=False)
    return out


_KINDS = {"parse": _parse, "plan": _plan, "grid": _grid, "bench-run": _bench_run}
