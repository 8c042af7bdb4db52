// The floor survey: start, follow (rooms done and left, each room's share seen, time left), Stop,
// Resume; the runs kept in the site state, and what changed between the last two, drawn on the map.
// With a fleet the survey goes to the robot chosen, to "any" (the free robot whose tour is cheapest) or
// to "all" (split across the free robots); the panel follows the picked robot's survey, and a split
// survey's parts, one line per robot.

import { act } from "./actions.js";
import { api } from "./api.js";
import { $, el } from "./dom.js";
import { draw } from "./drawing.js";
import { colour, isFleet, pick, robotUrl } from "./fleet.js";
import { view } from "./view.js";

const KINDS = {
  wall_not_built: "wall not built", extra_partition: "partition not in the model", door_closed: "door found closed",
  door_blocked: "door found blocked", new_element: "element not in the model", asset_moved: "asset moved",
  room_not_seen: "room not seen",
};

const minutes = (s) => (s < 90 ? `${Math.round(s)} s` : `${Math.round(s / 60)} min`);
const roomLabel = (id) => (view.rooms.find((r) => r.id === id) || { label: id }).label;

/** Wires the survey panel's buttons. */
export function setUpSurvey() {
  $("floor-survey-start").onclick = () => {
    const coverage = Number($("floor-survey-coverage").value) / 100;
    const stale = $("floor-survey-stale").value;
    const robot = isFleet() ? $("floor-survey-robot").value : null;
    const body = { coverage, ...(stale ? { stale_hours: Number(stale) } : {}), ...(robot ? { robot } : {}) };
    act(() => api("POST", "/api/survey", body), "survey started").then(async (given) => {
      if (given && !given.robots.includes(view.robot)) pick(given.robots[0]);  // follow a robot that took it
      await refreshSurvey();
    });
  };
  $("floor-survey-stop").onclick = () => act(stopSurvey, "survey stopped: Resume goes on").then(refreshSurvey);
  $("floor-survey-resume").onclick = () => act(() => api("POST", "/api/survey/resume"), "survey resumed").then(refreshSurvey);
  $("changes-open").onclick = () => openChanges();
  $("changes-close").onclick = () => { view.changes = []; $("changes-panel").hidden = true; draw(); };
}

/** Stop the picked robot's survey; with a survey split across robots that the picked robot drives a
 * part of, every part. */
function stopSurvey() {
  if (!isFleet()) return api("POST", "/api/survey/stop");
  const split = view.splitSurvey;
  const robots = split && split.state === "RUNNING" && split.robots.includes(view.robot) ? split.robots : [view.robot];
  return Promise.all(robots.map((r) => api("POST", `/api/robots/${encodeURIComponent(r)}/mission/stop`)));
}

let chosenFor = null;  // the picked robot the survey's robot choice last followed

/** The fleet's robots, "any" and "all" to choose from; the choice follows the robot picked on the page
 * unless "any" or "all" is chosen. */
function showSurveyors() {
  const choice = $("floor-survey-robot");
  const ids = view.fleet.map((r) => r.id);
  if (choice.options.length !== ids.length + 2) {
    choice.replaceChildren(...ids.map((id) => el("option", { value: id }, id)),
      el("option", { value: "any" }, "any (the cheapest)"), el("option", { value: "all" }, "all (split)"));
    $("floor-survey-who").hidden = false;
  }
  if ((chosenFor !== view.robot && ids.includes(choice.value)) || !choice.value) choice.value = view.robot;
  chosenFor = view.robot;
}

/** Reads the survey (the picked robot's, and the one split across robots) and its runs again, and shows them. */
export async function refreshSurvey() {
  const fleet = isFleet();
  if (fleet) showSurveyors();
  const { survey, cut_short: cut, fleet: split, robot } = await api("GET", robotUrl("/api/survey"));
  view.survey = survey;
  view.splitSurvey = split;
  const running = (survey && survey.state === "RUNNING") || (split && split.state === "RUNNING" && split.robots.includes(robot));
  $("floor-survey-start").hidden = running;
  $("floor-survey-stop").hidden = !running;
  $("floor-survey-resume").hidden = !cut;
  $("floor-survey").dataset.state = survey ? survey.state : "NONE";
  $("floor-survey").dataset.robot = robot;
  $("floor-survey-progress").textContent = (fleet ? `${robot}: ` : "") + progressText(survey, cut);
  $("floor-survey-parts").replaceChildren(...(split ? split.parts : []).map(partRow));
  $("floor-survey-rooms").replaceChildren(...(survey ? survey.rooms : []).map(roomRow));
  const { runs } = await api("GET", "/api/survey/runs");
  $("floor-survey-runs").replaceChildren(...runs.map((r) => el("li", { dataset: { run: r.run } },
    `${new Date(r.started_s * 1000).toLocaleString()}: ${r.outcome ?? "–"}, ${r.reached}/${r.rooms} rooms, ${r.distance_m ?? "–"} m`)));
  $("changes-open").disabled = runs.length < 2;
}

function progressText(survey, cut) {
  if (cut) return `a survey was cut short: ${cut.done} of ${cut.rooms} rooms seen; Resume goes on from the dock ${cut.dock}`;
  if (!survey) return "no survey yet";
  if (survey.state === "ENDED") {
    const r = survey.result;
    return `${r.outcome}${r.reason ? ": " + r.reason : ""} · run ${r.run ?? "(not kept)"} · ${r.distance_m} m`;
  }
  const left = survey.time_left_s === null ? "" : ` · about ${minutes(survey.time_left_s)} left`;
  const where = survey.room ? ` (${survey.room})` : " (the dock)";
  return `${survey.state} · stop ${survey.stop}/${survey.stops}${where} · ${survey.rooms_done} rooms done, ` +
    `${survey.rooms_left} left${left}`;
}

/** One robot's part of a split survey: its stop, its rooms done (the fleet's), or how it ended. */
function partRow({ robot, survey }) {
  const mark = el("span", { className: "swatch" });
  mark.style.background = colour(robot);
  const how = !survey ? "not started" : survey.state === "ENDED"
    ? `${survey.result.outcome} · ${survey.result.distance_m} m`
    : `${survey.state} · stop ${survey.stop}/${survey.stops}${survey.room ? ` (${survey.room})` : ""} · ${survey.rooms_done} rooms done`;
  return el("li", { dataset: { robot, state: survey ? survey.state : "NONE" } }, mark, el("strong", {}, robot), ` ${how}`);
}

function roomRow(room) {
  const bar = el("span", { className: "share" }, el("span", {}));
  bar.firstChild.style.width = `${Math.round(room.coverage * 100)}%`;
  return el("li", { dataset: { room: room.id, done: room.done } }, `${room.label}: ${Math.round(room.coverage * 100)} %`,
    room.reason ? el("span", { className: "muted" }, ` — ${room.reason}`) : "", bar);
}

/** The change view: what changed between the last two runs, listed and drawn on the map. */
async function openChanges() {
  const found = await act(() => api("GET", "/api/survey/changes"));
  if (!found) return;
  view.changes = found.changes;
  $("changes-runs").textContent = `run ${found.since} → run ${found.until}: ${found.changes.length} change(s)`;
  $("changes-list").replaceChildren(...found.changes.map((c) => el("li", { className: `change-${c.status}`, dataset: { kind: c.kind, status: c.status } },
    `${c.status}: ${KINDS[c.kind] || c.kind}`, c.room ? ` — ${roomLabel(c.room)}` : "", c.asset ? ` — ${c.asset}` : "")));
  $("changes-panel").hidden = false;
  draw();
}
