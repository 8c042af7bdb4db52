// While the server reads the building and starts the robot, the page says so (its API answers 503 meanwhile);
// `started()` resolves once it is ready. A start that failed is shown, and the page goes no further.

import { api } from "./api.js";
import { $ } from "./dom.js";

const EVERY_MS = 300;
let ready = null;

async function health() {
  try {
    return await api("GET", "/api/health");
  } catch (error) {
    return { phase: "unreachable", message: `${error.message}; retrying` };
  }
}

function show(state) {
  const banner = $("starting");
  banner.dataset.phase = state.phase;
  const text = state.message.charAt(0).toUpperCase() + state.message.slice(1);
  $("starting-text").textContent = state.phase === "failed" ? `bimnav could not start: ${state.message}` : `${text}…`;
}

/** Resolves once the server is ready; until then the banner says what it is doing. */
export function started() {
  ready ??= (async () => {
    for (;;) {
      const state = await health();
      if (state.ready) {
        $("starting").hidden = true;
        return;
      }
      show(state);
      if (state.phase === "failed") await new Promise(() => {});  // the server goes: nothing more to do here
      await new Promise((resolve) => setTimeout(resolve, EVERY_MS));
    }
  })();
  return ready;
}
