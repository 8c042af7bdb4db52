// The survey plans: each plan's name, its next run (or why it waits) and its last run with the outcome,
// read every few seconds; Run now starts one (the server refuses while the robot is busy).

import { act } from "./actions.js";
import { api } from "./api.js";
import { $, el } from "./dom.js";
import { started } from "./starting.js";

const EVERY_MS = 5000;

/** An ISO 8601 time of the API as a person reads it: "2025-03-30 18:00 (UTC+02:00)", on the plan's clock. */
const when = (iso) => `${iso.slice(0, 10)} ${iso.slice(11, 16)} (UTC${iso.slice(19) || "+00:00"})`;

/** When the plan runs next, in words: running, waiting for the robot, its next time, or by hand only. */
function nextText(plan) {
  if (plan.state === "running") return "running now";
  if (plan.state === "waiting") return `due ${when(plan.next_run)}: waits for the robot`;
  return plan.next_run ? `next ${when(plan.next_run)}` : "by hand only";
}

function lastText(plan) {
  const last = plan.last_run;
  return last ? `last run ${last.run}: ${last.outcome}, ${when(last.started)}` : "never run";
}

function planItem(plan) {
  const run = el("button", { className: "plan-run", dataset: { plan: plan.name } }, "Run now");
  run.onclick = () => act(() => api("POST", `/api/survey/plans/${encodeURIComponent(plan.name)}/run`),
                          `survey plan ${plan.name} started`).then(showPlans);
  const problem = plan.problem ? [el("span", { className: "plan-problem" }, `refused: ${plan.problem}`)] : [];
  return el("li", { dataset: { plan: plan.name, state: plan.state } },
    el("strong", { className: "plan-name" }, plan.name), " ", run,
    el("span", { className: "plan-next muted" }, nextText(plan)),
    el("span", { className: "plan-last muted" }, lastText(plan)), ...problem);
}

/** The plans list, as the server has it now. */
export async function showPlans() {
  const answer = await api("GET", "/api/survey/plans");
  const items = answer.plans.map(planItem);
  $("survey-plans").replaceChildren(...(items.length ? items : [el("li", { className: "muted" }, "no survey plans")]));
  $("survey-plans-reason").textContent = answer.reason || "";
}

started().then(() => {
  showPlans().catch(() => {});
  setInterval(() => showPlans().catch(() => {}), EVERY_MS);
});
