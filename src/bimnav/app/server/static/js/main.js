// The bimnav operator page: ES modules over the HTTP API and the live WebSocket; this one wires them up.

import { act, afterEachAction } from "./actions.js";
import { api, download, live } from "./api.js";
import { $, say, sayLive } from "./dom.js";
import { canvas, draw, roomAt, transform, worldAt } from "./drawing.js";
import { afterEachPick, colour, liveQuery, pick, refreshFleet, robotUrl } from "./fleet.js";
import {
  generate, linkText, localizationText, showBeacons, showRoom, showRoomList, showRoute, showSliders, showStoreys, surveyText,
} from "./panels.js";
import { started } from "./starting.js";
import { setUpStudy } from "./study.js";
import { refreshSurvey, setUpSurvey } from "./survey.js";
import { view } from "./view.js";
import { setUpView3d } from "./view3d.js";

// for a person at the browser's console, and for the browser tests
window.bimnav = { view, showRoom, transform, draw, colour };

async function refresh(force) {
  if (force || !view.map) {
    view.map = await api("GET", "/api/map");
    showStoreys();  // in the same step as the map it shows, so the picker never names another storey
  }
  await refreshRooms();
  view.path = (await api("GET", robotUrl("/api/path"))).points;
  view.elements = (await api("GET", "/api/elements")).elements;  // what the robot found the model lacks
  view.deviations = (await api("GET", "/api/deviations")).deviations.filter((d) => d.storey === view.map.storey);
  view.state = await api("GET", robotUrl("/api/state"));
  view.version = view.state.version;
  await refreshBeacons();
  if (view.selected) showRoom(view.selected);
  showRoute();
  draw();
  await refreshElsewhere();
}
afterEachAction(refresh);

// The rooms of the storey shown, with their outlines (what the map draws; a big model's other storeys' thousands
// are not fetched for it), and those of the other storeys without outlines (the destinations that change storeys),
// fetched again when the storey shown changes or the room chosen is on another storey (its panel shows them).
const elsewhere = { storey: null, rooms: [] };

async function refreshRooms() {
  const storey = view.map.storey;
  const here = (await api("GET", storey ? `/api/rooms?storey=${encodeURIComponent(storey)}` : "/api/rooms")).rooms;
  view.rooms = storey ? [...here, ...elsewhere.rooms.filter((r) => r.storey !== storey)] : here;
  showRoomList();
}

async function refreshElsewhere() {
  const storey = view.map.storey;
  const chosen = view.selected && !view.rooms.some((r) => r.id === view.selected && r.storey === storey);
  if (!storey || (elsewhere.storey === storey && !chosen)) return;
  elsewhere.storey = storey;
  elsewhere.rooms = (await api("GET", "/api/rooms?outlines=false")).rooms.filter((r) => r.storey !== storey);
  view.rooms = [...view.rooms.filter((r) => r.storey === storey), ...elsewhere.rooms];
  showRoomList();
  if (chosen) showRoom(view.selected);
}

// the downloads go through fetch, which carries the token (off loopback, viewing needs it too)
for (const [id, name] of [["findings-bcf", "bimnav-findings.bcf"], ["study-csv", "bimnav-study-log.csv"]]) {
  $(id).addEventListener("click", (event) => {
    event.preventDefault();
    download($(id).getAttribute("href"), name).catch((error) => say(error.message, true));
  });
}

async function refreshBeacons() {
  view.beacons = await api("GET", "/api/beacons");
  showBeacons();
}

function setMode(mode) {
  view.mode = mode;
  $("mode-semantic").classList.toggle("active", mode === "semantic");
  $("mode-basic").classList.toggle("active", mode === "basic");
  $("semantic-controls").hidden = mode !== "semantic";
  $("basic-controls").hidden = mode !== "basic";
  showRoute(); draw();
}

async function onLiveState(state) {
  view.state = state;
  const m = state.mission;
  const cut = m.interrupted ? ` · interrupted: the mission to ${m.interrupted.goal} stopped with the server` : "";
  sayLive(`${m.state}${m.room ? " · " + m.room : ""}${m.next_door ? " → " + m.next_door : ""}${m.reason ? " · " + m.reason : ""}${cut}`);
  $("localization").textContent = localizationText(state.localization);
  $("link-warning").textContent = linkText(state.link);
  $("link-warning").hidden = !state.link.silent;
  $("survey-status").textContent = surveyText(state.survey);
  document.body.dataset.missionState = m.state;
  $("continue").hidden = !m.awaiting_operator;
  if (view.map && m.storey && m.storey !== view.map.storey) {  // the robot changed storeys: show its new one
    await refresh(true);
  } else if (state.version !== view.version) await refresh(false);
  draw();
}

// Set robot pose (Nav2's "2D Pose Estimate"): press where the robot is, drag the way it faces
canvas.addEventListener("mousedown", (event) => {
  if (view.settingPose) view.poseStart = { world: worldAt(event), px: [event.clientX, event.clientY] };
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
  act(() => api("POST", robotUrl("/api/localization"), { x, y, yaw }), `robot pose set at x ${x.toFixed(2)}, y ${y.toFixed(2)}`);
});
canvas.addEventListener("click", (event) => {
  if (view.poseJustSet) { view.poseJustSet = false; return; }
  if (!view.map) return;
  const [x, y] = worldAt(event);
  if (view.mode === "basic") { view.basicGoal = [x, y]; say(`goal x ${x.toFixed(2)}, y ${y.toFixed(2)}`); draw(); return; }
  const room = roomAt([x, y]);
  if (room) showRoom(room.id);
});
$("set-pose").onclick = () => {
  view.settingPose = true; canvas.classList.add("setting-pose");
  say("press where the robot is, and drag the way it faces");
};
$("relocalize").onclick = () => act(() => api("POST", robotUrl("/api/localization"), { relocalize: true }),
                                    "relocalizing: the robot searches the storey (on a mission it turns on the spot until found)");

$("generate").onclick = generate;
$("move").onclick = () => act(() => api("POST", robotUrl("/api/mission/move"), {}), "moving");
$("stop").onclick = () => act(() => api("POST", robotUrl("/api/mission/stop")), "stopping");
$("continue").onclick = () => act(() => api("POST", robotUrl("/api/mission/continue")), "going on from the landing");
$("basic-plan").onclick = () => view.basicGoal
  ? act(() => api("POST", robotUrl("/api/mission/plan"), { mode: "basic", goal_xy: view.basicGoal }), "path ready")
  : say("click the map to set a goal", true);
$("basic-move").onclick = () => act(() => api("POST", robotUrl("/api/mission/move"), {}), "moving");
$("basic-stop").onclick = () => act(() => api("POST", robotUrl("/api/mission/stop")), "stopping");
$("mode-semantic").onclick = () => setMode("semantic");
$("mode-basic").onclick = () => setMode("basic");
$("warning-go").onclick = () => { $("warning").hidden = true; act(() => api("POST", robotUrl("/api/mission/move"), {}), "moving"); };
$("warning-cancel").onclick = () => { $("warning").hidden = true; say("not going"); };
$("destination").addEventListener("change", () => {
  view.via = [];  // a new destination starts a new route
  const room = view.rooms.find((r) => r.label === $("destination").value);
  if (room) showRoom(room.id);
});
$("storey").onchange = () => act(() => api("POST", "/api/storey", { storey: $("storey").value }), "storey changed");
window.addEventListener("resize", draw);

await started();  // the building read and the robot started (the page says so meanwhile)
await refreshFleet();  // before the first views: whose they are
await refresh(true);
const derived = view.rooms.filter((r) => r.derived).length;
$("building").textContent = view.map.building + (derived ? ` · ${derived} rooms derived from walls and doors` : "");
if (!view.rooms.some((r) => r.storey === view.map.storey)) {  // nothing to route through: A* to a point only
  const why = "no rooms on this storey (no IfcSpace, and none could be derived from its walls and doors): " +
    "the semantic mode cannot plan; click the map to drive in the basic mode";
  for (const id of ["destination", "generate", "move"]) $(id).disabled = true;
  $("destination").placeholder = "no rooms on this storey";
  $("mode-semantic").title = why;
  setMode("basic");
  say(why);
}
view.weights = (await api("GET", "/api/weights")).weights;
await setUpStudy();
setUpSurvey();
setUpView3d();
await refreshSurvey();
showSliders();
const socket = live(onLiveState, () => say("connection lost; retrying…", true), liveQuery);
afterEachPick(async () => {  // another robot picked: its live state, its path and trail
  view.trail = [];
  socket.restart();
  await refresh(false);
});
$("robot").onchange = () => pick($("robot").value);
setInterval(async () => { view.trail = (await api("GET", robotUrl("/api/trail"))).points; await refreshBeacons(); await refreshSurvey(); }, 1000);
setInterval(async () => { if (view.fleet.length > 1) { await refreshFleet(); draw(); } }, 500);
