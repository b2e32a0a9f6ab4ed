"""`planarmp serve`: the JSON API in-process, and the page in a real headless Chromium."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("starlette", reason="skipped, because the web extra is not installed (pip install "
                                        "'planarmp[web]')")
pytest.importorskip("httpx2", reason="skipped, because httpx2 (Starlette's test client) is not installed")
from conftest import REPO, cli, playwright_and_chromium, plugin_env  # noqa: E402
from oracle import assert_path_valid  # noqa: E402
from starlette.testclient import TestClient  # noqa: E402

from planarmp.planners import Problem  # noqa: E402
from planarmp.planners.base import Result  # noqa: E402
from planarmp.scenario.scene import load_scenario, shipped_scenarios  # noqa: E402
from planarmp.web.app import MAX_UPLOAD, create_app  # noqa: E402

SHOTS = Path(os.environ.get("PLANARMP_SCREENSHOTS", "out/screenshots"))
#: one test process runs this module, so its server, browser and bench sweep start once
pytestmark = pytest.mark.xdist_group("web")


def bench_dir(tmp: Path) -> Path:
    """A small sweep: seed-arm, prm and rrt-connect, 3 runs each, paths recorded."""
    out = tmp / "bench" / "arm"
    p = cli("bench", "seed-arm", "--planners", "prm,rrt-connect", "--runs", "3", "--time-limit", "10", "--quiet",
            "--out", out)
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="module")
def bench_root(tmp_path_factory):
    return bench_dir(tmp_path_factory.mktemp("web")).parent


@pytest.fixture(scope="module")
def client(bench_root):
    with TestClient(create_app([str(bench_root)], max_jobs=2, max_time=60.0)) as c:
        yield c


# ---- the API ------------------------------------------------------------------------------------
def test_every_shipped_scenario_is_listed_and_drawn_from_the_robot_model(client):
    listed = client.get("/api/scenarios").json()
    assert [s["name"] for s in listed] == shipped_scenarios()
    for name in shipped_scenarios():
        sc = load_scenario(name)
        d = client.get(f"/api/scenario/{name}").json()
        (x0, x1), (y0, y1) = sc.scene.bounds
        assert d["bounds"] == [x0, x1, y0, y1]
        assert len(d["obstacles"]) == len(sc.scene.outlines)
        for o, P, closed in zip(d["obstacles"], sc.scene.outlines, sc.scene.closed):
            np.testing.assert_allclose(o["points"], P, atol=1e-6)
            assert o["closed"] == closed
        want = sc.robot.joints(sc.start)[0] if sc.robot.kind == "arm" else sc.robot.body(sc.start[None])[0]
        np.testing.assert_allclose(d["start"]["body"], want, atol=1e-6)
        assert len(d["goals"]) == len(sc.goals)
    assert client.get("/api/scenario/no-such").status_code == 404


def test_a_pasted_scenario_is_parsed_and_its_error_is_one_line(client):
    text = (REPO / "planarmp" / "scenarios" / "seed-car.toml").read_text()
    ok = client.post("/api/parse", json={"text": text})
    assert ok.status_code == 200 and ok.json()["robot"]["kind"] == "car"
    bad = client.post("/api/parse", json={"text": text.replace("length = 1.0", 'length = "long"', 1)})
    assert bad.status_code == 400
    msg = bad.json()["error"]
    assert "\n" not in msg and "length" in msg
    concave = client.post("/api/parse", json={"text": text + '\n[[obstacle]]\nname = "c"\n'
                                             'vertices = [[1, 1], [3, 1], [2, 1.5], [3, 3], [1, 3]]\n'})
    assert concave.status_code == 200  # a non-convex obstacle is one obstacle, drawn as its outline
    assert [o["name"] for o in concave.json()["obstacles"]][-1] == "c" and len(concave.json()["obstacles"][-1]["points"]) == 5
    bowtie = client.post("/api/parse", json={"text": text + '\n[[obstacle]]\nname = "c"\n'
                                            'vertices = [[1, 1], [3, 3], [3, 1], [1, 3]]\n'})
    assert bowtie.status_code == 400 and "self-intersecting" in bowtie.json()["error"]
    big = client.post("/api/parse", content=b"{" + b" " * (MAX_UPLOAD + 10) + b"}",
                      headers={"content-type": "application/json"})
    assert big.status_code == 413 and "too large" in big.json()["error"]
    assert client.post("/api/parse", content=b"\xff\xfe", headers={"content-type": "application/json"}).status_code == 400


def test_only_the_apps_own_page_may_drive_it(client):
    """No cross-site request forgery, no DNS rebinding: a POST that is not JSON, a request from
    another origin and a Host that is not this server are each refused with a one-line error,
    before any route runs."""
    body = json.dumps({"scenario": "seed-arm", "planner": "rrt-connect"})
    r = client.post("/api/plan", content=body, headers={"content-type": "text/plain"})
    assert r.status_code == 415 and r.json() == {"error": "a POST must be application/json"}
    r = client.post("/api/plan", content=body, headers={"content-type": "application/json",
                                                        "origin": "http://evil.example"})
    assert r.status_code == 403 and "cross-origin" in r.json()["error"] and "\n" not in r.json()["error"]
    r = client.get("/api/scenarios", headers={"host": "evil.example"})
    assert r.status_code == 421 and "unknown Host 'evil.example'" in r.json()["error"]
    r = client.get("/api/scenarios", headers={"host": "evil.example", "origin": "http://evil.example"})
    assert r.status_code == 421
    assert client.get("/api/scenarios", headers={"origin": "http://testserver"}).status_code == 200
    r = client.post("/api/plan", content=body, headers={"content-type": "application/json; charset=utf-8",
                                                        "origin": "http://testserver"})
    assert r.status_code == 200 and r.json()["success"]


def test_guard_names_the_servers_own_hosts():
    from planarmp.web.guard import allowed_hosts
    assert allowed_hosts(("127.0.0.1", 8765)) >= {"127.0.0.1:8765", "localhost:8765", "[::1]:8765"}
    assert "evil.example:8765" not in allowed_hosts(("127.0.0.1", 8765))
    assert allowed_hosts(("192.0.2.7", 8000)) == {"192.0.2.7:8000"}


def test_planner_listing_carries_the_declared_parameters(client):
    from planarmp.planners import planners
    listed = {p["name"]: p for p in client.get("/api/planners").json()}
    assert set(listed) == set(planners())
    prm = {p["name"]: p for p in listed["prm"]["params"]}
    spec = planners()["prm"].param("samples")
    assert prm["samples"]["default"] == spec.default and prm["samples"]["type"] == "int"
    assert prm["samples"]["range"] == spec.range_text() and prm["samples"]["help"] == spec.help


def test_plan_runs_in_a_worker_and_its_path_and_frames_are_valid(client):
    r = client.post("/api/plan", json={"scenario": "seed-arm", "planner": "prm", "seed": 1, "time_limit": 20})
    assert r.status_code == 200, r.text
    d = r.json()
    assert d["success"] and d["planner"] == "prm" and d["seed"] == 1
    sc = load_scenario("seed-arm")
    problem = Problem.from_scenario(sc, 0)
    res = Result("prm", True, np.asarray(d["states"]))
    assert_path_valid(problem, res)
    frames = np.asarray(d["draw"]["frames"])  # joint polylines along the path, start to goal
    np.testing.assert_allclose(frames[0], sc.robot.joints(sc.start)[0], atol=1e-6)
    np.testing.assert_allclose(frames[-1], sc.robot.joints(sc.goals[0].state)[0], atol=1e-6)
    np.testing.assert_allclose(d["draw"]["trace"], frames[:, -1], atol=1e-6)  # the end effector
    assert d["draw"]["graph"]["vertices"] >= 1000 and len(d["draw"]["graph"]["segments"]) > 0
    assert d["stats"]["collision_checks"] > 0


def test_needle_plan_draws_its_arcs(client):
    r = client.post("/api/plan", json={"scenario": "seed-needle-1", "planner": "needle-lattice", "goal": 1,
                                       "time_limit": 20})
    d = r.json()
    assert r.status_code == 200 and d["success"], d
    sc = load_scenario("seed-needle-1")
    g = sc.goals[1]
    tip = np.asarray(d["draw"]["trace"])
    assert np.hypot(*(tip[-1] - g.position)) <= g.tolerance + 1e-6
    # frames follow the arcs: consecutive tips far closer than the states are
    assert len(tip) > 3 * len(d["states"])
    assert np.abs(np.diff(tip, axis=0)).max() < 0.05 * sc.scene.size


def test_plan_requests_that_cannot_run_get_one_clear_message(client):
    cases = [({"scenario": "seed-arm", "planner": "nope"}, 422, "unknown planner"),
             ({"scenario": "seed-arm", "planner": "needle-lattice"}, 422, "does not plan for the arm"),
             ({"scenario": "seed-arm", "planner": "prm", "params": {"samples": "many"}}, 422, "expects int"),
             ({"scenario": "seed-arm", "planner": "prm", "params": {"bogus": 1}}, 422, "bogus"),
             ({"scenario": "seed-arm", "planner": "prm", "time_limit": 3600}, 400, "time limit"),
             ({"scenario": "seed-arm", "planner": "prm", "goal": 7}, 400, "goal 7"),
             ({"scenario": "nowhere", "planner": "prm"}, 404, "unknown scenario"),
             ({"text": "format = 1\nname = 'x'\n", "planner": "prm"}, 400, "<pasted scenario>")]
    for body, status, words in cases:
        r = client.post("/api/plan", json=body)
        assert r.status_code == status, (body, r.text)
        assert words in r.json()["error"] and "\n" not in r.json()["error"], (body, r.json())
    assert client.get("/api/scenarios").status_code == 200  # still serving


def test_grid_plan_returns_the_path_and_the_expanded_cells(client):
    from planarmp.grid.mazes import make_maze
    from planarmp.grid.search import search
    d = client.post("/api/grid/plan", json={"kind": "perfect", "size": 31, "seed": 2, "algorithm": "jps",
                                            "connectivity": 8}).json()
    B = make_maze(31, "perfect", 2)
    assert d["blocked"] == ["".join("1" if b else "0" for b in row) for row in B]
    want = search(B, (30, 0), (0, 30), "jps", 8)
    assert d["success"] and d["cost"] == pytest.approx(want.cost) and len(d["expanded"]) == want.expansions
    cells = np.asarray(d["expanded"])
    assert not B[cells[:, 0], cells[:, 1]].any()
    plus = client.post("/api/grid/plan", json={"kind": "perfect", "size": 31, "seed": 2, "algorithm": "jps+",
                                               "connectivity": 8}).json()
    assert plus["success"] and plus["cost"] == d["cost"] and sorted(map(tuple, plus["expanded"])) == \
        sorted(map(tuple, d["expanded"]))  # jps+ is jps's search: the same jump points
    r = client.post("/api/grid/plan", json={"size": 5000})
    assert r.status_code == 400 and "size" in r.json()["error"]
    r = client.post("/api/grid/plan", json={"kind": "weird"})
    assert r.status_code == 400 and "maze kind" in r.json()["error"]


def test_bench_directories_are_read_by_number_only(client, bench_root):
    dirs = client.get("/api/bench").json()
    assert [d["label"] for d in dirs] == [f"{bench_root.name}/arm"]
    runs = client.get("/api/bench/0").json()["runs"]
    assert len(runs) == 6 and all(r["has_path"] for r in runs if r["success"])
    one = client.get("/api/bench/0/run/0").json()
    rec = json.loads((bench_root / "arm" / "runs.jsonl").read_text().splitlines()[0])
    assert one["record"]["key"] == rec["key"]
    sc = load_scenario("seed-arm")
    np.testing.assert_allclose(one["draw"]["frames"][0], sc.robot.joints(sc.start)[0], atol=1e-6)
    for bad in ("/api/bench/1", "/api/bench/..%2F..", "/api/bench/0/run/99", "/api/bench/0/run/-1"):
        r = client.get(bad)
        assert r.status_code == 404 and "error" in r.json(), bad
    assert client.get("/static/..%2F..%2Ferrors.py").status_code == 404


def test_bench_records_paths_for_small_sweeps_only(tmp_path, bench_root):
    recs = [json.loads(x) for x in (bench_root / "arm" / "runs.jsonl").read_text().splitlines()]
    ok = [r for r in recs if r["success"]]
    assert ok and all(len(r["path"]["states"]) >= 2 for r in ok)
    sc = load_scenario("seed-arm")
    for r in ok:
        assert_path_valid(Problem.from_scenario(sc, 0), Result(r["planner"], True, np.asarray(r["path"]["states"])))
    out = tmp_path / "off"
    assert cli("bench", "seed-arm", "--planners", "rrt-connect", "--runs", "1", "--paths", "off", "--quiet",
               "--out", out).returncode == 0
    assert "path" not in json.loads((out / "runs.jsonl").read_text())


# ---- the command and the page in a real browser --------------------------------------------------
@pytest.fixture(scope="module")
def server(bench_root):
    """`planarmp serve` as a user starts it, with a crashing planner plugged in."""
    env = plugin_env("crashy_planners")
    p = subprocess.Popen([sys.executable, "-m", "planarmp.cli", "serve", "--port", "0", "--bench", str(bench_root)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = p.stdout.readline()
    assert line.startswith("planarmp serve: http://127.0.0.1:"), line + p.stderr.read()
    url = line.split()[2]
    yield url, p
    if p.poll() is None:
        p.terminate()
        p.wait(20)


def _post(url, body):
    req = urllib.request.Request(url, json.dumps(body).encode(), {"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_serve_survives_a_crashing_and_a_hanging_planner(server):
    url, p = server
    t0 = time.time()
    status, d = _post(url + "api/plan", {"scenario": "seed-arm", "planner": "test:sigkill"})
    assert status == 422 and "died" in d["error"] and "SIGKILL" in d["error"]
    status, d = _post(url + "api/plan", {"scenario": "seed-arm", "planner": "test:hang", "time_limit": 0.5})
    assert status == 422 and "stopped after" in d["error"]
    assert time.time() - t0 < 60
    status, d = _post(url + "api/plan", {"scenario": "seed-arm", "planner": "rrt-connect"})
    assert status == 200 and d["success"] and p.poll() is None


def test_serve_refuses_bad_options_in_one_line():
    for args, words in ((["--port", "70000"], "--port"), (["--bench", "/no/such/dir"], "not a directory"),
                        (["--max-time", "0"], "--max-time")):
        r = subprocess.run([sys.executable, "-m", "planarmp.cli", "serve", *args], capture_output=True, text=True,
                           timeout=60)
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and words in r.stderr, r.stderr


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_serve_stops_cleanly_on_sigterm_and_ctrl_c(sig):
    import signal
    p = subprocess.Popen([sys.executable, "-m", "planarmp.cli", "serve", "--port", "0"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    url = p.stdout.readline().split()[2]
    with urllib.request.urlopen(url + "api/scenarios", timeout=30) as r:
        assert r.status == 200
    p.send_signal(getattr(signal, sig))
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0 and "stopped" in out and "Traceback" not in err, (p.returncode, out, err)


@pytest.fixture(scope="module")
def page(server):
    pw_api, exe = playwright_and_chromium()
    SHOTS.mkdir(parents=True, exist_ok=True)
    with pw_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=[
            "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
            "--disable-component-update", "--disable-sync"])
        # Playwright's string predicates run as eval, which the app's CSP forbids; the page's
        # behaviour under its CSP is tested in test_web_hostile.py
        pg = browser.new_page(viewport={"width": 1400, "height": 1000}, bypass_csp=True)
        errors = []
        pg.on("pageerror", lambda e: errors.append(str(e)))
        # no network but this server: anything else the page asks for fails the test
        outside = []
        pg.route("**/*", lambda route: route.continue_() if route.request.url.startswith(server[0])
                 else (outside.append(route.request.url), route.abort()))
        pg.goto(server[0])
        pg.wait_for_selector("body[data-ready='1']", timeout=60_000)
        yield pg
        assert not errors, errors
        assert not outside, outside
        browser.close()


def _points(pg, selector):
    return [[float(v) for v in p.split(",")] for p in pg.get_attribute(selector, "points").split()]


def test_browser_scenes_page_draws_every_scene_and_shows_parse_errors(page):
    page.goto(page.url.split("#")[0] + "#scenes")  # each browser test opens its own tab (any order)
    for name in ("seed-arm", "seed-car", "seed-needle-1", "parking-parallel"):
        page.click(f"#scene-list button[data-scenario='{name}']")
        page.wait_for_function(f"document.getElementById('scene-title').textContent === '{name}'")
        sc = load_scenario(name)
        assert page.locator("#scene-svg polygon.obstacle").count() == len(sc.scene.obstacles)
        assert page.locator("#scene-svg .robot-start:not(.front)").count() == 1
        assert page.locator("#scene-svg .robot-goal:not(.front)").count() == len(sc.goals)
        # a rigid body's front is marked: which way the car or needle points
        fronts = page.locator("#scene-svg circle.front")
        if sc.robot.kind == "arm":
            assert fronts.count() == 0
        else:
            assert fronts.count() == 1 + sum(g.state is not None for g in sc.goals)
            x = float(sc.robot.local_polygon[:, 0].max())
            want = sc.start[:2] + x * np.array([np.cos(sc.start[2]), np.sin(sc.start[2])])
            got = [float(fronts.first.get_attribute(a)) for a in ("cx", "cy")]
            np.testing.assert_allclose(got, want, atol=1e-4)
    page.screenshot(path=str(SHOTS / "serve-scenes.png"))
    page.fill("#parse-text", 'format = 1\nname = "broken"\n[robot]\ntype = "arm"\n')
    page.click("#parse-btn")
    page.wait_for_function("document.getElementById('parse-error').textContent.length > 0")
    msg = page.inner_text("#parse-error")
    assert "<pasted scenario>" in msg and "\n" not in msg.strip()
    # an uploaded file is parsed the same way and drawn
    text = (REPO / "planarmp" / "scenarios" / "car-trap.toml").read_text()
    page.set_input_files("#parse-file", files=[{"name": "mine.toml", "mimeType": "text/plain",
                                                "buffer": text.replace('name = "car-trap"', 'name = "mine"').encode()}])
    page.wait_for_function("document.getElementById('scene-title').textContent === 'mine'")
    assert page.inner_text("#parse-error") == ""
    assert page.locator("#scene-svg polygon.obstacle").count() == len(load_scenario("car-trap").scene.obstacles)
    # ... and planned like a shipped one
    page.click("#scene-plan-btn")
    page.wait_for_function("document.getElementById('plan-scene').value === '<pasted>' && "
                           "[...document.querySelectorAll('#plan-planner option')].some(o => o.value === 'rrt-connect')")
    page.select_option("#plan-planner", "rrt-connect")
    page.dispatch_event("#plan-planner", "change")
    page.click("#plan-btn")
    page.wait_for_function("document.querySelectorAll('#results tbody tr').length === 1", timeout=120_000)
    assert page.locator("#results .stat-success").inner_text() == "ok"
    page.click("#clear-btn")


def _plan(page, scene, planner, goal=0):
    page.goto(page.url.split("#")[0] + "#plan")
    page.select_option("#plan-scene", scene)
    page.dispatch_event("#plan-scene", "change")
    page.wait_for_function(f"[...document.querySelectorAll('#plan-planner option')].some(o => o.value === '{planner}')")
    page.select_option("#plan-planner", planner)
    page.dispatch_event("#plan-planner", "change")
    page.select_option("#plan-goal", str(goal))
    n = page.locator("#results tbody tr").count()
    page.click("#plan-btn")
    page.wait_for_function(f"document.querySelectorAll('#results tbody tr').length > {n}", timeout=120_000)
    row = page.locator("#results tbody tr").last
    # the animation runs to the end of the path
    page.wait_for_function("document.getElementById('plan-svg').dataset.playing === '0' && "
                           "document.getElementById('plan-svg').dataset.t === '1.000'", timeout=30_000)
    return row


def test_browser_page_cannot_post_a_plan_as_plain_text(page):
    """In the browser: the page's own JSON requests work; a plain-text POST (what a cross-site
    form or a no-preflight fetch sends) is refused by the server with a JSON error."""
    status, text = page.evaluate("""async () => {
        const r = await fetch('/api/plan', {method: 'POST', headers: {'Content-Type': 'text/plain'},
                                            body: JSON.stringify({scenario: 'seed-arm', planner: 'rrt-connect'})});
        return [r.status, await r.text()];
    }""")
    assert status == 415 and json.loads(text) == {"error": "a POST must be application/json"}
    status = page.evaluate("""async () => (await fetch('/api/parse', {method: 'POST',
        headers: {'Content-Type': 'application/json'}, body: JSON.stringify({text: 'format = 1'})})).status""")
    assert status == 400  # reached the route: a parse error, not a refusal


def test_browser_plans_seed_arm_with_prm_and_animates_it(page):
    row = _plan(page, "seed-arm", "prm")
    assert row.locator(".stat-success").inner_text() == "ok"
    length = float(row.locator(".stat-length").inner_text())
    assert length > 0 and int(row.locator(".stat-checks").inner_text()) > 0
    sc = load_scenario("seed-arm")
    trace = _points(page, "#plan-svg polyline.path")
    assert len(trace) > 10
    np.testing.assert_allclose(trace[0], sc.robot.end_effector(sc.start[None])[0], atol=1e-3)
    np.testing.assert_allclose(trace[-1], sc.robot.end_effector(sc.goals[0].state[None])[0], atol=1e-3)
    robot = _points(page, "#plan-svg .robot-anim")  # the arm at the end of its animation: the goal
    np.testing.assert_allclose(robot, sc.robot.joints(sc.goals[0].state)[0], atol=1e-3)
    page.check("#show-graph")
    assert page.locator("#plan-svg path.graph").count() == 1
    page.screenshot(path=str(SHOTS / "serve-plan.png"))
    # scrubbing moves the robot back to the start
    page.fill("#scrub", "0")
    page.dispatch_event("#scrub", "input")
    np.testing.assert_allclose(_points(page, "#plan-svg .robot-anim"), sc.robot.joints(sc.start)[0], atol=1e-3)
    # a second planner overlays in another colour
    _plan(page, "seed-arm", "rrt-connect")
    strokes = page.eval_on_selector_all("#plan-svg polyline.path", "els => els.map(e => e.getAttribute('stroke'))")
    assert len(strokes) == 2 and strokes[0] != strokes[1]
    page.uncheck("#show-graph")
    page.screenshot(path=str(SHOTS / "serve-overlay.png"))
    with page.expect_download() as dl:
        row = page.locator("#results tbody tr").first
        row.locator("a.dl-json").click()
    data = json.loads(Path(dl.value.path()).read_text())
    assert data["planner"] == "prm" and data["success"] and len(data["states"]) >= 2


def test_browser_draws_the_kinematic_chains_walls_and_plans_through_the_horn(page):
    sc = load_scenario("kinematic-chain-10")
    page.goto(page.url.split("#")[0] + "#scenes")
    page.click("#scene-list button[data-scenario='kinematic-chain-10']")
    page.wait_for_function("document.getElementById('scene-title').textContent === 'kinematic-chain-10'")
    walls = page.locator("#scene-svg polyline.obstacle.wall")
    assert walls.count() == 2 and page.locator("#scene-svg polygon.obstacle").count() == 0
    for i, P in enumerate(sc.scene.outlines):
        np.testing.assert_allclose(_points(page, f"#scene-svg polyline.obstacle.wall >> nth={i}"), P, atol=1e-5)
    assert walls.first.evaluate("e => getComputedStyle(e).fill") == "none"  # a wall, not a filled polygon
    row = _plan(page, "kinematic-chain-10", "rrt-connect")
    assert row.locator(".stat-success").inner_text() == "ok"
    np.testing.assert_allclose(_points(page, "#plan-svg .robot-anim"), sc.robot.joints(sc.goals[0].state)[0],
                               atol=1e-3)
    page.screenshot(path=str(SHOTS / "serve-kinematic-chain.png"))
    page.click("#clear-btn")


def test_browser_plans_seed_needle_with_the_lattice(page):
    page.goto(page.url.split("#")[0] + "#plan")
    page.click("#clear-btn")
    row = _plan(page, "seed-needle-1", "needle-lattice")
    assert row.locator(".stat-success").inner_text() == "ok"
    sc = load_scenario("seed-needle-1")
    trace = np.asarray(_points(page, "#plan-svg polyline.path"))
    g = sc.goals[0]
    assert np.hypot(*(trace[-1] - g.position)) <= g.tolerance + 1e-3
    np.testing.assert_allclose(trace[0], sc.start[:2], atol=1e-3)
    assert page.locator("#plan-svg circle.goal-disc").count() == 1
    page.screenshot(path=str(SHOTS / "serve-needle.png"))


def test_browser_shows_a_failed_plan_and_keeps_working(page):
    page.goto(page.url.split("#")[0] + "#plan")
    page.select_option("#plan-scene", "seed-arm")
    page.dispatch_event("#plan-scene", "change")
    page.wait_for_function("[...document.querySelectorAll('#plan-planner option')].some(o => o.value === 'prm')")
    page.fill("#plan-time", "3600")
    page.click("#plan-btn")
    page.wait_for_function("document.getElementById('plan-status').classList.contains('error')")
    assert "time limit" in page.inner_text("#plan-status")
    page.fill("#plan-time", "10")


def test_browser_grid_page_draws_a_search(page):
    page.goto(page.url.split("#")[0] + "#grid")
    page.fill("#grid-size", "60")
    page.select_option("#grid-alg", "astar-euclidean")
    page.click("#grid-btn")
    page.wait_for_function("document.getElementById('grid-canvas').dataset.expanded > 0")
    assert "cost" in page.inner_text("#grid-stats")
    # the canvas has the path's orange and the expanded cells' blue
    colours = page.evaluate("""() => { const c = document.getElementById('grid-canvas');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; const seen = new Set();
        for (let i = 0; i < d.length; i += 4) seen.add(`${d[i]},${d[i+1]},${d[i+2]}`); return [...seen]; }""")
    assert "255,127,14" in colours and "158,202,225" in colours
    page.screenshot(path=str(SHOTS / "serve-grid.png"))


def test_browser_bench_page_plots_a_sweep_and_shows_a_run(page):
    page.goto(page.url.split("#")[0] + "#bench")
    page.wait_for_selector("#bench-time .boxlayer .trace", timeout=30_000)
    for div in ("bench-success", "bench-time", "bench-length", "bench-checks"):
        assert page.locator(f"#{div} .main-svg").count() >= 1, div
    assert page.locator("#bench-time .boxlayer .trace").count() == 2  # prm, rrt-connect
    assert page.locator("#bench-table tbody tr").count() == 2
    assert "3/3" in page.inner_text("#bench-table tbody")
    # a click on a run's point draws that run's path
    box = page.locator("#bench-time .point").first.bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_selector("#bench-svg polyline.path", timeout=30_000)
    assert "seed" in page.inner_text("#bench-run-title")
    # unticking a planner removes its box
    page.locator("#bench-planners input").first.uncheck()
    page.wait_for_function("document.querySelectorAll('#bench-time .boxlayer .trace').length === 1")
    page.locator("#bench-planners input").first.check()
    page.screenshot(path=str(SHOTS / "serve-bench.png"), full_page=True)


def test_browser_plays_a_trajectory_in_real_time_with_its_clock(page):
    """A car that states its drive limits: the plan's animation is its trajectory, evenly in
    time, and the clock under the player shows time, speed and steering at the slider's time."""
    import re
    text = (REPO / "planarmp" / "scenarios" / "parking-parallel.toml").read_text()
    text = re.sub(r"(turning_radius = [0-9.]+\n)", r"\1wheelbase = 2.8\n[robot.limits]\nspeed = 2.5\naccel = 1.0\n"
                  r"steer_rate = 0.5\n", text, count=1).replace('name = "parking-parallel"', 'name = "timed"')
    page.goto(page.url.split("#")[0] + "#scenes")
    page.fill("#parse-text", text)
    page.click("#parse-btn")
    page.wait_for_function("document.getElementById('scene-title').textContent === 'timed'")
    page.click("#scene-plan-btn")
    page.wait_for_function("[...document.querySelectorAll('#plan-planner option')].some(o => o.value === 'hybrid-astar')")
    page.select_option("#plan-planner", "hybrid-astar")
    page.dispatch_event("#plan-planner", "change")
    n = page.locator("#results tbody tr").count()
    page.click("#plan-btn")
    page.wait_for_function(f"document.querySelectorAll('#results tbody tr').length > {n}", timeout=120_000)
    duration = page.evaluate("state.results[state.results.length - 1].res.trajectory.duration_s")
    assert duration > 5  # seconds of driving, not the 4 s of a path's animation
    assert page.evaluate("playSeconds()") == pytest.approx(duration)
    page.evaluate("play(false); setFrame(0.5)")
    clock = page.inner_text("#clock")
    m = re.match(r"t = ([0-9.]+) / ([0-9.]+) s, v = (-?[0-9.]+) m/s, steer = (-?[0-9.]+) deg", clock)
    assert m, clock
    assert float(m[2]) == pytest.approx(duration, abs=0.05)
    assert abs(float(m[1]) - duration / 2) <= duration / 100 + 0.05
    assert abs(float(m[3])) <= 2.5 and abs(float(m[4])) <= np.degrees(np.arctan(2.8 / 4.5)) + 0.1
    page.click("#clear-btn")
