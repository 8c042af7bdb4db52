// The side panels and header lists: destinations, storeys, the chosen room, the route, weights, beacons.

import { act } from "./actions.js";
import { api } from "./api.js";
import { $, el, say } from "./dom.js";
import { draw } from "./drawing.js";
import { robotUrl } from "./fleet.js";
import { view } from "./view.js";

const roomLabel = (id) => (view.rooms.find((r) => r.id === id) || { label: id }).label;

/** The destination list: the rooms of the shown storey, then those of the others (named with their
 * storey: the route changes storeys), by label. */
export function showRoomList() {
  const storeys = Object.fromEntries(view.map.storeys.map((s) => [s.id, s.name]));
  const here = view.rooms.filter((r) => r.storey === view.map.storey);
  const elsewhere = view.rooms.filter((r) => r.storey !== view.map.storey && storeys[r.storey]);
  $("room-list").replaceChildren(...[...here, ...elsewhere].map((r) => {
    const derived = r.derived ? " (derived from walls)" : "";
    const where = r.storey === view.map.storey ? "" : ` (${storeys[r.storey]})`;
    return el("option", { value: r.label, label: `${r.label}${derived}${where}` });
  }));
}

/** The storey picker, shown when there is more than one storey with rooms. */
export function showStoreys() {
  const storeys = view.map.storeys;
  $("storey").replaceChildren(...storeys.map((s) => el("option", { value: s.id }, s.name)));
  $("storey").value = view.map.storey;
  $("storey").hidden = storeys.length < 2;
}

/** The room panel for the room `id` (none: a hint), with its doors and what can be done with it. */
export function showRoom(id) {
  const room = view.rooms.find((r) => r.id === id);
  view.selected = room ? room.id : null;
  if (!room) {
    $("room-details").replaceChildren(el("p", { className: "muted" }, "Choose a destination or click a room."));
    return;
  }
  const age = room.scan_age_s === null ? "never scanned" : `${Math.round(room.scan_age_s)} s ago`;
  const facts = [
    ["Name", room.label], ["Number", room.name || "–"], ["Id", el("code", {}, room.id)], ["Area", `${room.area_m2} m²`],
    ["Materials", room.materials.join(", ") || "–"], ["Glass", `${Math.round(room.glazed * 100)} % of its outline`],
    ["Source", room.derived ? "derived from walls and doors (no IfcSpace)" : "IfcSpace"], ["Scanned", age], ["Hazard", room.hazard ? "construction zone" : "none"], ["Assets", room.assets.join(", ") || "none"],
  ];
  const hazard = el("button", { id: "toggle-hazard" }, room.hazard ? "Clear construction zone" : "Mark construction zone");
  hazard.onclick = () => act(() => api("POST", "/api/hazards", { room: room.id, flagged: !room.hazard }),
                             room.hazard ? "zone cleared" : "zone marked");
  const via = el("button", { id: "add-via" }, "Go via this room");
  via.onclick = async () => {  // hybrid mode: an intermediate waypoint, the route re-plans through it
    if (!view.via.includes(room.id)) view.via.push(room.id);
    if ($("destination").value) await generate();
  };
  const doors = view.map.doors.filter((d) => d.spaces.includes(room.id)).map((d) => el("li", {}, doorText(d, room), " ", doorToggle(d)));
  $("room-details").replaceChildren(
    el("dl", {}, ...facts.flatMap(([term, value]) => [el("dt", {}, term), el("dd", {}, value)])),
    hazard, " ", via, el("h2", {}, "Doors"), el("ul", { className: "doors" }, ...doors));
  draw();
}

function doorText(door, room) {
  // a door by its name and where it leads: models often give every door of a kind the same name
  const others = door.spaces.filter((s) => s !== room.id).map(roomLabel);
  return (door.name || door.id) + (others.length ? " → " + others.join(", ") : "");
}

function doorToggle(door) {
  const button = el("button", { className: "door-toggle", dataset: { door: door.id, closed: String(door.closed) } },
                    door.closed ? "Open" : "Close");
  button.onclick = () => act(() => api("POST", "/api/doors", { door: door.id, closed: !door.closed }),
                             door.closed ? "door opened" : "door closed");
  return button;
}

/** The route panel: the rooms of the planned route, in order, and its weight. */
export function showRoute() {
  const route = view.state && view.state.route;
  const shown = route && view.mode === "semantic";
  $("route-rooms").replaceChildren(...(shown ? route.rooms.map((r) => el("li", {}, r.label)) : []));
  $("route-weight").textContent = shown
    ? `weight ${route.total_weight.toFixed(2)} · ${route.length_m} m` + (route.hazards_touched.length ? " · crosses a construction zone" : "")
    : "";
}

/** One slider per planner weight; letting go of one re-plans the shown route. */
export function showSliders() {
  const sliders = Object.entries(view.weights).map(([term, value]) => {
    const output = el("output", { id: "o-" + term }, String(value));
    const input = el("input", { type: "range", id: "w-" + term, name: term, min: "0", max: term === "hazard" ? "40" : "10",
                                step: "0.1", value: String(value) });
    input.addEventListener("input", () => { output.textContent = input.value; });
    input.addEventListener("change", async () => {
      await act(() => api("POST", "/api/weights", { weights: { [term]: parseFloat(input.value) } }), `${term} = ${input.value}`);
      if (view.mode === "semantic" && $("destination").value && view.state && view.state.route) await generate();
    });
    return el("div", { className: "slider" }, el("label", { htmlFor: "w-" + term }, el("span", {}, term.replace("_", " ")), output), input);
  });
  $("sliders").replaceChildren(...sliders);
}

/** Plans a route to the destination typed or picked (through the rooms added with "Go via this room"). */
export async function generate() {
  const goal = $("destination").value.trim();
  if (!goal) { say("choose a destination first", true); return; }
  const room = view.rooms.find((r) => r.label === goal || r.name === goal || r.id === goal);
  if (room) showRoom(room.id);
  const state = await act(() => api("POST", robotUrl("/api/mission/plan"), { mode: "semantic", goal: room ? room.id : goal, via: view.via }),
                          view.via.length ? `path ready, via ${view.via.length} room(s)` : "path ready");
  if (state && state.route && state.route.hazards_touched.length) {
    warn(state.route.notes.join("; ") || "this route crosses a construction zone");
  }
}

function warn(text) {
  $("warning-text").textContent = "⚠ " + text + ". Go anyway?";
  $("warning").hidden = false;
}

/** The beacons heard: one row each, made once (a refresh never swaps a button from under a click). */
export function showBeacons() {
  const data = view.beacons;
  if (!data) return;
  const list = $("beacons");
  const rows = new Map([...list.querySelectorAll("li[data-beacon]")].map((row) => [row.dataset.beacon, row]));
  for (const [id, row] of rows) {  // another storey: other beacons
    if (!data.beacons.some((b) => b.id === id)) { row.remove(); rows.delete(id); }
  }
  if (!data.beacons.length) { list.replaceChildren(el("li", { className: "muted" }, "none heard yet")); return; }
  list.querySelector(".muted")?.remove();
  for (const b of data.beacons) {
    let row = rows.get(b.id);
    if (!row) {
      const locate = el("button", { className: "locate", id: "locate-" + b.id }, "Locate");
      locate.onclick = () => {
        const room = view.rooms.find((r) => r.id === view.selected);
        act(() => api("POST", "/api/beacons/locate", { id: b.id, room: room ? room.id : null }),
            `locating ${b.id}` + (room ? ` in ${room.label}` : ""));
      };
      row = el("li", { dataset: { beacon: b.id } }, el("span"), " ", locate);
      list.appendChild(row);
    }
    const found = b.asset ? ` · ◆ ${b.asset.x.toFixed(2)}, ${b.asset.y.toFixed(2)} ± ${Math.max(b.asset.std_x, b.asset.std_y).toFixed(2)} m` : "";
    row.querySelector("span").textContent = `${b.id} · ${b.last_range_m.toFixed(1)} m${found}`;
  }
}

/** What the beacon survey going on is doing, in a line. */
export function surveyText(survey) {
  if (!survey) return "";
  if (survey.phase === "done") return `${survey.beacon} located at ${survey.x.toFixed(2)}, ${survey.y.toFixed(2)} ` +
    `(± ${Math.max(survey.std_x, survey.std_y).toFixed(2)} m, ${survey.windows} window${survey.windows > 1 ? "s" : ""})`;
  if (survey.phase === "failed") return `${survey.beacon}: ${survey.reason}`;
  return `${survey.beacon}: ${survey.phase} (${survey.ranges} ranges)`;
}

/** Whether the robot on the network still speaks, in a line ("" while it does). */
export function linkText(link) {
  return link.silent ? `⚠ ${link.reason}: the mission is paused; Move resumes it once the robot speaks again` : "";
}

/** What the robot steers on, in a line. */
export function localizationText(loc) {
  if (loc.source === "truth") return "steering on the simulator's truth";
  const how = loc.lost ? "lost: relocalizing" : loc.dead_reckoning ? "dead reckoning (glass)" : "lidar";
  if (loc.error_m === undefined) return `${loc.source} · ${how}`;  // a real robot: no truth to compare with
  return `${loc.source} · ${how} · ${loc.error_m.toFixed(2)} m from the truth`;
}
