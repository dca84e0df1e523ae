#include "page.hpp"

namespace tasknet::runtime::monitor {

namespace {

// JSON inside <script>: "</" would end the element.
std::string script_json(const nlohmann::json& j) {
  std::string text = j.dump();
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

const char* kHead = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>TaskNet monitor</title>
<style>
body { font-family: system-ui, Helvetica, sans-serif; margin: 0; color: #222; background: #fafafa; }
header { background: #24364f; color: #fff; padding: 8px 16px; display: flex; gap: 24px; align-items: baseline; flex-wrap: wrap; }
header h1 { font-size: 18px; margin: 0; }
header .status { font-size: 14px; }
main { display: grid; grid-template-columns: minmax(0, 3fr) minmax(320px, 2fr); gap: 12px; padding: 12px; }
section { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 8px 12px; overflow: auto; }
section h2 { font-size: 14px; margin: 4px 0 8px; color: #24364f; }
#net { grid-row: span 4; max-height: calc(100vh - 90px); }
#net svg { width: 100%; height: auto; cursor: grab; }
#net.dragging svg { cursor: grabbing; }
#zoom { display: inline-flex; gap: 4px; margin-left: 8px; }
#zoom button { font-size: 12px; padding: 0 6px; }
table { border-collapse: collapse; font-size: 12px; width: 100%; }
th, td { text-align: left; padding: 2px 6px; border-bottom: 1px solid #eee; vertical-align: top; }
th { color: #555; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.fate-dropped, .fate-discarded, .fate-rejected { color: #b3261e; }
.fate-delayed { color: #a15c00; }
.fate-delivered { color: #1f7a3a; }
.outside { color: #b3261e; font-weight: 600; }
.inside { color: #1f7a3a; }
.legend span { margin-right: 12px; font-size: 12px; }
.dot { display: inline-block; width: 10px; height: 10px; border-radius: 5px; vertical-align: middle; margin-right: 4px; }
#net .node.marked ellipse { fill: #2b7bb9; stroke: #16466b; }
#net .node.running ellipse { fill: #e8a33d; stroke: #8a5a00; stroke-width: 3; }
#net .node.fired polygon { fill: #d33 !important; stroke: #d33; }
#controls { display: flex; gap: 6px; align-items: center; }
#controls input[type=range] { width: 320px; }
code { font-size: 11px; }
</style></head><body>
<header><h1 id="title">TaskNet monitor</h1><span class="status" id="status"></span>
<span class="status" id="episodes"></span><span class="status" id="latency"></span>
<span id="controls"></span></header>
<main>
<section id="net"><h2>Expanded net<span id="zoom"><button id="zoom-out" title="zoom out">−</button><button id="zoom-in" title="zoom in">+</button><button id="zoom-fit" title="fit the net to the panel">fit</button></span></h2><div class="legend">
<span><i class="dot" style="background:#2b7bb9"></i>marked place</span>
<span><i class="dot" style="background:#e8a33d"></i>running action</span>
<span><i class="dot" style="background:#d33"></i>transition just fired</span>
<span>complement places (NOT_x) are not drawn</span></div>
)HTML";

const char* kBody = R"HTML(</section>
<section><h2>Robots</h2><table id="robots"><thead><tr><th>robot</th><th>episode</th><th>t (s)</th>
<th>firings</th><th>running actions</th><th>marked places</th></tr></thead><tbody></tbody></table></section>
<section id="table-section"><h2>Predicted vs measured</h2><p id="table-note"></p>
<table id="table"><thead><tr><th>measure</th><th>predicted</th><th>measured</th><th>episodes</th>
<th>95 % interval</th><th>verdict</th></tr></thead><tbody></tbody></table></section>
<section><h2>Predicates: the world's and as each robot sees them</h2><table id="predicates"><thead></thead><tbody></tbody></table></section>
<section><h2>Last messages</h2><table id="messages"><thead><tr><th>episode</th><th>t (s)</th>
<th>message</th><th>from → to</th><th>fate</th><th>reason</th></tr></thead><tbody></tbody></table></section>
</main>
<script>
"use strict";
const config = JSON.parse(document.getElementById("config").textContent);
const latencies = [];
const lastWall = {};
function el(tag, text, cls) { const e = document.createElement(tag); if (text !== undefined) e.textContent = text; if (cls) e.className = cls; return e; }
function row(cells) { const tr = document.createElement("tr"); for (const c of cells) tr.appendChild(c instanceof Node ? c : el("td", String(c))); return tr; }
function fixed(x, d) { return (typeof x === "number") ? x.toFixed(d) : "–"; }
// The drawing's classes change only where the state did: a large net stays cheap to update.
const shownClasses = new Map();  // element id -> class names
function renderNet(state) {
  const wanted = new Map();
  const want = (id, cls) => { if (!wanted.has(id)) wanted.set(id, new Set()); wanted.get(id).add(cls); };
  for (const r of state.robots) {
    for (const p of r.marked) want("place:" + p, "marked");
    const places = (config.actions[r.robot] || {});
    for (const a of r.commanded) if (places[a]) want("place:" + places[a], "running");
    for (const t of r.fired) want("transition:" + t, "fired");
  }
  for (const [id, classes] of shownClasses) {
    const keep = wanted.get(id) || new Set();
    const n = document.getElementById(id);
    for (const c of classes) if (!keep.has(c) && n) n.classList.remove(c);
  }
  for (const [id, classes] of wanted) {
    const before = shownClasses.get(id) || new Set();
    const n = document.getElementById(id);
    for (const c of classes) if (!before.has(c) && n) n.classList.add(c);
  }
  shownClasses.clear();
  for (const [id, classes] of wanted) shownClasses.set(id, classes);
}
function renderRobots(state) {
  const body = document.querySelector("#robots tbody"); body.replaceChildren();
  for (const r of state.robots) {
    const tr = row([el("td", r.robot), el("td", String(r.episode), "num"), el("td", fixed(r.t, 2), "num"),
      el("td", String(r.firings), "num"), el("td", r.commanded.join(", ") || "–"),
      el("td", r.marked.join(" "), "marked")]);
    tr.className = "robot"; tr.dataset.robot = r.robot; tr.dataset.episode = r.episode;
    tr.dataset.tick = r.tick; tr.dataset.line = r.marking_line; tr.dataset.stopped = r.stopped;
    body.appendChild(tr);
  }
}
function renderPredicates(state) {
  const world = state.world.predicates || {};
  const names = new Set(Object.keys(world));
  for (const r of state.robots) for (const n of Object.keys(r.predicates)) names.add(n);
  const value = (map, n) => n in map ? (map[n] ? "true" : "false") : "–";
  const head = document.querySelector("#predicates thead");
  head.replaceChildren(row([el("th", "predicate")].concat([el("th", "world")], state.robots.map(r => el("th", r.robot)))));
  const body = document.querySelector("#predicates tbody"); body.replaceChildren();
  for (const n of Array.from(names).sort())
    body.appendChild(row([el("td", n)].concat([el("td", value(world, n))], state.robots.map(r => el("td", value(r.predicates, n))))));
}
function renderMessages(state) {
  const body = document.querySelector("#messages tbody"); body.replaceChildren();
  for (const m of state.messages.slice().reverse()) {
    const fate = m.fate === "delayed" ? "delayed " + fixed(m.deliver_time - m.send_time, 2) + " s" : m.fate;
    body.appendChild(row([el("td", String(m.episode), "num"), el("td", fixed(m.t, 2), "num"),
      el("td", m.message + " #" + m.number), el("td", m.sender + " → " + m.receiver),
      el("td", fate, "fate-" + m.fate), el("td", m.reason || "")]));
  }
}
function renderTable(state) {
  const section = document.getElementById("table-section");
  const rows = state.table || [];
  section.style.display = (rows.length || state.table_note) ? "" : "none";
  document.getElementById("table-note").textContent = state.table_note || "";
  const body = document.querySelector("#table tbody"); body.replaceChildren();
  for (const t of rows) {
    // The verdict is the monitor's own words (/state's "verdict"): inside, outside, agrees,
    // differs, or why there is none.
    const verdict = t.verdict || "no verdict";
    const good = verdict === "inside" || verdict.startsWith("agrees");
    const bad = verdict === "outside" || verdict.startsWith("differs");
    // A timing row: the measured column is the largest gap between the curves.
    const timing = t.kind === "timing";
    const tr = row([el("td", t.measure + (t.kind === "share of time" ? " (share of time)" : "")),
      el("td", timing ? "curve" : fixed(t.predicted, 4), "num"),
      el("td", fixed(t.proportion, 4), "num"), el("td", t.count + "/" + t.n, "num"),
      el("td", t.n && !timing ? "[" + fixed(t.interval[0], 4) + ", " + fixed(t.interval[1], 4) + "]" : "–"),
      el("td", verdict, good ? "inside" : (bad ? "outside" : ""))]);
    tr.dataset.kind = t.kind || "";
    body.appendChild(tr);
  }
}
function renderStatus(state) {
  const w = state.world;
  document.getElementById("episodes").textContent = "episode " + w.episode + " · " + w.finished + " finished" +
    Object.entries(w.ends).map(([k, v]) => " · " + k + " " + v).join("");
  const stopped = state.robots.every(r => r.stopped) && w.stopped;
  document.getElementById("status").textContent = (config.mode === "replay" ? "replay of " + config.run : "live") +
    (state.step !== undefined ? " · step " + state.step + "/" + (config.steps - 1) : "") + (stopped ? " · the team has stopped" : "");
  document.body.dataset.updates = String((Number(document.body.dataset.updates) || 0) + 1);
  if (state.step !== undefined) { document.body.dataset.step = state.step; document.body.dataset.stepEpisode = state.step_episode; document.body.dataset.stepTick = state.step_tick; }
}
// From a robot's writing of a plan state to its display here; the state the page was served
// with is not an update.
function renderLatency(state, pushed) {
  if (config.mode !== "live") return;
  const now = Date.now();
  for (const r of state.robots) {
    if (r.wall_ns && r.wall_ns !== lastWall[r.robot] && pushed && r.robot in lastWall) latencies.push(now - r.wall_ns / 1e6);
    lastWall[r.robot] = r.wall_ns;
  }
  if (!latencies.length) return;
  const sorted = latencies.slice().sort((a, b) => a - b);
  const span = document.getElementById("latency");
  span.dataset.count = sorted.length; span.dataset.median = sorted[Math.floor(sorted.length / 2)].toFixed(1);
  span.dataset.p95 = sorted[Math.floor(sorted.length * 0.95)].toFixed(1); span.dataset.max = sorted[sorted.length - 1].toFixed(1);
  span.textContent = "firing → display: median " + span.dataset.median + " ms, max " + span.dataset.max + " ms";
}
// A section is redrawn only when what it shows changed.
const lastShown = {};
function changed(key, value) { const text = JSON.stringify(value); if (lastShown[key] === text) return false; lastShown[key] = text; return true; }
function render(state, pushed) {
  renderNet(state);
  const robots = changed("robots", state.robots), world = changed("world", state.world.predicates);
  if (robots) renderRobots(state);
  if (robots || world) renderPredicates(state);
  if (changed("messages", state.messages_seen)) renderMessages(state);
  if (changed("table", [state.table, state.table_note])) renderTable(state);
  renderStatus(state); renderLatency(state, pushed);
}
// Zoom (buttons, Ctrl+wheel) and pan (drag, or the panel's scroll bars) of a net larger than
// its panel: the drawing is widened past the panel, which scrolls.
function netZoom() {
  const section = document.getElementById("net"), svg = section.querySelector("svg");
  if (!svg) return;
  let zoom = 1;
  const set = z => { zoom = Math.max(1, Math.min(20, z)); svg.style.width = (100 * zoom) + "%";
    section.dataset.zoom = String(zoom); };
  set(1);
  document.getElementById("zoom-in").onclick = () => set(zoom * 1.5);
  document.getElementById("zoom-out").onclick = () => set(zoom / 1.5);
  document.getElementById("zoom-fit").onclick = () => { set(1); section.scrollLeft = 0; section.scrollTop = 0; };
  section.addEventListener("wheel", e => { if (!e.ctrlKey) return; e.preventDefault();
    set(zoom * (e.deltaY < 0 ? 1.25 : 0.8)); }, { passive: false });
  let drag = null;
  svg.addEventListener("mousedown", e => { drag = { x: e.clientX, y: e.clientY, left: section.scrollLeft, top: section.scrollTop };
    section.classList.add("dragging"); e.preventDefault(); });
  window.addEventListener("mousemove", e => { if (!drag) return;
    section.scrollLeft = drag.left - (e.clientX - drag.x); section.scrollTop = drag.top - (e.clientY - drag.y); });
  window.addEventListener("mouseup", () => { drag = null; section.classList.remove("dragging"); });
}
function replayControls() {
  const c = document.getElementById("controls");
  const slider = el("input"); slider.type = "range"; slider.min = 0; slider.max = config.steps - 1; slider.id = "step";
  slider.value = initial.step || 0;
  const show = k => { k = Math.max(0, Math.min(config.steps - 1, k)); slider.value = k;
    fetch("/state?step=" + k).then(r => r.json()).then(render); };
  const button = (label, f) => { const b = el("button", label); b.onclick = f; c.appendChild(b); };
  button("|◀", () => show(0)); button("◀", () => show(Number(slider.value) - 1));
  c.appendChild(slider);
  button("▶", () => show(Number(slider.value) + 1)); button("▶|", () => show(config.steps - 1));
  slider.oninput = () => show(Number(slider.value));
}
const initial = JSON.parse(document.getElementById("initial").textContent);
document.getElementById("title").textContent = config.title;
render(initial);
netZoom();
if (config.mode === "replay") replayControls();
else { const source = new EventSource("/events"); source.onmessage = e => render(JSON.parse(e.data), true);
  // Refused (too many pages open) or lost: ask for the state every 2 s while /state answers.
  let polling = null;
  source.onerror = () => { if (polling) return;
    polling = setInterval(() => fetch("/state").then(r => r.json()).then(s => render(s, true))
      .catch(() => { document.getElementById("status").textContent = "live · connection to the monitor lost"; }), 2000); }; }
</script></body></html>
)HTML";

}  // namespace

std::string page_html(const nlohmann::json& config, const std::string& svg,
                      const nlohmann::json& state) {
  std::string page = kHead;
  page += svg;
  page +=
      "\n<script type=\"application/json\" id=\"config\">" + script_json(config) + "</script>\n";
  page += "<script type=\"application/json\" id=\"initial\">" + script_json(state) + "</script>\n";
  page += kBody;
  return page;
}

}  // namespace tasknet::runtime::monitor
