// The HTTP API and the live WebSocket. Requests carry the session token the page was opened with, in a
// header: it is taken from the address once, kept for this tab only, and taken out of the address bar
// (and so of the history) at once.

const token = (() => {
  const url = new URL(location.href);
  const given = url.searchParams.get("token");
  if (given !== null) {
    sessionStorage.setItem("bimnav-token", given);
    url.searchParams.delete("token");
    history.replaceState(history.state, "", url.pathname + url.search + url.hash);
  }
  return sessionStorage.getItem("bimnav-token") || "";
})();

/** The JSON answer of `method url` (with `body` as JSON); a refusal throws the server's reason. */
export async function api(method, url, body) {
  const response = await fetch(url, {
    method, headers: { "Content-Type": "application/json", "X-Bimnav-Token": token },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const data = await response.json().catch(() => ({}));
  if (!response.ok) throw new Error(typeof data.detail === "string" ? data.detail : JSON.stringify(data.detail));
  return data;
}

/** The response of a GET of `url` (a file); a refusal throws the server's reason. */
async function fetched(url) {
  const response = await fetch(url, { headers: { "X-Bimnav-Token": token } });
  if (!response.ok) {
    const data = await response.json().catch(() => ({}));
    throw new Error(typeof data.detail === "string" ? data.detail : `${url}: ${response.status}`);
  }
  return response;
}

/** The bytes `url` answers (the building's glTF binary), as an ArrayBuffer. */
export async function bytes(url) {
  return (await fetched(url)).arrayBuffer();
}

/** Calls `onState` with each live state (20 Hz) of the robot `query()` names (the first by default); when
 *  the connection drops, `onLost`, and reconnects. `restart()` on what it returns follows `query()` anew. */
export function live(onState, onLost, query = () => "") {
  // a browser cannot set a WebSocket's headers: the token goes as a subprotocol the server does not echo
  const protocols = token ? ["bimnav", `bimnav.token.${token}`] : ["bimnav"];
  let socket, restarting = false;
  const open = () => {
    socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws${query()}`, protocols);
    socket.onmessage = (message) => onState(JSON.parse(message.data));
    socket.onclose = () => {
      const again = restarting;
      restarting = false;
      if (!again) onLost();
      setTimeout(open, again ? 0 : 1000);
    };
  };
  open();
  return { restart() { restarting = true; socket.close(); } };
}

/** Saves what `url` answers as a file named `name` (a link cannot carry the token's header). */
export async function download(url, name) {
  const blob = await (await fetched(url)).blob();
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = name;
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 60000);
}
