// What the 3-D view draws over the building, from what the page already knows (view.js, fed by the live
// WebSocket and the API as the map is): the robot at its estimate, the planned path, the latest scan at the
// lidar's height, the located beacons with their uncertainty, the new elements and the deviations, the
// latter on their elements.

import * as THREE from "../vendor/three/three.module.min.js";
import { paint, toScene } from "./scene3d.js";

const PATH_WIDTH_M = 0.15, NEW_ELEMENT_HEIGHT_M = 1.0, MARK_HEIGHT_M = 1.6, MIN_STD_M = 0.05;
const COLOURS = { robot: 0xe74c3c, path: 0xf1c40f, scan: 0x16a085, beacon: 0x8e44ad, element: 0xe67e22, deviation: 0xc0392b };

const flat = (colour, extra = {}) => new THREE.MeshBasicMaterial({ color: colour, ...extra });
// an element of the model drawn apart, over its merged self (scene3d.js): in front of it, at the same depth
const DEVIATION = new THREE.MeshBasicMaterial({ color: COLOURS.deviation, polygonOffset: true, polygonOffsetFactor: -2,
                                                polygonOffsetUnits: -2 });

/** The overlays' objects, in `parent` (a group placed at the shown storey's floor). */
export function createOverlays(parent) {
  const robot = robotMark();
  const parts = {
    robot, path: new THREE.Group(), scan: new THREE.Group(), beacons: new THREE.Group(), findings: new THREE.Group(),
  };
  parent.add(robot, parts.path, parts.scan, parts.beacons, parts.findings);
  return parts;
}

function robotMark() {
  // a Jackal-sized body and a nose pointing along its heading (+x of its own frame)
  const robot = new THREE.Group();
  const box = paint(new THREE.BoxGeometry(0.51, 0.3, 0.43).toNonIndexed(), new THREE.Color(COLOURS.robot).convertSRGBToLinear());
  const body = new THREE.Mesh(box, new THREE.MeshBasicMaterial({ vertexColors: true }));  // lit as the building is
  body.position.y = 0.15;
  const nose = new THREE.Mesh(new THREE.ConeGeometry(0.12, 0.3, 12), flat(0x7b241c));
  nose.rotation.z = -Math.PI / 2;
  nose.position.set(0.38, 0.2, 0);
  robot.add(body, nose);
  return robot;
}

/** The robot at `pose` ({x, y, yaw}: its estimate, as the map draws it). */
export function placeRobot(parts, { x, y, yaw }) {
  parts.robot.position.copy(toScene(x, y, 0));
  parts.robot.rotation.y = yaw;  // about +Y, up: the map's yaw about +z
}

function clear(group) {
  for (const child of [...group.children]) {
    group.remove(child);
    child.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
  }
}

/** The planned path, a ribbon on the floor (`points`: [x, y] world metres). */
export function showPath(parts, points) {
  clear(parts.path);
  if (points.length < 2) return;
  const vertices = [];
  for (let i = 0; i + 1 < points.length; i++) {
    const [x0, y0] = points[i], [x1, y1] = points[i + 1];
    const length = Math.hypot(x1 - x0, y1 - y0) || 1;
    const nx = (-(y1 - y0) / length) * PATH_WIDTH_M / 2, ny = ((x1 - x0) / length) * PATH_WIDTH_M / 2;
    const a = toScene(x0 + nx, y0 + ny, 0.03), b = toScene(x0 - nx, y0 - ny, 0.03);
    const c = toScene(x1 + nx, y1 + ny, 0.03), d = toScene(x1 - nx, y1 - ny, 0.03);
    for (const v of [a, b, c, c, b, d]) vertices.push(v.x, v.y, v.z);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute(vertices, 3));
  parts.path.add(new THREE.Mesh(geometry, flat(COLOURS.path, { side: THREE.DoubleSide })));
}

/** The latest scan (GET /api/scan): its returns as points at the lidar's height. */
export function showScan(parts, scan) {
  clear(parts.scan);
  if (!scan.points.length) return;
  const vertices = scan.points.flatMap(([x, y]) => { const v = toScene(x, y, scan.height_m); return [v.x, v.y, v.z]; });
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute(vertices, 3));
  parts.scan.add(new THREE.Points(geometry, new THREE.PointsMaterial({ color: COLOURS.scan, size: 4, sizeAttenuation: false })));
}

/** The located beacons: each a dot at its place and its 1-σ ellipse around it, on the horizontal plane. */
export function showBeacons(parts, assets) {
  clear(parts.beacons);
  for (const { x, y, z, std_x, std_y } of assets) {
    const dot = new THREE.Mesh(new THREE.SphereGeometry(0.1, 12, 8), flat(COLOURS.beacon));
    dot.position.copy(toScene(x, y, z));
    const curve = new THREE.EllipseCurve(0, 0, Math.max(MIN_STD_M, std_x), Math.max(MIN_STD_M, std_y));
    const ring = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(curve.getPoints(48)),
                                    new THREE.LineBasicMaterial({ color: COLOURS.beacon }));
    ring.rotation.x = -Math.PI / 2;  // the curve's plane (x, y) onto the map's (x, y)
    ring.position.copy(toScene(x, y, z));
    parts.beacons.add(dot, ring);
  }
}

/** The new elements (their footprints raised into blocks) and the deviations (a mark at each; its
 *  element of the model, when it has one, drawn in red). `elements` is the scene's GlobalId -> mesh. */
export function showFindings(parts, elements, newElements, deviations) {
  clear(parts.findings);
  for (const mesh of elements.values()) {
    if (mesh.material === DEVIATION) { mesh.material = mesh.userData.baseMaterial; mesh.layers.disable(0); }
  }
  for (const found of newElements) {
    for (const ring of found.outline) {
      const shape = new THREE.Shape(ring.map(([x, y]) => new THREE.Vector2(x, y)));
      const block = new THREE.Mesh(new THREE.ExtrudeGeometry(shape, { depth: NEW_ELEMENT_HEIGHT_M, bevelEnabled: false }),
                                   flat(COLOURS.element, { transparent: true, opacity: 0.7 }));
      block.rotation.x = -Math.PI / 2;  // the shape's (x, y, up) onto the map's
      block.userData.newElement = found.id;
      parts.findings.add(block);
    }
  }
  for (const deviation of deviations) {
    const mark = new THREE.Mesh(new THREE.OctahedronGeometry(0.25), flat(COLOURS.deviation));
    mark.position.copy(toScene(deviation.x, deviation.y, MARK_HEIGHT_M));
    mark.userData.deviation = deviation.id;
    parts.findings.add(mark);
    const mesh = deviation.element && elements.get(deviation.element);
    if (mesh) { mesh.material = DEVIATION; mesh.layers.enable(0); }
  }
}
