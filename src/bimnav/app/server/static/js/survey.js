// The floor survey: start, follow (rooms done and left, each room's share seen, time left), Stop,
// Resume; the runs kept in the site state, and what changed between the last two, drawn on the map.

import { act } from "./actions.js";
import { api } from "./api.js";
import { $, el } from "./dom.js";
import { draw } from "./drawing.js";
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
    const body = { coverage, ...(stale ? { stale_hours: Number(stale) } : {}) };
    act(() => api("POST", "/api/survey", body), "survey started").then(refreshSurvey);
  };
  $("floor-survey-stop").onclick = () => act(() => api("POST", "/api/survey/stop"), "survey stopped: Resume goes on").then(refreshSurvey);
  $("floor-survey-resume").onclick = () => act(() => api("POST", "/api/survey/resume"), "survey resumed").then(refreshSurvey);
  $("changes-open").onclick = () => openChanges();
  $("changes-close").onclick = () => { view.changes = []; $("changes-panel").hidden = true; draw(); };
}

/** Reads the survey and its runs again, and shows them. */
export async function refreshSurvey() {
  const { survey, cut_short: cut } = await api("GET", "/api/survey");
  view.survey = survey;
  const running = survey && survey.state === "RUNNING";
  $("floor-survey-start").hidden = running;
  $("floor-survey-stop").hidden = !running;
  $("floor-survey-resume").hidden = !cut;
  $("floor-survey").dataset.state = survey ? survey.state : "NONE";
  $("floor-survey-progress").textContent = progressText(survey, cut);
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
