// The fleet: every robot of the server in its own colour, the robot picker (which robot the page's
// commands and live state are for) and the fleet panel (each robot's status, mission, battery if known,
// and a robot that has gone silent). With one robot the page is as it always was.

import { api } from "./api.js";
import { $, el } from "./dom.js";
import { view } from "./view.js";

const COLOURS = ["#e74c3c", "#2471a3", "#1e8449", "#8e44ad", "#d35400", "#117a65", "#b7950b", "#5d6d7e"];

/** The colour of robot `id` (by its place in the fleet). */
export function colour(id) {
  const i = view.fleet.findIndex((r) => r.id === id);
  return COLOURS[Math.max(0, i) % COLOURS.length];
}

/** Whether the server drives several robots. */
export function isFleet() {
  return view.fleet.length > 1;
}

/** The address of a per-robot operation (`/api/mission/move`, `/api/state`, …) for the robot picked. */
export function robotUrl(path) {
  if (!isFleet() || !view.robot) return path;
  return `/api/robots/${encodeURIComponent(view.robot)}/${path.replace(/^\/api\//, "")}`;
}

/** The live state's query: the robot picked. */
export function liveQuery() {
  return isFleet() && view.robot ? `?robot=${encodeURIComponent(view.robot)}` : "";
}

/** Reads the fleet again and shows it; the picker is made once the fleet is known to have several robots. */
export async function refreshFleet() {
  view.fleet = (await api("GET", "/api/robots")).robots;
  if (!isFleet()) return;
  if (!view.robot) view.robot = view.fleet[0].id;
  const picker = $("robot");
  if (picker.options.length !== view.fleet.length) {
    picker.replaceChildren(...view.fleet.map((r) => el("option", { value: r.id }, r.id)));
    picker.hidden = false;
    $("fleet-panel").hidden = false;
  }
  picker.value = view.robot;
  showFleet();
}

function showFleet() {
  const rows = view.fleet.map((r) => {
    const mission = r.mission ? ` → ${r.mission}` : "";
    const battery = r.battery !== undefined ? ` · battery ${Math.round(r.battery * 100)} %` : "";
    const silent = r.silent ? ` · silent${r.last_heard_s !== undefined ? ` for ${r.last_heard_s.toFixed(1)} s` : ""}` : "";
    const row = el("li", { dataset: { robot: r.id, status: r.status }, className: r.id === view.robot ? "picked" : "" },
      swatch(r.id),
      el("strong", {}, r.id), " ", el("span", { className: "fleet-status" }, r.status),
      el("span", { className: "muted" }, `${r.room ? " · " + r.room : ""}${mission}${battery}`),
      el("span", { className: "silent" }, silent),
      r.reason ? el("span", { className: "muted fleet-reason" }, r.reason) : "");
    row.onclick = () => pick(r.id);
    return row;
  });
  $("fleet").replaceChildren(...rows);
}

function swatch(id) {
  const mark = el("span", { className: "swatch" });
  mark.style.background = colour(id);
  return mark;
}

let onPick = () => {};

/** What main.js does when another robot is picked (follow its live state, read its path again). */
export function afterEachPick(fn) {
  onPick = fn;
}

/** Command robot `id` from now on. */
export function pick(id) {
  if (id === view.robot) return;
  view.robot = id;
  $("robot").value = id;
  showFleet();
  onPick();
}
