// The map: rooms, walls, glass, doors, beacons, the path and the robot, drawn on the canvas.

import { $, drawnText } from "./dom.js";
import { colour, isFleet } from "./fleet.js";
import { view } from "./view.js";

export const canvas = $("map");
const ctx = canvas.getContext("2d");

/** World metres ↔ canvas pixels for the storey's bounds, the whole storey in view. */
export function transform() {
  const [x0, y0, x1, y1] = view.map.bounds;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const scale = Math.min(w / (x1 - x0), h / (y1 - y0));
  const ox = (w - scale * (x1 - x0)) / 2, oy = (h - scale * (y1 - y0)) / 2;
  return {
    scale,
    to: (x, y) => [ox + (x - x0) * scale, h - oy - (y - y0) * scale],
    from: (px, py) => [x0 + (px - ox) / scale, y0 + (h - oy - py) / scale],
  };
}

/** The world point under a mouse event. */
export function worldAt(event) {
  const rect = canvas.getBoundingClientRect();
  return transform().from(event.clientX - rect.left, event.clientY - rect.top);
}

/** The room of the shown storey whose outline holds the world point `xy`, if any. */
export function roomAt(xy) {
  return view.rooms.find((r) => r.storey === view.map.storey && inside(xy, r.outline[0]));
}

function inside([x, y], ring) {
  let hit = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const [xi, yi] = ring[i], [xj, yj] = ring[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) hit = !hit;
  }
  return hit;
}

function polygon(t, rings, fill, stroke) {
  for (const ring of rings) {
    ctx.beginPath();
    ring.forEach(([x, y], i) => { const [px, py] = t.to(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.closePath();
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
  }
}

function line(t, points, color, width) {
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [px, py] = t.to(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
  ctx.strokeStyle = color; ctx.lineWidth = width; ctx.stroke(); ctx.lineWidth = 1;
}

export function draw() {
  if (!view.map || canvas.hidden) return;  // behind the 3-D view: drawn when the map is shown again
  const ratio = window.devicePixelRatio || 1;
  canvas.width = canvas.clientWidth * ratio; canvas.height = canvas.clientHeight * ratio;
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, canvas.clientWidth, canvas.clientHeight);
  const t = transform();
  for (const room of view.rooms) {
    if (room.storey !== view.map.storey) continue;
    let fill = "rgba(70,120,200,0.06)";
    if (room.scan_age_s !== null) fill = `rgba(46,157,91,${Math.max(0.08, 0.45 * Math.exp(-room.scan_age_s / 1800))})`;
    if (room.hazard) fill = "rgba(201,56,56,0.35)";
    polygon(t, room.outline, fill, view.selected === room.id ? "#16324f" : "rgba(70,120,200,0.3)");
    const [px, py] = t.to(room.interior[0], room.interior[1]);
    ctx.fillStyle = room.hazard ? "#9e2a2a" : "#34495e";
    ctx.font = "11px system-ui"; ctx.textAlign = "center"; ctx.fillText(drawnText(room.label), px, py);
  }
  for (const wall of view.map.walls) polygon(t, wall, "#2c3e50");
  for (const column of view.map.columns) polygon(t, column, "#2c3e50");
  for (const pane of view.map.glass) polygon(t, pane, "#3fa9f5", "#3fa9f5");
  for (const door of view.map.doors) {
    const [px, py] = t.to(door.centre[0], door.centre[1]);
    ctx.fillStyle = door.closed ? "#c93838" : "#f39c12"; ctx.fillRect(px - 3, py - 3, 6, 6);
  }
  // newly seen elements (hatched orange) and as-built deviations (a red mark with its title)
  for (const element of view.elements) polygon(t, element.outline, "rgba(230,126,34,0.55)", "#d35400");
  for (const d of view.deviations) {
    const [px, py] = t.to(d.x, d.y);
    ctx.fillStyle = "#c0392b"; ctx.beginPath(); ctx.arc(px, py, 6, 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = "#fff"; ctx.font = "bold 10px system-ui"; ctx.textAlign = "center"; ctx.fillText("!", px, py + 3.5);
    ctx.fillStyle = "#9e2a2a"; ctx.font = "11px system-ui"; ctx.fillText(drawnText(d.title), px, py - 9);
  }
  if (view.beacons) for (const asset of view.beacons.assets) assetMark(t, asset);
  for (const change of view.changes) changeMark(t, change);
  if (view.trail.length > 1) line(t, view.trail, "rgba(142,68,173,0.55)", 2);
  if (view.path.length > 1) line(t, view.path, "#f1c40f", 3);
  const route = view.state && view.state.route;
  if (route && view.mode === "semantic") {
    route.waypoints.forEach(([x, y], i) => {
      const kind = route.waypoint_kinds[i];
      if (kind !== "room" && kind !== "door") return;
      const [px, py] = t.to(x, y);
      ctx.beginPath(); ctx.arc(px, py, kind === "room" ? 6 : 4, 0, 2 * Math.PI);
      ctx.strokeStyle = "#d35400"; ctx.lineWidth = 2; ctx.stroke();
    });
  }
  if (view.basicGoal && view.mode === "basic") {
    const [px, py] = t.to(view.basicGoal[0], view.basicGoal[1]);
    ctx.strokeStyle = "#c0392b"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(px - 7, py - 7); ctx.lineTo(px + 7, py + 7); ctx.moveTo(px + 7, py - 7); ctx.lineTo(px - 7, py + 7); ctx.stroke();
  }
  const s = Math.max(8, 0.5 * t.scale);
  if (isFleet()) drawFleet(t, s);
  if (view.state) {
    const loc = view.state.localization;
    // the simulator's truth as a hollow outline (a real robot has none), the robot's own estimate filled
    if (loc.source !== "truth" && loc.truth) robotMark(t, loc.truth, s, null, "rgba(44,62,80,0.7)");
    robotMark(t, view.state.robot, s, loc.lost ? "#7f8c8d" : colour(view.robot), null);
    if (isFleet()) robotName(t, view.state.robot, view.robot, s);
  }
}

function drawFleet(t, s) {
  // the robots not picked: each in its colour with its path, a silent one hollow (its mission paused)
  for (const robot of view.fleet) {
    if (robot.id === view.robot || robot.storey !== view.map.storey) continue;
    if (robot.path.length > 1) line(t, robot.path, colour(robot.id), 2);
    robotMark(t, robot.pose, s * 0.85, robot.silent ? null : colour(robot.id), robot.silent ? colour(robot.id) : null);
    robotName(t, robot.pose, robot.id, s);
  }
}

function robotName(t, { x, y }, id, s) {
  const [px, py] = t.to(x, y);
  ctx.fillStyle = colour(id); ctx.font = "bold 11px system-ui"; ctx.textAlign = "left";
  ctx.fillText(drawnText(id), px + s, py - s);
}

function robotMark(t, { x, y, yaw }, s, fill, stroke) {
  const [px, py] = t.to(x, y);
  ctx.save(); ctx.translate(px, py); ctx.rotate(-yaw);
  ctx.beginPath(); ctx.moveTo(s, 0); ctx.lineTo(-s * 0.6, s * 0.55); ctx.lineTo(-s * 0.3, 0); ctx.lineTo(-s * 0.6, -s * 0.55); ctx.closePath();
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
  ctx.restore();
}

function assetMark(t, { id, x, y, std_x, std_y }) {
  // a located beacon: where it is, and its 1-σ uncertainty (drawn no smaller than 3 px)
  const [px, py] = t.to(x, y);
  ctx.beginPath();
  ctx.ellipse(px, py, Math.max(3, std_x * t.scale), Math.max(3, std_y * t.scale), 0, 0, 2 * Math.PI);
  ctx.strokeStyle = "#8e44ad"; ctx.lineWidth = 1.5; ctx.stroke(); ctx.lineWidth = 1;
  ctx.fillStyle = "#8e44ad"; ctx.font = "12px system-ui"; ctx.textAlign = "left";
  ctx.fillText("◆ " + id, px + 6, py - 6);
}

const CHANGE_COLOURS = { new: "#c0392b", still: "#d35400", resolved: "#2e9d5b" };

function changeMark(t, change) {
  // the change view: a change's footprint (or its room, or the asset's move) in its status's colour
  const colour = CHANGE_COLOURS[change.status];
  const room = change.room && view.rooms.find((r) => r.id === change.room);
  if (change.outline.length) polygon(t, change.outline, null, colour);
  else if (room) polygon(t, room.outline, null, colour);
  if (change.kind === "asset_moved") line(t, [change.evidence.from, change.evidence.to], colour, 2);
  const at = change.at || (room && room.interior);
  if (!at) return;
  const [px, py] = t.to(at[0], at[1]);
  ctx.lineWidth = 3; ctx.strokeStyle = colour; ctx.beginPath(); ctx.arc(px, py, 9, 0, 2 * Math.PI); ctx.stroke(); ctx.lineWidth = 1;
}
