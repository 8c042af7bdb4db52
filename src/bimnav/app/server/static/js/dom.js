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
