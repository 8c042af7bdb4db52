// The HTTP API and the live WebSocket. Control requests carry the session token the page was opened with.

const token = new URLSearchParams(location.search).get("token") || "";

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

/** Calls `onState` with each live state (20 Hz); when the connection drops, `onLost`, and reconnects. */
export function live(onState, onLost) {
  const socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  socket.onmessage = (message) => onState(JSON.parse(message.data));
  socket.onclose = () => { onLost(); setTimeout(() => live(onState, onLost), 1000); };
}
