"""The web app: one page (scenes, plan, grids, bench) and the JSON API behind it.

Every error is a JSON body {"error": "..."} with a 4xx/5xx status, shown in the page; nothing
a request sends is executed or written to disk (a pasted scenario is parsed in memory).  The
event loop only routes: files are read and replies serialised in threads, and everything that
parses what a user or a shared bench directory sent (scenarios), plans or searches runs in a
worker process with a time limit, under one cap on jobs at once (`jobs.PlanRunner`)."""
from __future__ import annotations

import asyncio
import functools
import json
import os
import re
from importlib import resources
from typing import Any

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import FileResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from .. import jsonable
from ..errors import PlanarmpError
from . import bench_data
from .guard import SameOriginGuard
from .jobs import JobRefused, PlanRunner

#: the largest request body accepted (a pasted or uploaded scenario, a plan request) [bytes]
MAX_UPLOAD = 1_000_000
#: the largest grid the grid page plans (cells per side)
MAX_GRID = 1024
#: the time limit of a job that has none of its own (parsing a scenario, a grid search,
#: drawing a bench run) [s]
JOB_TIME = 10.0
#: bench runs sent per page of a directory's listing
RUNS_PAGE = 2000
#: what the page may load and run: its own scripts only, no inline script, no plugins, no frames
CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
       "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; form-action 'none'")
STATIC = resources.files("planarmp.web") / "static"
_NUMBER = re.compile(r"[0-9]{1,9}")


class ApiError(Exception):
    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


def _dumps(data: Any) -> bytes:
    return jsonable.dumps(data).encode()  # NaN and inf: null


def _json(data: Any, status: int = 200) -> Response:
    """A small JSON reply, serialised here."""
    return Response(_dumps(data), status_code=status, media_type="application/json")


async def _reply(data: Any) -> Response:
    """A JSON reply serialised in a thread: the event loop goes on serving meanwhile."""
    return Response(await asyncio.to_thread(_dumps, data), media_type="application/json")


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
    except RecursionError:
        raise ApiError("the request body is nested too deeply") from None
    if not isinstance(data, dict):
        raise ApiError("the request body must be a JSON object")
    return data


def _integer(data: dict, key: str, default: int = 0) -> int:
    v = data.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int):
        raise ApiError(f"'{key}' must be an integer, got {v!r}")
    return v


def _scenario_fields(data: dict) -> dict:
    """The scenario a request names ("scenario") or carries ("text": TOML), checked for shape;
    parsed in a worker."""
    from ..scenario.scene import shipped_scenarios
    text = data.get("text")
    if text:
        if not isinstance(text, str):
            raise ApiError("'text' must be a string of TOML")
        return {"text": text, "scenario": None}
    name = data.get("scenario")
    if not isinstance(name, str) or name not in shipped_scenarios():
        raise ApiError(f"unknown scenario {name!r} (shipped: {', '.join(shipped_scenarios())})", 404)
    return {"text": "", "scenario": name}


async def _in_worker(request: Request, job: dict) -> Response:
    """Run a job in a worker (under the server's cap on jobs at once) and send its reply."""
    runner: PlanRunner = request.app.state.runner
    try:
        out = await asyncio.to_thread(runner.run, job)
    except JobRefused as exc:
        raise ApiError(str(exc), exc.status) from None
    if not out["ok"]:
        raise ApiError(out["error"], out.get("status", 422))
    return Response(out["body"], media_type="application/json")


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
    from ..scenario.scene import load_scenario, shipped_scenarios
    out = []
    for name in shipped_scenarios():
        sc = load_scenario(name)
        out.append({"name": name, "robot": sc.robot.kind, "goals": len(sc.goals),
                    "obstacles": len(sc.scene.outlines), "description": sc.description.strip()})
    return out


@functools.lru_cache(maxsize=None)
def _shipped_scene(name: str) -> dict:
    from ..scenario.scene import load_scenario
    from .shapes import scene_json
    return scene_json(load_scenario(name))


async def scenarios(request: Request):
    return await _reply(await asyncio.to_thread(_shipped_listing))


async def scenario(request: Request):
    from ..scenario.scene import shipped_scenarios
    name = request.path_params["name"]
    if name not in shipped_scenarios():
        raise ApiError(f"unknown scenario {name!r} (shipped: {', '.join(shipped_scenarios())})", 404)
    return await _reply(await asyncio.to_thread(_shipped_scene, name))


async def parse(request: Request):
    data = await _body(request)
    if not isinstance(data.get("text"), str) or not data["text"].strip():
        raise ApiError("paste or upload a scenario: 'text' is empty")
    # checking polygons and solving an arm's IK can take long: in a worker, with a time limit
    return await _in_worker(request, {"kind": "parse", "text": data["text"], "time_limit": JOB_TIME})


# ---- planners and plans --------------------------------------------------------------------------
async def planners(request: Request):
    return await _reply(await asyncio.to_thread(_planner_listing))


@functools.lru_cache(maxsize=1)
def _planner_listing() -> list[dict]:
    from ..planners import planners as all_planners
    out = []
    for name, spec in all_planners().items():
        out.append({"name": name, "robots": list(spec.robots), "description": spec.description,
                    "refuses": dict(spec.refuses),
                    "params": [{"name": p.name, "type": p.type.__name__, "default": p.default, "help": p.help,
                                "choices": list(p.choices) if p.choices else None, "lo": p.lo, "hi": p.hi,
                                "lo_open": p.lo_open, "range": p.range_text()} for p in spec.all_params]})
    return out


async def plan(request: Request):
    data = await _body(request)
    return await _in_worker(request, _plan_job(request, data))


def _plan_job(request: Request, data: dict) -> dict:
    """A plan request checked for shape; the worker parses the scenario and the planner checks
    the values, with its own messages."""
    try:
        time_limit = request.app.state.runner.check(data.get("time_limit", 10.0))
    except JobRefused as exc:
        raise ApiError(str(exc), exc.status) from None
    planner = data.get("planner")
    if not isinstance(planner, str) or not planner:
        raise ApiError("choose a planner")
    params = data.get("params") or {}
    if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
        raise ApiError("'params' must be an object of parameter values")
    seed, goal = _integer(data, "seed"), _integer(data, "goal")
    if goal < 0:
        raise ApiError(f"'goal' must be 0 or more, got {goal}")
    return {"kind": "plan", **_scenario_fields(data), "planner": planner, "params": params, "seed": seed,
            "goal": goal, "time_limit": time_limit}


# ---- grids ---------------------------------------------------------------------------------------
async def grid_plan(request: Request):
    data = await _body(request)
    n, seed, conn = _integer(data, "size", 40), _integer(data, "seed"), _integer(data, "connectivity", 4)
    if not 2 <= n <= MAX_GRID:
        raise ApiError(f"size must be in [2, {MAX_GRID}] on this server, got {n}")
    if not 0 <= seed < 2 ** 32:
        raise ApiError(f"seed must be in [0, 2^32 - 1], got {seed}")
    for k in ("kind", "algorithm"):
        if not isinstance(data.get(k, ""), str):
            raise ApiError(f"'{k}' must be a string, got {data[k]!r}")
    return await _in_worker(request, {"kind": "grid", "size": n, "seed": seed, "connectivity": conn,
                                      "maze": data.get("kind", "seed"),
                                      "algorithm": data.get("algorithm", "astar-euclidean"), "time_limit": JOB_TIME})


# ---- benchmark results ---------------------------------------------------------------------------
def _number(text: str, what: str) -> int:
    """A path's number: ASCII digits only (int() would read other scripts' digits too)."""
    if not _NUMBER.fullmatch(text):
        raise ApiError(f"{what} are numbers (0-9), got {text!r}", 404)
    return int(text)


def _bench_dir(request: Request) -> bench_data.BenchDir:
    dirs = bench_data.find_dirs(request.app.state.bench_roots)
    i = _number(request.path_params["id"], "bench directory ids")
    if not 0 <= i < len(dirs):
        raise ApiError(f"no bench directory {i} (this server has {len(dirs)})", 404)
    return dirs[i]


async def bench_list(request: Request):
    dirs = await asyncio.to_thread(bench_data.find_dirs, request.app.state.bench_roots)
    return _json([{"id": i, "label": d.label} for i, d in enumerate(dirs)])


async def bench_runs(request: Request):
    """One page of a directory's run listing: `offset` (default 0), at most RUNS_PAGE runs."""
    d = await asyncio.to_thread(_bench_dir, request)
    offset = _number(request.query_params.get("offset", "0"), "offsets")
    return await _reply(await asyncio.to_thread(bench_data.runs_page, d, offset, RUNS_PAGE))


async def bench_run(request: Request):
    d = await asyncio.to_thread(_bench_dir, request)
    index = _number(request.path_params["index"], "run numbers")
    try:
        rec = await asyncio.to_thread(bench_data.run_record, d, index)
    except IndexError as exc:
        raise ApiError(str(exc), 404) from None
    text = await asyncio.to_thread(bench_data.scenario_text, d, str(rec.get("scenario")))
    # the directory may come from anyone: its scenario is parsed in a worker, with a time limit
    return await _in_worker(request, {"kind": "bench-run", "record": rec, "scenario_text": text,
                                      "time_limit": JOB_TIME})


async def ping(request: Request):
    return _json({"ok": True})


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
        Route("/api/ping", ping),
    ]
    app = Starlette(routes=routes, exception_handlers={ApiError: _api_error, PlanarmpError: _planarmp_error,
                                                       HTTPException: _http_error, Exception: _any_error},
                    middleware=[Middleware(SameOriginGuard, csp=CSP)])
    app.state.runner = PlanRunner(max_jobs=max_jobs, max_time=max_time)
    app.state.bench_roots = [os.path.realpath(r) for r in (bench_roots or [])]
    return app
