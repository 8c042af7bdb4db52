// The 3-D view beside the map (the map stays the default): the tabs between them, and the 3-D view's own
// controls (storeys shown, hidden or exploded; the picked element's panel). three.js is loaded on the
// first switch to 3-D only, so that the map's page loads what it did.

import { api, bytes } from "./api.js";
import { $, el, say } from "./dom.js";
import { draw } from "./drawing.js";
import { view } from "./view.js";

const SCAN_EVERY_MS = 250;
let three = null;  // { scene, overlays, modules } once the view is made

/** The Map / 3-D tabs. */
export function setUpView3d() {
  $("view-map").onclick = () => show(false);
  $("view-3d").onclick = () => show(true).catch((error) => say(`3-D view: ${error.message}`, true));
  $("element-close").onclick = () => { $("element-panel").hidden = true; select(null); };
}

async function show(in3d) {
  $("view-map").classList.toggle("active", !in3d);
  $("view-3d").classList.toggle("active", in3d);
  $("view-map").setAttribute("aria-selected", String(!in3d));
  $("view-3d").setAttribute("aria-selected", String(in3d));
  $("map").hidden = in3d;
  $("view3d").hidden = !in3d;
  if (!in3d) draw();
  if (in3d && !three) await make();
  if (in3d && !three.looping) { three.scene.dirty = true; three.looping = true; loop(); }
}

async function make() {
  $("view3d-status").textContent = "loading the building…";
  const [scene3d, overlays3d] = await Promise.all([import("./scene3d.js"), import("./overlays3d.js")]);
  const scene = scene3d.createScene($("scene"));
  window.bimnav.view3d = scene;  // for a person at the browser's console, and for the browser tests
  const overlays = scene.marks = overlays3d.createOverlays(scene.overlays);
  three = { scene, overlays, scene3d, overlays3d, seen: {}, scanAt: 0, storey: null };
  try {
    await scene.load(await bytes("/api/building.glb"));
  } catch (error) {
    $("view3d-status").textContent = `the building cannot be shown in 3-D: ${error.message}`;
    throw error;
  }
  scene3d.onClick($("scene"), pick);
  $("explode").onchange = arrange;
  showStoreyList();
  const count = scene.elements.size;
  const storeys = scene.storeys.filter((s) => s.id).length;
  $("view3d-status").textContent = `${count} elements on ${storeys} ${storeys === 1 ? "storey" : "storeys"}`;
  $("view3d").dataset.loaded = "true";
}

/** A checkbox per storey: those above the robot's start hidden, so that its own is seen from above. */
function showStoreyList() {
  const { scene } = three;
  const robotAt = scene.storeys.findIndex((s) => s.id === view.map.storey);
  $("storeys3d").replaceChildren(...scene.storeys.map((storey, i) => {
    const box = el("input", { type: "checkbox", checked: robotAt < 0 || i <= robotAt || !storey.id,
                              dataset: { storey: storey.id || "" } });
    box.onchange = arrange;
    return el("label", { className: "storey3d" }, box, " ", storey.name);
  }));
  arrange();
  aimAtRobot();
}

function arrange() {
  const boxes = [...$("storeys3d").querySelectorAll("input")];
  three.scene3d.arrangeStoreys(three.scene, (storey) => boxes[three.scene.storeys.indexOf(storey)].checked,
                               $("explode").checked);
  three.scene.overlays.position.y = floorOf(view.map.storey);  // the overlays follow their storey's place
}

function aimAtRobot() {
  const { scene, scene3d } = three;
  const robot = view.state ? view.state.robot : { x: 0, y: 0 };
  scene3d.aim(scene, scene3d.toScene(robot.x, robot.y, floorOf(view.map.storey)));
}

/** The height the storey `id`'s floor is drawn at: its elevation, plus its share of an exploded view. */
function floorOf(id) {
  const storey = three.scene.storeys.find((s) => s.id === id);
  return (storey ? storey.elevation_m : 0) + three.scene3d.storeyOffset(three.scene, id);
}

function loop(now = performance.now()) {
  if ($("view3d").hidden) { three.looping = false; return; }
  sync();
  three.scene.frame(now);
  requestAnimationFrame(loop);
}

/** The overlays brought up to what the page knows (each only when its data changed). */
function sync() {
  const { scene, overlays, overlays3d, seen } = three;
  const changed = (key, value) => { if (seen[key] === value) return false; seen[key] = value; scene.dirty = true; return true; };
  if (changed("storey", view.map.storey)) {  // at first, and when the robot changes storeys: its own shown
    const box = [...$("storeys3d").querySelectorAll("input")].find((b) => b.dataset.storey === view.map.storey);
    if (box && !box.checked) box.checked = true;
    arrange();
  }
  // by value where a new answer often says the same (the live state 20 times a second, the beacons each second)
  const robot = view.state && view.state.robot;
  if (robot && changed("robot", `${robot.x} ${robot.y} ${robot.yaw}`)) overlays3d.placeRobot(overlays, robot);
  if (changed("path", view.path)) overlays3d.showPath(overlays, view.path);
  if (view.beacons && changed("beacons", JSON.stringify(view.beacons.assets))) overlays3d.showBeacons(overlays, view.beacons.assets);
  if (changed("elements", view.elements) | changed("deviations", view.deviations)) {
    overlays3d.showFindings(overlays, scene.elements, view.elements, view.deviations);
  }
  // the scan while the robot moves (and once where it stops): a standing robot's next sweep looks the same
  const now = performance.now();
  if (now - three.scanAt > SCAN_EVERY_MS && !three.scanning && three.scannedAt !== seen.robot) {
    const at = seen.robot;
    three.scanAt = now; three.scanning = true;
    api("GET", "/api/scan").then((scan) => {
      if (changed("scan", scan.time_s)) overlays3d.showScan(overlays, scan);
      if (scan.time_s !== null) three.scannedAt = at;
    }).catch(() => {}).finally(() => { three.scanning = false; });
  }
}

let outline = null;

function select(mesh) {
  const { scene } = three;
  if (outline) { scene.scene.remove(outline); outline.geometry.dispose(); outline = null; }
  if (mesh) {
    outline = new scene.THREE.BoxHelper(mesh, 0x1f6feb);
    scene.scene.add(outline);
  }
  scene.dirty = true;
}

/** A click or tap on the view: the element under it, its class, name, GlobalId and property sets. */
async function pick(px, py) {
  const mesh = three.scene3d.elementAt(three.scene, px, py);
  select(mesh);
  if (!mesh) { $("element-panel").hidden = true; return; }
  const id = mesh.userData.global_id;
  try {
    showElement(await api("GET", `/api/model/elements/${encodeURIComponent(id)}`));
  } catch (error) {
    say(`element ${id}: ${error.message}`, true);
  }
}

function showElement(element) {
  const facts = [["Class", element.ifc_class], ["Name", element.name || "–"], ["GlobalId", el("code", { id: "element-id" }, element.global_id)],
                 ["Storey", element.storey_name || "none"]];
  const sets = Object.entries(element.property_sets).map(([name, values]) => el("details", {},
    el("summary", {}, name),
    el("dl", {}, ...Object.entries(values).flatMap(([key, value]) => [el("dt", {}, key), el("dd", {}, value === null ? "–" : String(value))]))));
  $("element-details").replaceChildren(
    el("dl", {}, ...facts.flatMap(([term, value]) => [el("dt", {}, term), el("dd", {}, value)])),
    sets.length ? el("div", {}, ...sets) : el("p", { className: "muted" }, "no property sets"));
  $("element-panel").hidden = false;
}
