// An operator's action: call the API, say how it went, and show the site as it now is.

import { say } from "./dom.js";

let refresh = async () => {};

/** What `act` runs after every action that went through (main.js: read the map, rooms and state again). */
export function afterEachAction(fn) {
  refresh = fn;
}

/** The result of `call()`, after saying `done`; on a refusal, says the server's reason and gives null. */
export async function act(call, done) {
  try {
    const result = await call();
    if (done) say(done);
    await refresh(true);
    return result;
  } catch (error) {
    say(error.message, true);
    return null;
  }
}
