"""The web app: one page (scenes, plan, grids, bench) and the JSON API behind it.

Every error is a JSON body {"error": "..."} with a 4xx/5xx status, shown in the page; nothing
a request sends is executed or written to disk (a pasted scenario is parsed in memory)."""
from __future__ import annotations

import asyncio
import functools
import json
import os
from importlib import resources
from typing import Any

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from .. import jsonable
from ..errors import PlanarmpError, PlannerError
from . import bench_data
from .guard import SameOriginGuard
from .jobs import JobRefused, PlanRunner

#: the largest request body accepted (a pasted or uploaded scenario, a plan request) [bytes]
MAX_UPLOAD = 1_000_000
#: the largest grid the grid page plans (cells per side)
MAX_GRID = 1024
STATIC = resources.files("planarmp.web") / "static"


class ApiError(Exception):
    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


def _json(data: Any, status: int = 200) -> JSONResponse:
    return JSONResponse(jsonable.plain(data), status_code=status)  # NaN and inf: null


async def _body(request: Request) -> dict:
    """The request's JSON object, refused beyond MAX_UPLOAD bytes (read no further)."""
    size = request.headers.get("content-length")
    if size is not None and size.isdigit() and int(size) > MAX_UPLOAD:
        raise ApiError(f"request too large: {int(size)} bytes (at most {MAX_UPLOAD})", 413)
    chunks, n = [], 0
    async for chunk in request.stream():
        n += len(chunk)
        if n > MAX_UPLOAD:
            raise ApiError(f"request too large: more than {MAX_UPLOAD} bytes", 413)
        chunks.append(chunk)
    try:
        data = json.loads(b"".join(chunks).decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise ApiError("the request body is not JSON") from None
    if not isinstance(data, dict):
        raise ApiError("the request body must be a JSON object")
    return data


def _scenario(data: dict):
    """The scenario a request names ("scenario": a shipped name) or carries ("text": TOML)."""
    from ..scene import load_scenario, parse_scenario, shipped_scenarios
    text = data.get("text")
    if text:
        if not isinstance(text, str):
            raise ApiError("'text' must be a string of TOML")
        return parse_scenario(text, "<pasted scenario>")
    name = data.get("scenario")
    if not isinstance(name, str) or name not in shipped_scenarios():
        raise ApiError(f"unknown scenario {name!r} (shipped: {', '.join(shipped_scenarios())})", 404)
    return load_scenario(name)


# ---- pages and static files ---------------------------------------------------------------------
async def index(request: Request):
    return FileResponse(str(STATIC / "index.html"), media_type="text/html")


async def plotly_js(request: Request):
    """plotly.js as the `plotly` package ships it: no CDN, no network."""
    try:
        path = resources.files("plotly") / "package_data" / "plotly.min.js"
    except ModuleNotFoundError:
        return Response("/* plotly is not installed: pip install 'planarmp[web]' */", media_type="text/javascript")
    return FileResponse(str(path), media_type="text/javascript")


# ---- scenes --------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _shipped_listing() -> list[dict]:
    from ..scene import load_scenario, shipped_scenarios
    out = []
    for name in shipped_scenarios():
        sc = load_scenario(name)
        out.append({"name": name, "robot": sc.robot.kind, "goals": len(sc.goals),
                    "obstacles": len(sc.scene.outlines), "description": sc.description.strip()})
    return out


@functools.lru_cache(maxsize=None)
def _shipped_scene(name: str) -> dict:
    from .shapes import scene_json
    return scene_json(_scenario({"scenario": name}))


async def scenarios(request: Request):
    return _json(await asyncio.to_thread(_shipped_listing))


async def scenario(request: Request):
    return _json(await asyncio.to_thread(_shipped_scene, request.path_params["name"]))


def _parsed_scene(text: str) -> dict:
    from .shapes import scene_json
    return scene_json(_scenario({"text": text}))


async def parse(request: Request):
    data = await _body(request)
    if not isinstance(data.get("text"), str) or not data["text"].strip():
        raise ApiError("paste or upload a scenario: 'text' is empty")
    # parsing solves IK for an arm (random restarts): in a thread, so the server keeps answering
    return _json(await asyncio.to_thread(_parsed_scene, data["text"]))


# ---- planners and plans --------------------------------------------------------------------------
async def planners(request: Request):
    from ..planners import planners as all_planners
    out = []
    for name, spec in all_planners().items():
        out.append({"name": name, "robots": list(spec.robots), "description": spec.description,
                    "refuses": dict(spec.refuses),
                    "params": [{"name": p.name, "type": p.type.__name__, "default": p.default, "help": p.help,
                                "choices": list(p.choices) if p.choices else None, "lo": p.lo, "hi": p.hi,
                                "lo_open": p.lo_open, "range": p.range_text()} for p in spec.all_params]})
    return _json(out)


async def plan(request: Request):
    data = await _body(request)
    runner: PlanRunner = request.app.state.runner
    job = await asyncio.to_thread(_plan_job, data)
    try:
        out = await asyncio.to_thread(runner.run, job)
    except JobRefused as exc:
        raise ApiError(str(exc), exc.status) from None
    if not out["ok"]:
        raise ApiError(out["error"], 422)
    return _json(out["result"])


def _plan_job(data: dict) -> dict:
    """A plan request checked for shape (the planner checks the values, with its own messages)."""
    sc = _scenario(data)  # parsed here too, so a bad scenario never reaches a worker
    planner = data.get("planner")
    if not isinstance(planner, str) or not planner:
        raise ApiError("choose a planner")
    params = data.get("params") or {}
    if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
        raise ApiError("'params' must be an object of parameter values")
    for k in ("seed", "goal"):
        v = data.get(k, 0)
        if isinstance(v, bool) or not isinstance(v, int):
            raise ApiError(f"'{k}' must be an integer, got {v!r}")
    if not 0 <= data.get("goal", 0) < len(sc.goals):
        raise ApiError(f"goal {data.get('goal')} out of range ({sc.name} has {len(sc.goals)} goals)")
    from ..planners.pipeline import prepare
    try:  # the request path every caller takes: a value that cannot run is refused before a worker starts
        prepare(sc, planner, params=params, seed=data.get("seed", 0), time_limit=data.get("time_limit", 10.0),
                goal=data.get("goal", 0))
    except PlannerError as exc:
        raise ApiError(str(exc), 422) from None
    return {"scenario": data.get("scenario"), "text": data.get("text") or "", "planner": planner,
            "params": params, "seed": data.get("seed", 0), "goal": data.get("goal", 0),
            "time_limit": data.get("time_limit", 10.0)}


# ---- grids ---------------------------------------------------------------------------------------
async def grid_plan(request: Request):
    data = await _body(request)
    return _json(await asyncio.to_thread(_grid_plan, data))


def _grid_plan(data: dict) -> dict:
    import warnings

    from ..grid.mazes import make_maze
    from ..grid.search import GridSearcher
    n, seed, conn = data.get("size", 40), data.get("seed", 0), data.get("connectivity", 4)
    for k, v in (("size", n), ("seed", seed), ("connectivity", conn)):
        if isinstance(v, bool) or not isinstance(v, int):
            raise ApiError(f"'{k}' must be an integer, got {v!r}")
    if not 2 <= n <= MAX_GRID:
        raise ApiError(f"size must be in [2, {MAX_GRID}] on this server, got {n}")
    if not 0 <= seed < 2 ** 32:
        raise ApiError(f"seed must be in [0, 2^32 - 1], got {seed}")
    B = make_maze(n, str(data.get("kind", "seed")), seed)
    start, goal = (n - 1, 0), (0, n - 1)
    gs = GridSearcher(B.shape)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = gs.search(B, start, goal, str(data.get("algorithm", "astar-euclidean")), conn)
    cells = gs.expanded_cells()
    out = res.to_json()
    out.update(size=n, start=list(start), goal=list(goal), warnings=[str(w.message) for w in caught],
               blocked=["".join("1" if b else "0" for b in row) for row in B], expanded=cells.tolist())
    return out


# ---- benchmark results ---------------------------------------------------------------------------
def _bench_dir(request: Request) -> bench_data.BenchDir:
    dirs = bench_data.find_dirs(request.app.state.bench_roots)
    try:
        i = int(request.path_params["id"])
    except ValueError:
        raise ApiError("bench directory ids are numbers", 404) from None
    if not 0 <= i < len(dirs):
        raise ApiError(f"no bench directory {i} (this server has {len(dirs)})", 404)
    return dirs[i]


async def bench_list(request: Request):
    dirs = bench_data.find_dirs(request.app.state.bench_roots)
    return _json([{"id": i, "label": d.label} for i, d in enumerate(dirs)])


async def bench_runs(request: Request):
    return _json(bench_data.load_runs(_bench_dir(request)))


async def bench_run(request: Request):
    d = _bench_dir(request)
    try:
        index = int(request.path_params["index"])
    except ValueError:
        raise ApiError("run numbers are integers", 404) from None
    # reading the records and parsing the scenario (IK for arms) in a thread: the server goes on
    return _json(await asyncio.to_thread(_bench_run, d, index))


def _bench_run(d: bench_data.BenchDir, index: int) -> dict:
    """Run `index` of directory d: its record, its scene and (when recorded) its path drawn."""
    from ..planners.base import Result
    from ..scene import load_scenario, parse_scenario, shipped_scenarios
    from .shapes import draw_json, scene_json
    try:
        rec = bench_data.run_record(d, index)
    except IndexError as exc:
        raise ApiError(str(exc), 404) from None
    text = bench_data.scenario_text(d, rec["scenario"])
    if text is not None:
        sc = parse_scenario(text, rec["scenario"])
    elif rec["scenario"] in shipped_scenarios():
        sc = load_scenario(rec["scenario"])
    else:
        raise ApiError(f"this directory does not hold the text of scenario {rec['scenario']!r} "
                       f"(bench it again with this planarmp to record it)", 404)
    sc_json = scene_json(sc)
    out = {"record": {k: v for k, v in rec.items() if k != "path"}, "scene": sc_json, "draw": None}
    path = rec.get("path")
    if isinstance(path, dict):
        import numpy as np
        res = Result(planner=rec["planner"], success=True, states=np.asarray(path["states"], float),
                     controls=None if path.get("controls") is None else np.asarray(path["controls"], float),
                     durations=None if path.get("durations") is None else np.asarray(path["durations"], float),
                     dense_states=None if path.get("dense_states") is None else np.asarray(path["dense_states"]))
        out["draw"] = draw_json(sc, res, graph=False)
    return out


# ---- errors --------------------------------------------------------------------------------------
async def _api_error(request: Request, exc: ApiError):
    return _json({"error": str(exc)}, exc.status)


async def _planarmp_error(request: Request, exc: PlanarmpError):
    return _json({"error": str(exc)}, 400)


async def _http_error(request: Request, exc: HTTPException):
    return _json({"error": exc.detail or "not found"}, exc.status_code)


async def _any_error(request: Request, exc: Exception):
    return _json({"error": f"internal error: {type(exc).__name__}: {exc}".splitlines()[0]}, 500)


def create_app(bench_roots: list[str] | None = None, max_jobs: int = 2, max_time: float = 60.0) -> Starlette:
    """The app; `bench_roots`: directories whose bench results it may read."""
    routes = [
        Route("/", index),
        Route("/static/plotly.min.js", plotly_js),
        Mount("/static", StaticFiles(directory=str(STATIC)), name="static"),
        Route("/api/scenarios", scenarios),
        Route("/api/scenario/{name}", scenario),
        Route("/api/parse", parse, methods=["POST"]),
        Route("/api/planners", planners),
        Route("/api/plan", plan, methods=["POST"]),
        Route("/api/grid/plan", grid_plan, methods=["POST"]),
        Route("/api/bench", bench_list),
        Route("/api/bench/{id}", bench_runs),
        Route("/api/bench/{id}/run/{index}", bench_run),
    ]
    app = Starlette(routes=routes, exception_handlers={ApiError: _api_error, PlanarmpError: _planarmp_error,
                                                       HTTPException: _http_error, Exception: _any_error},
                    middleware=[Middleware(SameOriginGuard)])
    app.state.runner = PlanRunner(max_jobs=max_jobs, max_time=max_time)
    app.state.bench_roots = [os.path.realpath(r) for r in (bench_roots or [])]
    return app
