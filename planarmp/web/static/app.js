// planarmp's page: scenes, plans, grids and benchmark results.  Geometry arrives in workspace
// units from the server (shapes.py); this file only scales, draws and animates it.
"use strict";

const COLORS = ["#ff7f0e", "#1f77b4", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#2ca02c"];
const OBSTACLE_COLORS = ["#8da0cb", "#a9a9a9", "#b3a2c7", "#9fb7c9", "#c2b8a3", "#8fb3b0"];  // not the start's green nor the goal's red
const SVGNS = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);

// ---- talking to the server ------------------------------------------------------------------
async function api(path, body) {
  const opts = body === undefined ? {} : {method: "POST", headers: {"Content-Type": "application/json"},
                                          body: JSON.stringify(body)};
  let resp;
  try { resp = await fetch(path, opts); } catch (e) { throw new Error("the server does not answer: " + e.message); }
  let data;
  try { data = await resp.json(); } catch (e) { throw new Error(`${resp.status}: not a JSON answer`); }
  if (!resp.ok) throw new Error(data.error || `${resp.status}`);
  return data;
}

function say(text) { $("message").textContent = text || ""; }

// Data never becomes markup: every text goes in through textContent or a DOM node made here.
// h("td", {className: "x"}, "text", node, ...): an element with properties and children.
function h(tag, props, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props || {})) {
    if (k === "dataset") Object.assign(e.dataset, v);
    else if (k === "style") Object.assign(e.style, v);
    else e[k] = v;
  }
  for (const c of children) e.append(c === null || c === undefined ? "" : (c instanceof Node ? c : String(c)));
  return e;
}

// Text for plotly, which reads a few HTML-like tags in labels: escaped, it shows as written.
function plotText(s) { return String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;"); }

// ---- drawing a world in SVG -------------------------------------------------------------------
function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}
const pts = (P) => P.map((p) => `${p[0]},${p[1]}`).join(" ");

// Sets up `svg` for a scene: a y-up world group inside a padded viewBox; returns the group.
function worldGroup(svg, scene) {
  svg.replaceChildren();
  const [x0, x1, y0, y1] = scene.bounds;
  const pad = 0.03 * Math.max(x1 - x0, y1 - y0);
  svg.setAttribute("viewBox", `${x0 - pad} ${-(y1 + pad)} ${x1 - x0 + 2 * pad} ${y1 - y0 + 2 * pad}`);
  svg.setAttribute("preserveAspectRatio", "xMidYMid meet");
  const g = el("g", {transform: "scale(1,-1)", class: "world-group"}, svg);
  el("rect", {x: x0, y: y0, width: x1 - x0, height: y1 - y0, class: "bounds"}, g);
  scene.obstacles.forEach((o, i) => {
    // a polygon, or (closed false) a polyline wall of zero thickness
    const p = o.closed === false
      ? el("polyline", {points: pts(o.points), class: "obstacle wall", style: `stroke: ${OBSTACLE_COLORS[i % 6]}`}, g)
      : el("polygon", {points: pts(o.points), class: "obstacle", fill: OBSTACLE_COLORS[i % 6]}, g);
    el("title", {}, p).textContent = o.name;
  });
  return g;
}

// The robot's outline: an arm's joint polyline, or a body polygon.
function drawBody(g, scene, body, cls, color) {
  if (scene.robot.body === "polyline") {
    const e = el("polyline", {points: pts(body), class: `polyline-body ${cls}`}, g);
    if (color) e.style.stroke = color;  // inline: above the class's colour
    return e;
  }
  const e = scene.robot.body === "polygons"
    ? el("path", {d: pathOf(body), class: `body ${cls}`}, g)
    : el("polygon", {points: pts(body), class: `body ${cls}`}, g);
  if (color) { e.style.stroke = color; e.style.fill = color; }
  return e;
}

// An SVG path through several closed outlines (a body of several polygons).
function pathOf(polygons) {
  return polygons.map((P) => "M" + P.map((p) => `${p[0]},${p[1]}`).join(" L") + " Z").join(" ");
}

// A dot at a rigid body's front: which way a car or a needle points.
function drawFront(g, scene, front, cls) {
  if (!front) return null;
  const [x0, x1, y0, y1] = scene.bounds;
  return el("circle", {cx: front[0], cy: front[1], r: 0.008 * Math.max(x1 - x0, y1 - y0), class: `front ${cls}`}, g);
}

function drawProblem(g, scene, goalIndex) {
  drawBody(g, scene, scene.start.body, "robot-start");
  drawFront(g, scene, scene.start.front, "robot-start");
  scene.goals.forEach((goal) => {
    if (goalIndex !== undefined && goal.index !== goalIndex) return;
    if (goal.front) drawFront(g, scene, goal.front, "robot-goal");
    if (goal.body) drawBody(g, scene, goal.body, "robot-goal");
    else el("circle", {cx: goal.position[0], cy: goal.position[1], r: Math.max(goal.tolerance, 1e-9),
                       class: "goal-disc robot-goal"}, g);
  });
}

function setBody(e, scene, body) {
  if (scene.robot.body === "polygons") e.setAttribute("d", pathOf(body));
  else e.setAttribute("points", pts(body));
}

// ---- the scenes tab ---------------------------------------------------------------------------
const state = {scenarios: [], planners: [], scenes: {}, pasted: null, results: [], nextId: 1, playing: false,
               t: 0, bench: null};

async function loadScenarios() {
  state.scenarios = await api("/api/scenarios");
  const list = $("scene-list");
  list.replaceChildren();
  for (const s of state.scenarios) {
    const b = h("button", {title: s.description, dataset: {scenario: s.name}}, `${s.name} `,
                h("span", {className: "kind"}, s.robot));
    b.onclick = () => showScene(s.name);
    list.appendChild(b);
  }
  fillSceneSelect();
}

async function sceneJson(name) {
  if (name === "<pasted>") return state.pasted.scene;
  if (!state.scenes[name]) state.scenes[name] = await api(`/api/scenario/${encodeURIComponent(name)}`);
  return state.scenes[name];
}

function drawSceneTab(scene) {
  $("scene-title").textContent = scene.name;
  $("scene-desc").textContent = `${scene.robot.kind}; ${scene.obstacles.length} obstacles; `
    + `${scene.goals.length} goal(s). ${scene.description}`;
  const g = worldGroup($("scene-svg"), scene);
  drawProblem(g, scene);
  $("scene-plan-btn").disabled = false;
}

async function showScene(name) {
  try {
    const scene = await sceneJson(name);
    document.querySelectorAll("#scene-list button").forEach((b) => b.classList.toggle("active", b.dataset.scenario === name));
    state.shown = name;
    drawSceneTab(scene);
  } catch (e) { say(e.message); }
}

async function parsePasted() {
  const text = $("parse-text").value;
  $("parse-error").textContent = "";
  try {
    const scene = await api("/api/parse", {text});
    state.pasted = {scene, text};
    state.shown = "<pasted>";
    document.querySelectorAll("#scene-list button").forEach((b) => b.classList.remove("active"));
    drawSceneTab(scene);
    fillSceneSelect();
  } catch (e) { $("parse-error").textContent = e.message; }
}

// ---- the plan tab -----------------------------------------------------------------------------
function fillSceneSelect() {
  const sel = $("plan-scene");
  const keep = sel.value;
  sel.replaceChildren();
  const names = state.scenarios.map((s) => s.name);
  if (state.pasted) names.push("<pasted>");
  for (const n of names) {
    const o = document.createElement("option");
    o.value = n;
    o.textContent = n === "<pasted>" ? `${state.pasted.scene.name} (pasted)` : n;
    sel.appendChild(o);
  }
  if (names.includes(keep)) sel.value = keep;
}

function plannersFor(scene) {
  const kind = scene.robot.kind;
  return state.planners.filter((p) => p.robots.includes(kind)
    && !(kind === "carlike" && scene.robot.steering in p.refuses));
}

async function planSceneChanged() {
  const name = $("plan-scene").value;
  if (!name) return;
  const scene = await sceneJson(name);
  const goalSel = $("plan-goal");
  goalSel.replaceChildren();
  scene.goals.forEach((g) => {
    const o = document.createElement("option");
    o.value = g.index;
    o.textContent = `goal ${g.index}`;
    goalSel.appendChild(o);
  });
  const psel = $("plan-planner");
  const keep = psel.value;
  psel.replaceChildren();
  for (const p of plannersFor(scene)) {
    const o = document.createElement("option");
    o.value = p.name;
    o.textContent = p.name;
    psel.appendChild(o);
  }
  if ([...psel.options].some((o) => o.value === keep)) psel.value = keep;
  plannerChanged();
  redrawPlan();
}

function plannerChanged() {
  const spec = state.planners.find((p) => p.name === $("plan-planner").value);
  const box = $("plan-params");
  box.replaceChildren();
  $("plan-planner-help").textContent = spec ? spec.description : "";
  if (!spec) return;
  for (const p of spec.params) {
    const lab = document.createElement("label");
    lab.title = p.help + (p.range ? ` (in ${p.range})` : "");
    let input;
    if (p.type === "bool") {
      input = document.createElement("input");
      input.type = "checkbox";
      input.checked = !!p.default;
    } else if (p.choices) {
      input = document.createElement("select");
      for (const c of p.choices) {
        const o = document.createElement("option");
        o.value = o.textContent = c;
        input.appendChild(o);
      }
      input.value = p.default;
    } else {
      input = document.createElement("input");
      input.type = p.type === "str" ? "text" : "number";
      input.step = p.type === "int" ? "1" : "any";
      if (p.lo !== null && p.type !== "str") input.min = p.lo;
      if (p.hi !== null && p.type !== "str") input.max = p.hi;
      input.value = p.default;
    }
    input.name = p.name;
    input.dataset.type = p.type;
    input.dataset.default = JSON.stringify(p.default);
    lab.append(`${p.name} `, input);
    const h = document.createElement("span");
    h.className = "hint";
    h.textContent = ` ${p.help}`;
    lab.appendChild(h);
    box.appendChild(lab);
  }
}

// Parameters the user changed from their defaults (the scenario's own tables apply otherwise).
function paramValues() {
  const out = {};
  for (const input of $("plan-params").querySelectorAll("[name]")) {
    const def = JSON.parse(input.dataset.default);
    const v = input.type === "checkbox" ? input.checked : input.value;
    if (input.type === "checkbox" ? v !== def : String(v) !== String(def)) out[input.name] = v;
  }
  return out;
}

async function runPlan() {
  const name = $("plan-scene").value;
  const scene = await sceneJson(name);
  const body = {planner: $("plan-planner").value, goal: parseInt($("plan-goal").value || "0", 10),
                seed: parseInt($("plan-seed").value || "0", 10), time_limit: parseFloat($("plan-time").value),
                params: paramValues()};
  if (name === "<pasted>") body.text = state.pasted.text; else body.scenario = name;
  const status = $("plan-status");
  status.className = "status";
  status.textContent = `planning with ${body.planner} ...`;
  $("plan-btn").disabled = true;
  try {
    const res = await api("/api/plan", body);
    const id = state.nextId++;
    state.results.push({id, res, scene, sceneName: name, show: true, color: COLORS[(id - 1) % COLORS.length]});
    status.textContent = res.success
      ? `${res.planner}: path found in ${res.time_s.toFixed(3)} s, length ${res.path_length.toFixed(3)}`
      : `${res.planner}: no path: ${res.reason}`;
    if (!res.success) status.className = "status error";
    renderResults();
    state.t = 0;
    redrawPlan();
    if (res.success) play(true);
  } catch (e) {
    status.className = "status error";
    status.textContent = e.message;
  } finally {
    $("plan-btn").disabled = false;
  }
}

function fmt(v, digits) { return v === null || v === undefined ? "-" : (typeof v === "number" ? v.toFixed(digits) : v); }

function renderResults() {
  const tb = $("results").querySelector("tbody");
  tb.replaceChildren();
  for (const r of state.results) {
    const s = r.res.stats || {};
    const show = h("input", {type: "checkbox", checked: r.show});
    show.onchange = (ev) => { r.show = ev.target.checked; redrawPlan(); };
    const tr = h("tr", {dataset: {result: r.id}},
      h("td", {className: "swatch", style: {background: r.color}}), h("td", {}, show),
      h("td", {}, r.res.planner), h("td", {}, r.res.seed), h("td", {}, r.res.goal_index),
      h("td", {className: "stat-success"}, r.res.success ? "ok" : "failed"),
      h("td", {className: "stat-time"}, fmt(r.res.time_s, 4)), h("td", {className: "stat-length"}, fmt(r.res.path_length, 3)),
      h("td", {className: "stat-checks"}, fmt(s.collision_checks, 0)), h("td", {className: "stat-nodes"}, fmt(s.nodes, 0)),
      h("td"));
    const a = document.createElement("a");
    a.className = "dl-json";
    a.textContent = "download";
    const data = {...r.res};
    delete data.draw;
    a.href = URL.createObjectURL(new Blob([JSON.stringify(data, null, 1)], {type: "application/json"}));
    a.download = `${r.res.scenario}-${r.res.planner.replace(/[^A-Za-z0-9_-]/g, "_")}-seed${r.res.seed}.json`;
    tr.lastElementChild.appendChild(a);
    tb.appendChild(tr);
  }
}

// Draws the chosen scene, every shown result of it (tree, trace, moving robot).
async function redrawPlan() {
  const name = $("plan-scene").value;
  if (!name) return;
  const scene = await sceneJson(name);
  const svg = $("plan-svg");
  const g = worldGroup(svg, scene);
  drawProblem(g, scene, parseInt($("plan-goal").value || "0", 10));
  state.anim = [];
  for (const r of state.results) {
    if (!r.show || r.sceneName !== name || !r.res.success) continue;
    const d = r.res.draw;
    if ($("show-graph").checked && d.graph) {
      const path = d.graph.segments.map((s) => `M${s[0]},${s[1]}L${s[2]},${s[3]}`).join("");
      el("path", {d: path, class: "graph", "data-result": r.id}, g);
    }
    if (d.trace.length > 1) el("polyline", {points: pts(d.trace), class: "path", stroke: r.color, "data-result": r.id}, g);
  }
  for (const r of state.results) {
    if (!r.show || r.sceneName !== name || !r.res.success || !r.res.draw.frames.length) continue;
    const e = drawBody(g, scene, r.res.draw.frames[0], "robot-anim", r.color);
    e.dataset.result = r.id;
    const f = r.res.draw.fronts ? drawFront(g, scene, r.res.draw.fronts[0], "robot-anim") : null;
    state.anim.push({e, f, r, scene});
  }
  setFrame(state.t);
}

// Puts every animated robot at fraction t of its path; the slider shows t.
function setFrame(t) {
  state.t = Math.max(0, Math.min(1, t));
  $("scrub").value = Math.round(state.t * 1000);
  for (const a of state.anim || []) {
    const F = a.r.res.draw.frames;
    const i = Math.round(state.t * (F.length - 1));
    setBody(a.e, a.scene, F[i]);
    if (a.f) { const p = a.r.res.draw.fronts[i]; a.f.setAttribute("cx", p[0]); a.f.setAttribute("cy", p[1]); }
    a.e.dataset.frame = i;
  }
  $("plan-svg").dataset.t = state.t.toFixed(3);
  // a trajectory's clock: time, speed and steering where the last one shown is now
  const timed = (state.anim || []).filter((a) => a.r.res.draw.clock).pop();
  if (timed) {
    const c = timed.r.res.draw.clock, i = Math.round(state.t * (c.t.length - 1));
    $("clock").textContent = `t = ${c.t[i].toFixed(1)} / ${c.duration.toFixed(1)} s, v = ${c.v[i].toFixed(2)} m/s, `
      + `steer = ${c.steer_deg[i].toFixed(1)} deg`;
  } else {
    $("clock").textContent = "";
  }
}

// Seconds a whole animation takes: the longest shown trajectory's own duration (real time), else 4.
function playSeconds() {
  const ds = (state.anim || []).map((a) => a.r.res.draw.clock && a.r.res.draw.clock.duration).filter((d) => d);
  return ds.length ? Math.max(...ds) : 4;
}

function play(on) {
  state.playing = on;
  $("play-btn").textContent = on ? "Pause" : "Play";
  $("plan-svg").dataset.playing = on ? "1" : "0";
  if (!on) return;
  if (state.t >= 1) setFrame(0);
  let last = performance.now();
  const step = (now) => {
    if (!state.playing) return;
    setFrame(state.t + (now - last) / (1000 * playSeconds()));  // a trajectory in real time, a path in 4 s
    last = now;
    if (state.t >= 1) { play(false); return; }
    requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

// ---- the grid tab -----------------------------------------------------------------------------
async function runGrid() {
  const body = {kind: $("grid-kind").value, size: parseInt($("grid-size").value, 10),
                seed: parseInt($("grid-seed").value, 10), algorithm: $("grid-alg").value,
                connectivity: parseInt($("grid-conn").value, 10)};
  const stats = $("grid-stats");
  stats.className = "status";
  stats.textContent = "searching ...";
  try {
    const r = await api("/api/grid/plan", body);
    drawGrid(r);
    stats.textContent = (r.success
      ? `cost ${r.cost.toFixed(3)}, ${r.steps} steps, ${r.expansions} expanded`
        + (r.cells_scanned !== undefined ? `, ${r.cells_scanned} scanned` : "")
        + `, ${(r.time_s * 1e3).toFixed(2)} ms` : r.reason) + (r.warnings.length ? `\nwarning: ${r.warnings.join("; ")}` : "");
    $("grid-canvas").dataset.expanded = r.expansions;
    $("grid-canvas").dataset.steps = r.steps;
  } catch (e) {
    stats.className = "status error";
    stats.textContent = e.message;
  }
}

function drawGrid(r) {
  const n = r.size;
  const cv = $("grid-canvas");
  const cell = Math.max(1, Math.floor(720 / n));
  cv.width = cv.height = cell * n;
  const ctx = cv.getContext("2d");
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, cv.width, cv.height);
  ctx.fillStyle = "#9ecae1";
  for (const [i, j] of r.expanded) ctx.fillRect(j * cell, i * cell, cell, cell);
  ctx.fillStyle = "#111";
  r.blocked.forEach((row, i) => {
    for (let j = 0; j < n; j++) if (row.charCodeAt(j) === 49) ctx.fillRect(j * cell, i * cell, cell, cell);
  });
  if (r.path.length) {
    ctx.strokeStyle = "#ff7f0e";
    ctx.lineWidth = Math.max(1.5, cell * 0.4);
    ctx.beginPath();
    r.path.forEach(([i, j], k) => (k ? ctx.lineTo : ctx.moveTo).call(ctx, (j + 0.5) * cell, (i + 0.5) * cell));
    ctx.stroke();
  }
  for (const [[i, j], c] of [[r.start, "#2a9d3a"], [r.goal, "#d62728"]]) {
    ctx.fillStyle = c;
    ctx.fillRect(j * cell - cell, i * cell - cell, 3 * cell, 3 * cell);
  }
}

// ---- the bench tab ----------------------------------------------------------------------------
async function loadBenchDirs() {
  const dirs = await api("/api/bench");
  const sel = $("bench-dir");
  sel.replaceChildren();
  for (const d of dirs) {
    const o = document.createElement("option");
    o.value = d.id;
    o.textContent = d.label;
    sel.appendChild(o);
  }
  $("bench-info").textContent = dirs.length ? "" : "no benchmark directories: start the server with --bench DIR";
  if (dirs.length) await benchDirChanged();
}

// A directory's whole listing, page by page (a large run file is never one reply).
async function benchListing(id) {
  let page = await api(`/api/bench/${id}`);
  const out = {...page, runs: [...page.runs]};
  while (page.next !== null && page.next !== undefined) {
    page = await api(`/api/bench/${id}?offset=${page.next}`);
    out.runs.push(...page.runs);
  }
  return out;
}

function clearBenchRun() {
  $("bench-svg").replaceChildren();
  delete $("bench-svg").dataset.run;
  $("bench-run-title").textContent = "";
}

async function benchDirChanged() {
  clearBenchRun();  // the run shown was another directory's
  state.bench = null;
  try {
    state.bench = await benchListing($("bench-dir").value);
  } catch (e) { $("bench-info").textContent = e.message; return; }
  const runs = state.bench.runs;
  const exps = [...new Set(runs.map((r) => `${r.scenario}#${r.goal_index}`))].sort();
  const sel = $("bench-exp");
  sel.replaceChildren();
  for (const x of exps) {
    const o = document.createElement("option");
    o.value = o.textContent = x;
    sel.appendChild(o);
  }
  const planners = [...new Set(runs.map(label))].sort();
  const box = $("bench-planners");
  box.replaceChildren();
  for (const p of planners) {
    const input = h("input", {type: "checkbox", checked: true, value: p});
    input.onchange = drawBench;
    box.appendChild(h("label", {}, input, ` ${p}`));
  }
  $("bench-info").textContent = `${runs.length} runs` + (state.bench.damaged_lines ? `; ${state.bench.damaged_lines} damaged lines skipped` : "");
  drawBench();
}

// A run's planner with its configuration, as the bench's reports name it.
function label(r) {
  const ks = Object.keys(r.params || {}).sort();
  return ks.length ? `${r.planner}[${ks.map((k) => `${k}=${r.params[k]}`).join(",")}]` : r.planner;
}

function median(a) {
  if (!a.length) return null;
  const s = [...a].sort((x, y) => x - y);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
}
function quantile(a, q) {
  const s = [...a].sort((x, y) => x - y);
  if (!s.length) return null;
  const i = q * (s.length - 1), lo = Math.floor(i), hi = Math.ceil(i);
  return s[lo] + (s[hi] - s[lo]) * (i - lo);
}

function drawBench() {
  if (!state.bench) return;
  const exp = $("bench-exp").value;
  const chosen = new Set([...$("bench-planners").querySelectorAll("input:checked")].map((i) => i.value));
  const runs = state.bench.runs.filter((r) => `${r.scenario}#${r.goal_index}` === exp && chosen.has(label(r)));
  const planners = [...new Set(runs.map(label))].sort();
  const by = Object.fromEntries(planners.map((p) => [p, runs.filter((r) => label(r) === p)]));
  const layout = (title, extra) => ({title: {text: title, font: {size: 13}}, margin: {l: 60, r: 10, t: 35, b: 90},
                                     showlegend: false, ...extra});
  const cfg = {displaylogo: false, responsive: true};
  Plotly.react("bench-success", [{type: "bar", x: planners.map(plotText), marker: {color: planners.map((_, i) => COLORS[i % 8])},
    y: planners.map((p) => 100 * by[p].filter((r) => r.success).length / by[p].length)}],
    layout("success [%]", {yaxis: {range: [0, 105]}}), cfg);
  const box = (div, title, field, log) => {
    const traces = planners.map((p, i) => {
      const ok = by[p].filter((r) => r.success && r[field] !== null);
      return {type: "box", name: plotText(p), y: ok.map((r) => r[field]), customdata: ok.map((r) => r.index),
              boxpoints: "all", jitter: 0.4, pointpos: 0, marker: {color: COLORS[i % 8], size: 5}};
    });
    Plotly.react(div, traces, layout(title, {yaxis: {type: log ? "log" : "linear"}}), cfg);
    const gd = $(div);
    gd.removeAllListeners && gd.removeAllListeners("plotly_click");
    gd.on("plotly_click", (ev) => { const pt = ev.points[0]; if (pt && pt.customdata !== undefined) showBenchRun(pt.customdata); });
  };
  box("bench-time", "time [s] (successful runs)", "time_s", true);
  box("bench-length", "path length", "path_length", false);
  box("bench-checks", "collision checks", "collision_checks", true);
  const head = $("bench-table").querySelector("thead");
  head.replaceChildren(h("tr", {}, ...["planner", "runs", "success", "median time [s]", "IQR time [s]", "median length",
                                      "median collision checks"].map((t) => h("th", {}, t))));
  const tb = $("bench-table").querySelector("tbody");
  tb.replaceChildren();
  for (const p of planners) {
    const rs = by[p], ok = rs.filter((r) => r.success);
    const t = ok.map((r) => r.time_s);
    tb.appendChild(h("tr", {}, ...[p, rs.length, `${ok.length}/${rs.length}`, fmt(median(t), 4),
      t.length ? fmt(quantile(t, 0.25), 4) + " - " + fmt(quantile(t, 0.75), 4) : "-",
      fmt(median(ok.map((r) => r.path_length)), 3),
      fmt(median(ok.map((r) => r.collision_checks).filter((v) => v !== null)), 0)].map((v) => h("td", {}, v))));
  }
}

async function showBenchRun(index) {
  try {
    const d = await api(`/api/bench/${$("bench-dir").value}/run/${index}`);
    const rec = d.record;
    $("bench-run-title").textContent = `${rec.scenario} goal ${rec.goal_index}: ${label(rec)}, seed ${rec.seed}: `
      + (rec.success ? `${rec.time_s.toFixed(4)} s, length ${rec.path_length.toFixed(3)}` : `failed: ${rec.reason}`);
    const svg = $("bench-svg");
    const g = worldGroup(svg, d.scene);
    drawProblem(g, d.scene, rec.goal_index);
    if (d.draw) {
      el("polyline", {points: pts(d.draw.trace), class: "path", stroke: COLORS[0]}, g);
      const F = d.draw.frames;
      for (const k of [0, 0.25, 0.5, 0.75, 1]) {
        const i = Math.round(k * (F.length - 1));
        drawBody(g, d.scene, F[i], "robot-anim", "#777");
        if (d.draw.fronts) drawFront(g, d.scene, d.draw.fronts[i], "robot-anim");
      }
    } else {
      $("bench-run-title").textContent += " (no path recorded)";
    }
    svg.dataset.run = index;
  } catch (e) { $("bench-info").textContent = e.message; }
}

// ---- tabs and start-up --------------------------------------------------------------------------
function showTab() {
  const tab = (location.hash || "#scenes").slice(1);
  document.querySelectorAll(".tab").forEach((s) => s.classList.toggle("active", s.id === `tab-${tab}`));
  document.querySelectorAll("nav a").forEach((a) => a.classList.toggle("active", a.dataset.tab === tab));
  if (tab === "bench" && !state.benchLoaded) { state.benchLoaded = true; loadBenchDirs().catch((e) => say(e.message)); }
  if (tab === "plan") redrawPlan();
}

async function start() {
  window.addEventListener("hashchange", showTab);
  $("parse-btn").onclick = parsePasted;
  $("parse-file").onchange = async (ev) => {
    const f = ev.target.files[0];
    if (!f) return;
    if (f.size > 1000000) { $("parse-error").textContent = `${f.name}: ${f.size} bytes, at most 1000000`; return; }
    $("parse-text").value = await f.text();
    parsePasted();
  };
  $("scene-plan-btn").onclick = () => { if (state.shown) { $("plan-scene").value = state.shown; location.hash = "#plan"; planSceneChanged(); } };
  $("plan-scene").onchange = planSceneChanged;
  $("plan-goal").onchange = redrawPlan;
  $("plan-planner").onchange = plannerChanged;
  $("plan-btn").onclick = runPlan;
  $("play-btn").onclick = () => play(!state.playing);
  $("scrub").oninput = (ev) => { play(false); setFrame(ev.target.value / 1000); };
  $("show-graph").onchange = redrawPlan;
  $("clear-btn").onclick = () => { state.results = []; renderResults(); redrawPlan(); };
  $("grid-btn").onclick = runGrid;
  $("bench-dir").onchange = benchDirChanged;
  $("bench-exp").onchange = drawBench;
  try {
    [state.planners] = await Promise.all([api("/api/planners"), loadScenarios()]);
    await planSceneChanged();
    showTab();
    if (state.scenarios.length) showScene(state.scenarios[0].name);
    document.body.dataset.ready = "1";
  } catch (e) { say(e.message); }
}
start();
