// Building the page from data. Text from the model or a user is only ever set as text (a text node,
// textContent, a property or an attribute), never parsed as HTML.

export const $ = (id) => document.getElementById(id);

/** A new `tag` element: `props` are set as properties (attributes when the element has no such
 *  property; `dataset` as data- attributes), `children` appended, strings as text nodes. */
export function el(tag, props = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(props)) {
    if (key === "dataset") Object.assign(node.dataset, value);
    else if (key in node) node[key] = value;
    else node.setAttribute(key, value);
  }
  node.append(...children);
  return node;
}

const INVISIBLE = /[\p{Cc}\p{Cf}\p{Cs}\p{Co}\p{Zl}\p{Zp}]/gu;
const ESCAPES = { "\t": "\\t", "\n": "\\n", "\r": "\\r" };
const MAX_DRAWN = 40;

/** `text` as the map draws it, where no bidi isolation holds: control, format (bidi, zero-width) and
 *  separator characters written as escapes, as the CLI writes them (bimnav.app.text.shown), and cut to
 *  40 characters, so that a label is what the file says, visibly, and stays in its room. */
export function drawnText(text) {
  const chars = [...text];
  const cut = chars.length > MAX_DRAWN ? chars.slice(0, MAX_DRAWN).join("") + "…" : text;
  return cut.replace(INVISIBLE, (c) => {
    if (ESCAPES[c]) return ESCAPES[c];
    const code = c.codePointAt(0), hex = code.toString(16);
    if (code < 0x100) return "\\x" + hex.padStart(2, "0");
    return code < 0x10000 ? "\\u" + hex.padStart(4, "0") : "\\U" + hex.padStart(8, "0");
  });
}

const HOLD_MS = { said: 3000, error: 10000 };  // long enough to read before the live state takes the line back
let heldUntil = 0;

/** One line in the header: what just happened, or what went wrong; it stays while a person reads it. */
export function say(text, error) {
  heldUntil = Date.now() + (error ? HOLD_MS.error : HOLD_MS.said);
  show(text, error);
}

/** The live state on the same line (20 times a second), once what was said has been read. */
export function sayLive(text) {
  if (Date.now() >= heldUntil) show(text, false);
}

function show(text, error) {
  $("status").textContent = text;
  $("status").style.color = error ? "#ffb3b3" : "";
}
