"""`planarmp serve` against hostile and heavy input: a shared bench directory whose names carry
script, polygons that would stall a process, requests from other sites, malformed values, a
stop signal while plans run.  Each probe that once found a defect stays here as a regression
test; the page is driven in headless Chromium under the app's own Content-Security-Policy."""
from __future__ import annotations

import json
import os
import re
import signal
import statistics
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("starlette", reason="skipped, because the web extra is not installed (pip install "
                                        "'planarmp[web]')")
pytest.importorskip("httpx2", reason="skipped, because httpx2 (Starlette's test client) is not installed")
from conftest import REPO, cli, playwright_and_chromium, plugin_env  # noqa: E402
from starlette.testclient import TestClient  # noqa: E402

from planarmp.web.app import create_app  # noqa: E402

pytestmark = pytest.mark.xdist_group("web-hostile")
STATIC = REPO / "planarmp" / "web" / "static"
#: what each payload does if it ever runs: it marks the page and tries to start a plan
RUN = "window.__pwned=(window.__pwned||0)+1;fetch('/api/plan',{method:'POST',headers:{'Content-Type':" \
      "'application/json'},body:JSON.stringify({scenario:'seed-arm',planner:'prm'})})"
PLANNER = f'prm<img src=x onerror="{RUN}">'
PARAM_KEY = f"<svg onload=\"{RUN}\">"
PARAM_VALUE = f"</td><script>{RUN}</script>"
SCENARIO = f'park"><img src=y onerror="{RUN}"><b>bold</b>'
NAME = f"<iframe srcdoc='<script>{RUN}</script>'>"
DESCRIPTION = f"<a href=\"javascript:{RUN}\">a link</a> & <i>more</i>"
OBSTACLE = f"<style onload=\"{RUN}\">wall</style>"
INJECTED = "img[src=x], img[src=y], iframe, svg[onload], [onerror], [onload], a[href^='javascript'], script:not([src])"


def _scene_text(name: str, description: str) -> str:
    text = (REPO / "planarmp" / "scenarios" / "seed-car.toml").read_text()
    text = re.sub(r'(?m)^name = .*$', f"name = {json.dumps(name)}", text, count=1)
    text = re.sub(r'(?m)^description = .*$', f"description = {json.dumps(description)}", text, count=1)
    return text.replace('name = "O1 square"', f"name = {json.dumps(OBSTACLE)}", 1)


@pytest.fixture(scope="module")
def dirs(tmp_path_factory):
    """Two bench directories: a real sweep ("plain"), and the same sweep with payloads in every
    name a shared directory could carry ("hostile")."""
    root = tmp_path_factory.mktemp("hostile")
    plain = root / "a-plain"
    p = cli("bench", "seed-car", "--planners", "rrt-connect", "--runs", "2", "--time-limit", "10", "--quiet",
            "--out", plain)
    assert p.returncode == 0, p.stderr
    hostile = root / "b-hostile"
    hostile.mkdir()
    recs = [json.loads(x) for x in (plain / "runs.jsonl").read_text().splitlines()]
    with open(hostile / "runs.jsonl", "w") as f:
        for i, r in enumerate(recs):
            r.update(planner=PLANNER, params={PARAM_KEY: PARAM_VALUE}, scenario=SCENARIO, key=f"{SCENARIO}|{i}")
            f.write(json.dumps(r) + "\n")
    (hostile / "scenarios.json").write_text(json.dumps({SCENARIO: _scene_text(NAME, DESCRIPTION)}))
    return root, plain, hostile


@pytest.fixture(scope="module")
def served(tmp_path_factory, dirs):
    """One `planarmp serve` for the probes that need a real server: --bench on the hostile and
    plain directories and a large run file (20,000 records, > 5 MB), the test planners plugged in."""
    root = dirs[0]
    big = root / "c-big"
    big.mkdir(exist_ok=True)
    rec = json.loads((dirs[1] / "runs.jsonl").read_text().splitlines()[0])
    with open(big / "runs.jsonl", "w") as f:
        for i in range(20_000):
            f.write(json.dumps(dict(rec, key=f"k{i}", run=i)) + "\n")
    assert (big / "runs.jsonl").stat().st_size > 5_000_000
    p, url = _serve(tmp_path_factory.mktemp("serve"), "--bench", root, "--jobs", "2")
    yield url
    p.terminate()
    p.wait(20)


@pytest.fixture(scope="module")
def client(dirs):
    with TestClient(create_app([str(dirs[0])], max_jobs=2, max_time=60.0)) as c:
        yield c


def _children(pid: int) -> set[int]:
    """Every live descendant of process pid (from /proc)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    parent[int(d)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out.update(kids)
        todo += kids
    return out


def _serve(tmp: Path, *args):
    env = plugin_env("crashy_planners")
    p = subprocess.Popen([sys.executable, "-m", "planarmp.cli", "serve", "--port", "0", *map(str, args)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = p.stdout.readline()
    assert line.startswith("planarmp serve: http://127.0.0.1:"), line + p.stderr.read()
    return p, line.split()[2]


def _status(url: str, body=None) -> tuple[int, str]:
    """(status, the first 200 bytes of the reply) of a request whose reply is not parsed."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data, {"Content-Type": "application/json"} if body is not None else {})
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            return r.status, r.read()[:200].decode("latin-1")
    except urllib.error.HTTPError as e:
        return e.code, e.read()[:200].decode("latin-1")


def _request(url: str, body=None, headers=None, timeout=120):
    data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
    h = {"Content-Type": "application/json"} if body is not None else {}
    req = urllib.request.Request(url, data, {**h, **(headers or {})})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


# ---- markup: the second wall, and no way in for data -------------------------------------------
def test_every_reply_carries_a_csp_that_allows_only_the_apps_own_scripts(client):
    for path in ("/", "/static/app.js", "/api/scenarios", "/api/bench/9"):
        r = client.get(path)
        csp = r.headers["content-security-policy"]
        script = next(d for d in csp.split(";") if d.strip().startswith("script-src")).split()[1:]
        assert script == ["'self'"], csp
        assert "object-src 'none'" in csp and "frame-ancestors 'none'" in csp
        assert r.headers["x-content-type-options"] == "nosniff"


def test_the_page_has_no_inline_script_and_the_code_never_writes_markup():
    html = (STATIC / "index.html").read_text()
    for m in re.finditer(r"<script\b([^>]*)>(.*?)</script>", html, re.S):
        assert "src=" in m[1] and not m[2].strip(), m[0]
    assert not re.search(r"\son[a-z]+\s*=", html, re.I)  # no inline handlers
    js = (STATIC / "app.js").read_text()
    for sink in ("innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(", "new Function"):
        assert sink not in js, sink


# ---- heavy input ------------------------------------------------------------------------------------
def test_a_large_polygon_is_parsed_in_a_worker_under_the_vertex_cap(client):
    from planarmp.web import work
    n = 20_000
    th = np.arange(n) * 2 * np.pi / n
    r = 3 + np.random.default_rng(0).random(n)
    verts = [[round(float(x), 6), round(float(y), 6)] for x, y in np.c_[50 + r * np.cos(th), 50 + r * np.sin(th)]]
    text = _scene_text("big", "one large polygon").replace("[[obstacle]]", f"[[obstacle]]\nvertices = {verts}\n"
                                                          "[[obstacle]]", 1)
    text = re.sub(r"bounds = \[\[.*\]\]", "bounds = [[0, 100], [0, 100]]", text, count=1)
    ok = client.post("/api/parse", json={"text": text})
    assert ok.status_code == 200, ok.text
    assert len(ok.json()["obstacles"][0]["points"]) == n
    assert work.MAX_VERTICES >= 100_000  # the documented cap


def test_deep_json_odd_values_and_foreign_digits_get_one_clear_error(client):
    deep = b"[" * 100_000 + b"]" * 100_000
    r = client.post("/api/plan", content=deep, headers={"Content-Type": "application/json"})
    assert r.status_code == 400 and r.json()["error"] == "the request body is nested too deeply"
    for bad in (True, "5", None, [1]):
        r = client.post("/api/plan", json={"scenario": "seed-arm", "planner": "prm", "time_limit": bad})
        assert r.status_code == 400 and "'time_limit' must be a number of seconds" in r.json()["error"], bad
    r = client.post("/api/plan", json={"scenario": "seed-arm", "planner": "prm", "time_limit": 100})
    assert r.status_code == 400 and "(0, 60] s on this server" in r.json()["error"]
    for path in ("/api/bench/0/run/\uff11", "/api/bench/\uff10", "/api/bench/0/run/\u0661", "/api/bench/0?offset=\uff11"):
        r = client.get(path)
        assert r.status_code == 404 and "numbers (0-9)" in r.json()["error"], path
    r = client.post("/api/parse", json={"text": 'format = 1\nname = "x"\n[workspace]\nbounds = [[0, 10], [0, 10]]\n'
                                                '[robot]\nkind = "arm"\n'})
    assert r.status_code == 400
    assert r.json()["error"] == "<pasted scenario>: robot.kind: unknown key; robot.type is missing (arm, car or needle)"
    for body, words in (({"size": True}, "'size' must be an integer"), ({"kind": 3}, "'kind' must be a string")):
        r = client.post("/api/grid/plan", json=body)
        assert r.status_code == 400 and words in r.json()["error"]


def test_api_gets_from_other_sites_are_refused(client):
    for site in ("cross-site", "same-site"):
        r = client.get("/api/bench", headers={"Sec-Fetch-Site": site})
        assert r.status_code == 403 and "cross-site request refused" in r.json()["error"]
    for site in ("same-origin", "none"):
        assert client.get("/api/bench", headers={"Sec-Fetch-Site": site}).status_code == 200
    assert client.get("/", headers={"Sec-Fetch-Site": "cross-site"}).status_code == 200  # a link to the page


def test_run_listings_come_in_pages(client, dirs, monkeypatch):
    from planarmp.web import app as web_app
    monkeypatch.setattr(web_app, "RUNS_PAGE", 1)
    ids = {d["label"]: d["id"] for d in client.get("/api/bench").json()}
    first = client.get(f"/api/bench/{ids[dirs[0].name + '/a-plain']}").json()
    assert len(first["runs"]) == 1 and first["total"] == 2 and first["next"] == 1
    second = client.get(f"/api/bench/{ids[dirs[0].name + '/a-plain']}?offset=1").json()
    assert [r["index"] for r in second["runs"]] == [1] and second["next"] is None


# ---- the server as a process ------------------------------------------------------------------------
def test_a_ping_answers_at_once_while_the_heaviest_requests_run(served):
    """A 1024-cell Dijkstra, a large run file's listing and a 20,000-vertex parse at once: the
    event loop only routes, so a ping is answered within 100 ms (median of 10)."""
    url = served
    big = next(d["id"] for d in _request(url + "api/bench")[1] if d["label"].endswith("c-big"))
    n = 20_000
    th = np.arange(n) * 2 * np.pi / n
    r = 3 + np.random.default_rng(1).random(n)
    verts = [[round(50 + float(a * np.cos(t)), 6), round(50 + float(a * np.sin(t)), 6)] for a, t in zip(r, th)]
    text = _scene_text("big", "x").replace("[[obstacle]]", f"[[obstacle]]\nvertices = {verts}\n[[obstacle]]", 1)
    text = re.sub(r"bounds = \[\[.*\]\]", "bounds = [[0, 100], [0, 100]]", text, count=1)
    # the heavy replies are read as bytes: parsing 10 MB of JSON in this process would stall the
    # ping's own thread here, not the server
    heavy = [lambda: _status(url + "api/grid/plan", {"kind": "density:0.1", "size": 1024, "algorithm": "dijkstra"}),
             lambda: _status(url + f"api/bench/{big}"), lambda: _status(url + f"api/bench/{big}"),
             lambda: _status(url + "api/parse", {"text": text})]
    results = []
    threads = [threading.Thread(target=lambda f=f: results.append(f())) for f in heavy]
    for t in threads:
        t.start()
    time.sleep(0.3)
    pings = []
    for _ in range(10):
        t0 = time.perf_counter()
        assert _request(url + "api/ping")[0] == 200
        pings.append(time.perf_counter() - t0)
        time.sleep(0.1)
    for t in threads:
        t.join(120)
    assert [r[0] for r in results] == [200] * 4, [(r[0], r[1] if r[0] != 200 else "") for r in results]
    assert statistics.median(pings) < 0.1 and max(pings) < 1.0, pings


def test_sigterm_kills_running_plans_and_the_server_exits_at_once(tmp_path):
    p, url = _serve(tmp_path, "--jobs", "2")
    answers = []
    threads = [threading.Thread(target=lambda: answers.append(
        _request(url + "api/plan", {"scenario": "seed-arm", "planner": "test:slow", "time_limit": 20})[0]))
        for _ in range(2)]
    for t in threads:
        t.start()
    t0 = time.time()
    while time.time() - t0 < 30 and len(_children(p.pid)) < 3:  # the fork server and two plans' workers
        time.sleep(0.1)
    kids = _children(p.pid)
    assert len(kids) >= 3, kids
    t0 = time.perf_counter()
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=30)
    took = time.perf_counter() - t0
    assert p.returncode == 0 and "stopped" in out and "Traceback" not in err, (out, err)
    assert took < 2.0, took
    for t in threads:
        t.join(10)
    assert answers == [503, 503] or all(a in (503, None) for a in answers), answers
    t0 = time.time()
    while time.time() - t0 < 2 and any(os.path.exists(f"/proc/{k}") and _alive(k) for k in kids):
        time.sleep(0.05)
    assert not [k for k in kids if os.path.exists(f"/proc/{k}") and _alive(k)]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_a_planner_that_ignores_its_limit_is_stopped_and_reported(served):
    status, d = _request(served + "api/plan", {"scenario": "seed-arm", "planner": "test:spin", "time_limit": 0.5})
    assert status == 422 and d["error"] == "test:spin did not return within its time limit of 0.5 s: stopped after 1.5 s"
    assert _request(served + "api/plan", {"scenario": "seed-arm", "planner": "rrt-connect"})[0] == 200


# ---- the page in Chromium, under its own CSP --------------------------------------------------------
@pytest.fixture(scope="module")
def page(served):
    pw_api, exe = playwright_and_chromium()
    url = served
    with pw_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu", "--no-first-run"])
        pg = browser.new_page(viewport={"width": 1200, "height": 800})  # the app's CSP in force
        errors, dialogs = [], []
        pg.on("pageerror", lambda e: errors.append(str(e)))
        pg.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
        pg.goto(url)
        pg.wait_for_selector("body[data-ready='1']", timeout=60_000)
        yield pg
        assert not errors and not dialogs, (errors, dialogs)
        browser.close()


def _until(page, js: str, timeout: float = 60.0):
    """Poll a JS expression (evaluated through the debugger, which the page's CSP allows) until truthy."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        v = page.evaluate(js)
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {js}")


def _pick_bench_dir(page, label_end: str):
    value = _until(page, f"[...document.querySelectorAll('#bench-dir option')].find(o => o.textContent.endsWith("
                         f"{json.dumps(label_end)}))?.value")
    page.select_option("#bench-dir", value)
    page.dispatch_event("#bench-dir", "change")


def test_browser_shows_hostile_bench_names_as_text_and_runs_nothing(page):
    page.goto(page.url.split("#")[0] + "#bench")
    _pick_bench_dir(page, "b-hostile")
    label = f"{PLANNER}[{PARAM_KEY}={PARAM_VALUE}]"
    _until(page, f"document.querySelector('#bench-table tbody td')?.textContent === {json.dumps(label)} && "
                 f"document.querySelector('#bench-success .xtick text')?.textContent === {json.dumps(label)}")
    assert page.evaluate("document.querySelector('#bench-planners label').textContent") == f" {label}"
    assert page.evaluate("document.querySelector('#bench-planners input').value") == label
    assert page.evaluate("document.querySelector('#bench-table tbody td').textContent") == label
    assert page.evaluate("document.querySelector('#bench-success .xtick text').textContent") == label
    assert page.evaluate("document.querySelector('#bench-exp option').textContent") == f"{SCENARIO}#0"
    page.evaluate("showBenchRun(0)")
    _until(page, "document.querySelector('#bench-svg polyline.path')")
    title = page.evaluate("document.getElementById('bench-run-title').textContent")
    assert title.startswith(f"{SCENARIO} goal 0: {label}, seed ")
    assert page.evaluate("document.querySelector('#bench-svg title').textContent") == OBSTACLE
    # the same names pasted as a scenario
    page.goto(page.url.split("#")[0] + "#scenes")
    page.fill("#parse-text", _scene_text(NAME, DESCRIPTION))
    page.click("#parse-btn")
    _until(page, f"document.getElementById('scene-title').textContent === {json.dumps(NAME)}")
    assert DESCRIPTION in page.evaluate("document.getElementById('scene-desc').textContent")
    assert page.evaluate("[...document.querySelectorAll('#plan-scene option')].pop().textContent") == f"{NAME} (pasted)"
    time.sleep(0.5)  # an image's onerror would have fired by now
    assert page.evaluate("window.__pwned") is None
    assert page.evaluate(f"document.querySelectorAll({json.dumps(INJECTED)}).length") == 0
    # the second wall: even a script element inserted into the page does not run
    page.evaluate("(() => { const s = document.createElement('script'); s.textContent = 'window.__inline = 1'; "
                  "document.head.appendChild(s); })()")
    assert page.evaluate("window.__inline") is None


def test_browser_switching_bench_directory_clears_the_run_shown(page):
    page.goto(page.url.split("#")[0] + "#bench")
    _pick_bench_dir(page, "a-plain")
    _until(page, "document.querySelectorAll('#bench-table tbody tr').length === 1")
    page.evaluate("showBenchRun(0)")
    _until(page, "document.querySelector('#bench-svg polyline.path')")
    _pick_bench_dir(page, "b-hostile")
    _until(page, "document.querySelector('#bench-table tbody td')?.textContent.startsWith('prm<img')")
    assert page.evaluate("document.getElementById('bench-svg').childElementCount") == 0
    assert page.evaluate("document.getElementById('bench-run-title').textContent") == ""


def test_browser_plan_status_stays_in_view_beside_a_long_parameter_list(page):
    page.goto(page.url.split("#")[0] + "#plan")
    page.select_option("#plan-scene", "seed-arm")
    page.dispatch_event("#plan-scene", "change")
    most = _until(page, "(() => { const o = [...document.querySelectorAll('#plan-planner option')]; return o.length && "
                        "o.map(x => x.value).find(v => v === 'ompl:InformedRRTstar'); })()")
    page.select_option("#plan-planner", most)
    page.dispatch_event("#plan-planner", "change")
    _until(page, "document.querySelectorAll('#plan-params label').length > 15")
    page.fill("#plan-time", "0.5")
    page.click("#plan-btn")
    _until(page, "document.getElementById('plan-status').textContent.includes('ompl:InformedRRTstar')")
    box = page.evaluate("(() => { const r = document.getElementById('plan-status').getBoundingClientRect(); "
                        "return [r.top, r.bottom, window.innerHeight]; })()")
    assert 0 <= box[0] and box[1] <= box[2], box
