// Study mode: while a participant's task runs, every click on a control or on the map is logged by type.

import { act } from "./actions.js";
import { api } from "./api.js";
import { $, say } from "./dom.js";
import { view } from "./view.js";

/** Shows the study panel when the session has a task, and wires its buttons and the click log. */
export async function setUpStudy() {
  const study = await api("GET", "/api/study");
  if (study.task) { $("study-panel").hidden = false; $("study-task").textContent = study.task; }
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
}
