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

/** One line in the header: what just happened, or what went wrong. */
export function say(text, error) {
  $("status").textContent = text;
  $("status").style.color = error ? "#ffb3b3" : "";
}
