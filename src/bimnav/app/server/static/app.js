// The bimnav operator page: plain JavaScript over the HTTP API and the live WebSocket.
"use strict";

const token = new URLSearchParams(location.search).get("token") || "";
const $ = (id) => document.getElementById(id);
const canvas = $("map");
const ctx = canvas.getContext("2d");
const view = { map: null, rooms: [], path: [], trail: [], state: null, version: -1, mode: "semantic",
               selected: null, basicGoal: null, weights: {}, via: [], study: null, beacons: null };

async function api(method, url, body) {
  const response = await fetch(url, {
    method, headers: { "Content-Type": "application/json", "X-Bimnav-Token": token },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const data = await response.json().catch(() => ({}));
  if (!response.ok) throw new Error(typeof data.detail === "string" ? data.detail : JSON.stringify(data.detail));
  return data;
}

function say(text, error) {
  $("status").textContent = text;
  $("status").style.color = error ? "#ffb3b3" : "";
}

// -- drawing ---------------------------------------------------------------------------------
function transform() {
  const [x0, y0, x1, y1] = view.map.bounds;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const scale = Math.min(w / (x1 - x0), h / (y1 - y0));
  const ox = (w - scale * (x1 - x0)) / 2, oy = (h - scale * (y1 - y0)) / 2;
  return {
    scale,
    to: (x, y) => [ox + (x - x0) * scale, h - oy - (y - y0) * scale],
    from: (px, py) => [x0 + (px - ox) / scale, y0 + (h - oy - py) / scale],
  };
}

function polygon(t, rings, fill, stroke) {
  for (const ring of rings) {
    ctx.beginPath();
    ring.forEach(([x, y], i) => { const [px, py] = t.to(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.closePath();
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
  }
}

function draw() {
  if (!view.map) return;
  const ratio = window.devicePixelRatio || 1;
  canvas.width = canvas.clientWidth * ratio; canvas.height = canvas.clientHeight * ratio;
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, canvas.clientWidth, canvas.clientHeight);
  const t = transform();
  for (const room of view.rooms) {
    if (room.storey !== view.map.storey) continue;
    let fill = "rgba(70,120,200,0.06)";
    if (room.scan_age_s !== null) fill = `rgba(46,157,91,${Math.max(0.08, 0.45 * Math.exp(-room.scan_age_s / 1800))})`;
    if (room.hazard) fill = "rgba(201,56,56,0.35)";
    polygon(t, room.outline, fill, view.selected === room.id ? "#16324f" : "rgba(70,120,200,0.3)");
    const [px, py] = t.to(room.interior[0], room.interior[1]);
    ctx.fillStyle = room.hazard ? "#9e2a2a" : "#34495e";
    ctx.font = "11px system-ui"; ctx.textAlign = "center"; ctx.fillText(room.label, px, py);
  }
  for (const wall of view.map.walls) polygon(t, wall, "#2c3e50");
  for (const column of view.map.columns) polygon(t, column, "#2c3e50");
  for (const pane of view.map.glass) polygon(t, pane, "#3fa9f5", "#3fa9f5");
  for (const door of view.map.doors) {
    const [px, py] = t.to(door.centre[0], door.centre[1]);
    ctx.fillStyle = door.closed ? "#c93838" : "#f39c12"; ctx.fillRect(px - 3, py - 3, 6, 6);
  }
  if (view.beacons) for (const asset of view.beacons.assets) assetMark(t, asset);
  if (view.trail.length > 1) line(t, view.trail, "rgba(142,68,173,0.55)", 2);
  if (view.path.length > 1) line(t, view.path, "#f1c40f", 3);
  const route = view.state && view.state.route;
  if (route && view.mode === "semantic") {
    route.waypoints.forEach(([x, y], i) => {
      const kind = route.waypoint_kinds[i];
      if (kind !== "room" && kind !== "door") return;
      const [px, py] = t.to(x, y);
      ctx.beginPath(); ctx.arc(px, py, kind === "room" ? 6 : 4, 0, 2 * Math.PI);
      ctx.strokeStyle = "#d35400"; ctx.lineWidth = 2; ctx.stroke();
    });
  }
  if (view.basicGoal && view.mode === "basic") {
    const [px, py] = t.to(view.basicGoal[0], view.basicGoal[1]);
    ctx.strokeStyle = "#c0392b"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(px - 7, py - 7); ctx.lineTo(px + 7, py + 7); ctx.moveTo(px + 7, py - 7); ctx.lineTo(px - 7, py + 7); ctx.stroke();
  }
  if (view.state) {
    const s = Math.max(8, 0.5 * t.scale);
    const loc = view.state.localization;
    // the simulator's truth as a hollow outline, the robot's own estimate (what it steers on) filled
    if (loc.source !== "truth") robotMark(t, loc.truth, s, null, "rgba(44,62,80,0.7)");
    robotMark(t, view.state.robot, s, loc.lost ? "#7f8c8d" : "#e74c3c", null);
  }
}

function robotMark(t, { x, y, yaw }, s, fill, stroke) {
  const [px, py] = t.to(x, y);
  ctx.save(); ctx.translate(px, py); ctx.rotate(-yaw);
  ctx.beginPath(); ctx.moveTo(s, 0); ctx.lineTo(-s * 0.6, s * 0.55); ctx.lineTo(-s * 0.3, 0); ctx.lineTo(-s * 0.6, -s * 0.55); ctx.closePath();
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
  ctx.restore();
}

function assetMark(t, { id, x, y, std_x, std_y }) {
  // a located beacon: where it is, and its 1-σ uncertainty (drawn no smaller than 3 px)
  const [px, py] = t.to(x, y);
  ctx.beginPath();
  ctx.ellipse(px, py, Math.max(3, std_x * t.scale), Math.max(3, std_y * t.scale), 0, 0, 2 * Math.PI);
  ctx.strokeStyle = "#8e44ad"; ctx.lineWidth = 1.5; ctx.stroke(); ctx.lineWidth = 1;
  ctx.fillStyle = "#8e44ad"; ctx.font = "12px system-ui"; ctx.textAlign = "left";
  ctx.fillText("◆ " + id, px + 6, py - 6);
}

function showBeacons() {
  // one row per beacon, made once (so a refresh never swaps a button from under a click); its text updates
  const data = view.beacons;
  if (!data) return;
  const list = $("beacons");
  list.querySelectorAll("li[data-beacon]").forEach((row) => {  // another storey: other beacons
    if (!data.beacons.some((b) => b.id === row.dataset.beacon)) row.remove();
  });
  if (!data.beacons.length) { list.innerHTML = '<li class="muted">none heard yet</li>'; return; }
  list.querySelector(".muted")?.remove();
  for (const b of data.beacons) {
    let row = list.querySelector(`li[data-beacon="${b.id}"]`);
    if (!row) {
      row = document.createElement("li");
      row.dataset.beacon = b.id;
      row.innerHTML = '<span></span> <button class="locate">Locate</button>';
      row.querySelector("button").id = "locate-" + b.id;
      row.querySelector("button").onclick = () => {
        const room = view.rooms.find((r) => r.id === view.selected);
        act(() => api("POST", "/api/beacons/locate", { id: b.id, room: room ? room.id : null }),
            `locating ${b.id}` + (room ? ` in ${room.label}` : ""));
      };
      list.appendChild(row);
    }
    const found = b.asset ? ` · ◆ ${b.asset.x.toFixed(2)}, ${b.asset.y.toFixed(2)} ± ${Math.max(b.asset.std_x, b.asset.std_y).toFixed(2)} m` : "";
    row.querySelector("span").textContent = `${b.id} · ${b.last_range_m.toFixed(1)} m${found}`;
  }
}

function surveyText(survey) {
  if (!survey) return "";
  if (survey.phase === "done") return `${survey.beacon} located at ${survey.x.toFixed(2)}, ${survey.y.toFixed(2)} ` +
    `(± ${Math.max(survey.std_x, survey.std_y).toFixed(2)} m, ${survey.windows} window${survey.windows > 1 ? "s" : ""})`;
  if (survey.phase === "failed") return `${survey.beacon}: ${survey.reason}`;
  return `${survey.beacon}: ${survey.phase} (${survey.ranges} ranges)`;
}

async function refreshBeacons() {
  view.beacons = await api("GET", "/api/beacons");
  showBeacons();
}

function localizationText(loc) {
  if (loc.source === "truth") return "steering on the simulator's truth";
  const how = loc.lost ? "lost: relocalizing" : loc.dead_reckoning ? "dead reckoning (glass)" : "lidar";
  return `${loc.source} · ${how} · ${loc.error_m.toFixed(2)} m from the truth`;
}

function line(t, points, color, width) {
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [px, py] = t.to(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
  ctx.strokeStyle = color; ctx.lineWidth = width; ctx.stroke(); ctx.lineWidth = 1;
}

// -- panels ----------------------------------------------------------------------------------
function showRoom(id) {
  const room = view.rooms.find((r) => r.id === id);
  view.selected = room ? room.id : null;
  if (!room) { $("room-details").innerHTML = '<p class="muted">Choose a destination or click a room.</p>'; return; }
  const age = room.scan_age_s === null ? "never scanned" : `${Math.round(room.scan_age_s)} s ago`;
  $("room-details").innerHTML = `
    <dl><dt>Name</dt><dd>${room.label}</dd><dt>Number</dt><dd>${room.name || "–"}</dd>
    <dt>Id</dt><dd><code>${room.id}</code></dd><dt>Area</dt><dd>${room.area_m2} m²</dd>
    <dt>Materials</dt><dd>${room.materials.join(", ") || "–"}</dd><dt>Glass</dt><dd>${Math.round(room.glazed * 100)} % of its outline</dd>
    <dt>Scanned</dt><dd>${age}</dd><dt>Hazard</dt><dd>${room.hazard ? "construction zone" : "none"}</dd>
    <dt>Assets</dt><dd>${room.assets.join(", ") || "none"}</dd></dl>
    <button id="toggle-hazard">${room.hazard ? "Clear construction zone" : "Mark construction zone"}</button>
    <button id="add-via">Go via this room</button>
    <h2>Doors</h2>
    <ul class="doors">${view.map.doors.filter((d) => d.spaces.includes(room.id)).map((d) =>
      `<li>${d.name || d.id} <button class="door-toggle" data-door="${d.id}" data-closed="${d.closed}">${d.closed ? "Open" : "Close"}</button></li>`).join("")}</ul>`;
  document.querySelectorAll(".door-toggle").forEach((button) => {
    button.onclick = () => act(() => api("POST", "/api/doors", { door: button.dataset.door, closed: button.dataset.closed !== "true" }),
                               button.dataset.closed === "true" ? "door opened" : "door closed");
  });
  $("add-via").onclick = async () => {  // hybrid mode: an intermediate waypoint, the route re-plans through it
    if (!view.via.includes(room.id)) view.via.push(room.id);
    if ($("destination").value) await generate();
  };
  $("toggle-hazard").onclick = () => act(() => api("POST", "/api/hazards", { room: room.id, flagged: !room.hazard }),
                                          room.hazard ? "zone cleared" : "zone marked");
  draw();
}

function showRoute() {
  const route = view.state && view.state.route;
  $("route-rooms").innerHTML = route && view.mode === "semantic" ? route.rooms.map((r) => `<li>${r.label}</li>`).join("") : "";
  $("route-weight").textContent = route && view.mode === "semantic"
    ? `weight ${route.total_weight.toFixed(2)} · ${route.length_m} m` + (route.hazards_touched.length ? " · crosses a construction zone" : "")
    : "";
}

function sliders() {
  const box = $("sliders");
  box.innerHTML = "";
  for (const [term, value] of Object.entries(view.weights)) {
    const max = term === "hazard" ? 40 : 10;
    const div = document.createElement("div");
    div.className = "slider";
    div.innerHTML = `<label for="w-${term}"><span>${term.replace("_", " ")}</span><output id="o-${term}">${value}</output></label>
      <input type="range" id="w-${term}" name="${term}" min="0" max="${max}" step="0.1" value="${value}">`;
    box.appendChild(div);
    const input = div.querySelector("input");
    input.addEventListener("input", () => { $("o-" + term).textContent = input.value; });
    input.addEventListener("change", async () => {
      await act(() => api("POST", "/api/weights", { weights: { [term]: parseFloat(input.value) } }), `${term} = ${input.value}`);
      const goal = $("destination").value;
      if (view.mode === "semantic" && goal && view.state && view.state.route) await generate();
    });
  }
}

// -- actions ---------------------------------------------------------------------------------
async function act(call, done) {
  try { const result = await call(); if (done) say(done); await refresh(true); return result; }
  catch (error) { say(error.message, true); return null; }
}

async function generate() {
  const goal = $("destination").value.trim();
  if (!goal) { say("choose a destination first", true); return; }
  const room = view.rooms.find((r) => r.label === goal || r.name === goal || r.id === goal);
  if (room) showRoom(room.id);
  const state = await act(() => api("POST", "/api/mission/plan", { mode: "semantic", goal: room ? room.id : goal, via: view.via }),
                          view.via.length ? `path ready, via ${view.via.length} room(s)` : "path ready");
  if (state && state.route && state.route.hazards_touched.length) {
    warn(state.route.notes.join("; ") || "this route crosses a construction zone");
  }
}

function warn(text) {
  $("warning-text").textContent = "⚠ " + text + ". Go anyway?";
  $("warning").hidden = false;
}

async function refresh(force) {
  if (force || !view.map) view.map = await api("GET", "/api/map");
  const rooms = await api("GET", "/api/rooms");
  view.rooms = rooms.rooms;
  $("room-list").innerHTML = view.rooms.filter((r) => r.storey === view.map.storey).map((r) => `<option value="${r.label}">`).join("");
  view.path = (await api("GET", "/api/path")).points;
  view.state = await api("GET", "/api/state");
  view.version = view.state.version;
  await refreshBeacons();
  if (view.selected) showRoom(view.selected);
  showRoute();
  draw();
}

function setMode(mode) {
  view.mode = mode;
  $("mode-semantic").classList.toggle("active", mode === "semantic");
  $("mode-basic").classList.toggle("active", mode === "basic");
  $("semantic-controls").hidden = mode !== "semantic";
  $("basic-controls").hidden = mode !== "basic";
  showRoute(); draw();
}

// Set robot pose (Nav2's "2D Pose Estimate"): press where the robot is, drag the way it faces
function worldAt(event) {
  const rect = canvas.getBoundingClientRect();
  return transform().from(event.clientX - rect.left, event.clientY - rect.top);
}
canvas.addEventListener("mousedown", (event) => {
  if (view.settingPose) { view.poseStart = { world: worldAt(event), px: [event.clientX, event.clientY] }; }
});
canvas.addEventListener("mouseup", (event) => {
  const start = view.poseStart;
  if (!view.settingPose || !start) return;
  view.settingPose = false; view.poseStart = null; view.poseJustSet = true;
  canvas.classList.remove("setting-pose");
  const [x, y] = start.world;
  const dragged = Math.hypot(event.clientX - start.px[0], event.clientY - start.px[1]) > 8;
  const [tx, ty] = worldAt(event);
  const yaw = dragged ? Math.atan2(ty - y, tx - x) : null;
  act(() => api("POST", "/api/localization", { x, y, yaw }), `robot pose set at x ${x.toFixed(2)}, y ${y.toFixed(2)}`);
});
$("set-pose").onclick = () => {
  view.settingPose = true; canvas.classList.add("setting-pose");
  say("press where the robot is, and drag the way it faces");
};
$("relocalize").onclick = () => act(() => api("POST", "/api/localization", { relocalize: true }),
                                    "relocalizing: the robot searches the storey (on a mission it turns on the spot until found)");

canvas.addEventListener("click", (event) => {
  if (view.poseJustSet) { view.poseJustSet = false; return; }
  if (!view.map) return;
  const rect = canvas.getBoundingClientRect();
  const [x, y] = transform().from(event.clientX - rect.left, event.clientY - rect.top);
  if (view.mode === "basic") { view.basicGoal = [x, y]; say(`goal x ${x.toFixed(2)}, y ${y.toFixed(2)}`); draw(); return; }
  const room = view.rooms.find((r) => r.storey === view.map.storey && inside([x, y], r.outline[0]));
  if (room) showRoom(room.id);
});

function inside([x, y], ring) {
  let hit = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const [xi, yi] = ring[i], [xj, yj] = ring[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) hit = !hit;
  }
  return hit;
}

$("generate").onclick = generate;
$("move").onclick = () => act(() => api("POST", "/api/mission/move", {}), "moving");
$("stop").onclick = () => act(() => api("POST", "/api/mission/stop"), "stopping");
$("basic-plan").onclick = () => view.basicGoal
  ? act(() => api("POST", "/api/mission/plan", { mode: "basic", goal_xy: view.basicGoal }), "path ready")
  : say("click the map to set a goal", true);
$("basic-move").onclick = () => act(() => api("POST", "/api/mission/move", {}), "moving");
$("basic-stop").onclick = () => act(() => api("POST", "/api/mission/stop"), "stopping");
$("mode-semantic").onclick = () => setMode("semantic");
$("mode-basic").onclick = () => setMode("basic");
$("warning-go").onclick = () => { $("warning").hidden = true; act(() => api("POST", "/api/mission/move", {}), "moving"); };
$("warning-cancel").onclick = () => { $("warning").hidden = true; say("not going"); };
$("destination").addEventListener("change", () => {
  view.via = [];  // a new destination starts a new route
  const room = view.rooms.find((r) => r.label === $("destination").value);
  if (room) showRoom(room.id);
});
window.addEventListener("resize", draw);

// study mode: every click on a control or on the map is logged, by type, while a task runs
document.addEventListener("click", (event) => {
  if (!view.study) return;
  const target = event.target.closest("button, canvas, input[type=range]");
  if (!target || target.id.startsWith("study-")) return;
  api("POST", "/api/study/click", { name: target.id || target.tagName.toLowerCase() }).catch(() => {});
}, true);
$("study-start").onclick = async () => {
  const participant = $("participant").value.trim();
  if (!participant) { say("enter the participant's id", true); return; }
  const started = await act(() => api("POST", "/api/study/start", { participant, mode: view.mode }), `task started (${view.mode})`);
  if (started) { view.study = started; $("study-result").textContent = started.task; }
};
$("study-finish").onclick = async () => {
  const result = await act(() => api("POST", "/api/study/finish"), "task finished");
  if (result) {
    view.study = null;
    $("study-result").textContent = `${result.participant} (${result.mode}): ${result.completion_time_s} s, ` +
      `${result.explored_area_m2} m² explored, ${result.rooms_visited} rooms of the task, ${result.hazard_crossings} hazard crossings`;
  }
};

function live() {
  const socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  socket.onmessage = async (message) => {
    view.state = JSON.parse(message.data);
    const m = view.state.mission;
    say(`${m.state}${m.room ? " · " + m.room : ""}${m.next_door ? " → " + m.next_door : ""}${m.reason ? " · " + m.reason : ""}`);
    $("localization").textContent = localizationText(view.state.localization);
    $("survey-status").textContent = surveyText(view.state.survey);
    document.body.dataset.missionState = m.state;
    if (view.state.version !== view.version) await refresh(false);
    draw();
  };
  socket.onclose = () => { say("connection lost; retrying…", true); setTimeout(live, 1000); };
}

(async function main() {
  await refresh(true);
  $("building").textContent = view.map.building;
  const storeys = view.map.storeys;
  $("storey").innerHTML = storeys.map((s) => `<option value="${s.id}">${s.name}</option>`).join("");
  $("storey").value = view.map.storey;
  $("storey").hidden = storeys.length < 2;
  $("storey").onchange = () => act(() => api("POST", "/api/storey", { storey: $("storey").value }), "storey changed");
  view.weights = (await api("GET", "/api/weights")).weights;
  const study = await api("GET", "/api/study");
  if (study.task) { $("study-panel").hidden = false; $("study-task").textContent = study.task; }
  sliders();
  live();
  setInterval(async () => { view.trail = (await api("GET", "/api/trail")).points; await refreshBeacons(); }, 1000);
})();
