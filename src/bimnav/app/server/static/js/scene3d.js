// The building in 3-D (three.js, served from the package: static/vendor/three, its version in VERSION there):
// the glTF the server makes of the model (GET /api/building.glb, what `bimnav export-3d` writes), its
// storeys shown, hidden or pulled apart, and picking an element by a click or a tap.
//
// The glTF is in the map frame turned to +Y up: a map point (x, y, z) is (x, z, -y) here (toScene).
//
// Drawn, each storey's elements are merged into one mesh (and one of its glass): a draw call costs more than its
// triangles on a tablet's GPU and far more on a software renderer (SwiftShader), and a model has
// hundreds of elements. The elements' own meshes stay, on a layer of their own that the camera does not
// draw and the picking ray does: a click names the element, and an element drawn apart (a deviation's)
// is drawn over its merged self.

import * as THREE from "../vendor/three/three.module.min.js";
import { mergeGeometries } from "../vendor/three/BufferGeometryUtils.js";
import { GLTFLoader } from "../vendor/three/GLTFLoader.js";
import { OrbitControls } from "../vendor/three/OrbitControls.js";

export const EXPLODE_M = 4;  // the gap an exploded view adds between one storey and the next
export const PICK_LAYER = 1;  // the elements' own meshes: picked, not drawn (unless drawn apart)
// While the view moves, its resolution follows the frame rate, in steps: one down when the frames come
// slower than the goal, one up when they come at about the screen's rate; once still, a sharp frame. In
// steps, not at each frame: a new resolution is a new drawing buffer, which costs a frame of its own.
const GOAL_FPS = 30, SCREEN_FPS = 60, STEPS = [1, 0.8, 0.65, 0.5, 0.4, 0.3], STILL_MS = 300;
const FRAMES_DOWN = 2, FRAMES_UP = 20;  // frames paced after a step before the next one, down and up
const CLICK_PX = 6;  // a press that moves less than this is a click (a pick), more is a drag (the camera)

// Colours go to the screen as they are written, with no sRGB encoding per pixel (on a software renderer
// that encoding is a quarter of a frame): the building's lit colours are encoded once, per face (paint).
THREE.ColorManagement.enabled = false;

/** A map point (x east, y north, z up; metres) in the scene's axes. */
export const toScene = (x, y, z) => new THREE.Vector3(x, z, -y);

/** The scene on `canvas`: call `load(arrayBuffer)` with the building's glTF, then `render()` when
 *  something changed (or `frame()` each animation frame: it renders only then). */
export function createScene(canvas) {
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: "high-performance" });
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;  // as written: see ColorManagement above
  const sharp = Math.min(window.devicePixelRatio || 1, 2);
  renderer.setPixelRatio(sharp);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xeef2f6);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 5000);
  const controls = new OrbitControls(camera, canvas);
  controls.screenSpacePanning = false;
  controls.maxPolarAngle = Math.PI * 0.495;  // never under the ground
  const handle = {
    THREE, renderer, scene, camera, controls, canvas, building: null, storeys: [], elements: new Map(),
    overlays: new THREE.Group(), dirty: true, exploded: false, frames: 0, pickLayer: PICK_LAYER,
    sharp, adaptive: true, step: 0, paced: 0, interval_ms: 1000 / GOAL_FPS, last: -Infinity, movedAt: -Infinity,
    drewLast: false, resized: true,
  };
  scene.add(handle.overlays);
  controls.addEventListener("change", () => { handle.dirty = true; });
  new ResizeObserver(() => { handle.resized = true; }).observe(canvas);  // not read each frame: that lays the page out
  handle.render = () => {
    if (handle.resized) resize(handle);
    nearestFirst(handle);
    renderer.render(scene, camera);
    handle.dirty = false;
    handle.frames += 1;
  };
  handle.frame = (now) => {
    const drawing = handle.dirty || handle.resized;
    if (drawing && handle.drewLast && handle.adaptive) {  // frames following each other: the view moves
      pace(handle, now - handle.last);
      handle.movedAt = now;
    } else if (now - handle.movedAt > STILL_MS && renderer.getPixelRatio() !== sharp) {
      renderer.setPixelRatio(sharp);
      handle.dirty = true;
    }
    handle.drewLast = handle.dirty || handle.resized;
    if (!handle.drewLast) return;
    handle.last = now;
    handle.render();
  };
  handle.load = (data) => load(handle, data);
  return handle;
}

/** The resolution for the next frame, from the time since the last one (`since_ms`, frames following each
 *  other): a motion starts at the step the last one ended at. */
function pace(handle, since_ms) {
  const { renderer, sharp } = handle;
  handle.interval_ms = 0.8 * handle.interval_ms + 0.2 * since_ms;
  handle.paced += 1;
  let step = handle.step;
  if (handle.interval_ms > 1000 / GOAL_FPS && step < STEPS.length - 1 && handle.paced >= FRAMES_DOWN) step += 1;
  else if (handle.interval_ms < 1150 / SCREEN_FPS && step > 0 && handle.paced >= FRAMES_UP) step -= 1;
  if (step !== handle.step) { handle.step = step; handle.paced = 0; }
  if (renderer.getPixelRatio() !== sharp * STEPS[step]) renderer.setPixelRatio(sharp * STEPS[step]);
}

function resize(handle) {
  const { renderer, camera, canvas } = handle;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (!w || !h) return;  // hidden: sized when shown
  handle.resized = false;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

async function load(handle, data) {
  const gltf = await new GLTFLoader().parseAsync(data, "");
  handle.building = gltf.scene;
  handle.scene.add(gltf.scene);
  // the storeys are the scene's roots, lowest first, each with its elevation; then those on no storey
  handle.storeys = gltf.scene.children.map((group) => ({
    group, id: group.userData.global_id || null, name: group.name || "(no storey)",
    elevation_m: group.userData.elevation_m ?? 0,
  }));
  gltf.scene.traverse((object) => {
    if (!object.isMesh) return;
    object.userData.baseMaterial = object.material;
    object.layers.set(PICK_LAYER);
    if (object.userData.global_id) handle.elements.set(object.userData.global_id, object);
  });
  gltf.scene.updateMatrixWorld(true);
  for (const storey of handle.storeys) storey.opaque = merged(storey.group);
  handle.box = new THREE.Box3().setFromObject(gltf.scene);
  handle.dirty = true;
  return handle;
}

// the light baked into the merged meshes' colours, per face: a sky from above and a sun from the south-east
const SUN = new THREE.Vector3(0.4, 1, 0.25).normalize(), AMBIENT = 0.45, SKY = 0.2, DIRECT = 0.4;

/** The meshes of the elements of `group` merged (its children, drawn in their place): one of the opaque
 *  bodies, one of the glass, and one of what is no closed body (a surface, seen from both sides), each
 *  face's colour lit once here: the view then draws with the cheapest shader there is. Returns the
 *  opaque ones. */
function merged(group) {
  const kinds = new Map();  // "opacity open" -> [mesh, its signed volume]
  group.traverse((object) => {
    if (!object.isMesh) return;
    const volume = signedVolume(object);
    const key = `${object.material.opacity} ${Math.abs(volume) < OPEN_M3}`;
    kinds.set(key, [...(kinds.get(key) || []), [object, volume]]);
  });
  const toGroup = group.matrixWorld.clone().invert(), opaque = [];
  for (const [key, meshes] of kinds) {
    const [opacity, open] = [Number(key.split(" ")[0]), key.endsWith("true")];
    // about the first element's place, not the origin: a georeferenced model keeps its millimetres in floats
    const origin = new THREE.Vector3().setFromMatrixPosition(meshes[0][0].matrixWorld).applyMatrix4(toGroup);
    const shift = new THREE.Matrix4().makeTranslation(-origin.x, -origin.y, -origin.z).multiply(toGroup);
    const geometry = mergeGeometries(meshes.map(([m, volume]) => lit(m, shift.clone().multiply(m.matrixWorld), volume < 0)));
    // a closed body's back faces never show: they are not drawn (half the work)
    const material = new THREE.MeshBasicMaterial({ vertexColors: true, transparent: opacity < 1, opacity,
                                                   depthWrite: opacity >= 1, side: open ? THREE.DoubleSide : THREE.FrontSide });
    const drawn = new THREE.Mesh(geometry, material);
    drawn.position.copy(origin);
    group.add(drawn);
    if (opacity >= 1) opaque.push(drawn);
  }
  return opaque;
}

/** The storeys' opaque meshes drawn nearest the camera first: those under it from the top down, then those
 *  over it from the bottom up. A nearer storey's floor hides the farther ones, whose pixels the depth test
 *  then drops before they are shaded (three.js would draw them in the order their materials were made). */
function nearestFirst(handle) {
  const y = handle.camera.position.y;
  for (const storey of handle.storeys) {
    const floor = storey.elevation_m + storey.group.position.y;
    for (const mesh of storey.opaque || []) mesh.renderOrder = floor <= y ? y - floor : 1e6 + floor - y;
  }
}

const OPEN_M3 = 1e-6;  // a body enclosing less than this is a surface

/** The volume `mesh` encloses in the scene, negative when its faces turn inwards (or it is mirrored). */
function signedVolume(mesh) {
  const p = mesh.geometry.attributes.position, index = mesh.geometry.index.array;
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  let volume = 0;
  for (let i = 0; i < index.length; i += 3) {
    a.fromBufferAttribute(p, index[i]); b.fromBufferAttribute(p, index[i + 1]); c.fromBufferAttribute(p, index[i + 2]);
    volume += a.dot(b.cross(c)) / 6;
  }
  return volume * Math.sign(mesh.matrixWorld.determinant());
}

/** The triangles of `mesh` moved by `matrix` (turned outwards if `inwards`), each face painted in its
 *  material's colour, lit. */
function lit(mesh, matrix, inwards) {
  const part = new THREE.BufferGeometry().setAttribute("position", mesh.geometry.attributes.position.clone());
  const flat = part.setIndex(mesh.geometry.index).applyMatrix4(matrix).toNonIndexed();
  if (inwards) {
    const p = flat.attributes.position, a = new THREE.Vector3(), b = new THREE.Vector3();
    for (let i = 0; i < p.count; i += 3) {
      a.fromBufferAttribute(p, i); b.fromBufferAttribute(p, i + 1);
      p.setXYZ(i, b.x, b.y, b.z); p.setXYZ(i + 1, a.x, a.y, a.z);
    }
  }
  return paint(flat, mesh.material.color);
}

/** `geometry` (not indexed) with a colour per vertex: its face's light on `colour` (linear, as glTF's
 *  are), either side lit alike, encoded for the screen (sRGB) here rather than per pixel. */
export function paint(geometry, colour) {
  const p = geometry.attributes.position, colours = new Float32Array(p.count * 3);
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3(), shade = new THREE.Color();
  for (let i = 0; i < p.count; i += 3) {
    a.fromBufferAttribute(p, i); b.fromBufferAttribute(p, i + 1); c.fromBufferAttribute(p, i + 2);
    const normal = c.sub(b).cross(a.sub(b)).normalize();
    const light = AMBIENT + SKY * Math.abs(normal.y) + DIRECT * Math.abs(normal.dot(SUN));
    shade.setRGB(colour.r * light, colour.g * light, colour.b * light).convertLinearToSRGB();
    for (let k = 0; k < 3; k++) colours.set([shade.r, shade.g, shade.b], (i + k) * 3);
  }
  return geometry.setAttribute("color", new THREE.BufferAttribute(colours, 3));
}

/** Show the storeys for which `shown(storey)` is true, pulled apart by EXPLODE_M each if `exploded`. */
export function arrangeStoreys(handle, shown, exploded) {
  handle.exploded = exploded;
  handle.storeys.forEach((storey, i) => {
    storey.group.visible = shown(storey);
    storey.group.position.y = exploded ? i * EXPLODE_M : 0;
  });
  handle.dirty = true;
}

/** The vertical offset the storey `id` is drawn with (its share of an exploded view). */
export function storeyOffset(handle, id) {
  const storey = handle.storeys.find((s) => s.id === id);
  return storey ? storey.group.position.y : 0;
}

/** The camera looking down at `point` (a THREE.Vector3) from the south-east, the building's size away. */
export function aim(handle, point) {
  const size = handle.box.getSize(new THREE.Vector3());
  const reach = Math.max(size.x, size.z, 10) * 0.8;
  handle.controls.target.copy(point);
  handle.camera.position.set(point.x + reach * 0.55, point.y + reach * 0.75, point.z + reach * 0.75);
  handle.camera.far = reach * 20;
  handle.camera.updateProjectionMatrix();
  handle.controls.update();
  handle.dirty = true;
}

/** The element under the canvas point (`px`, `py`; CSS pixels): its mesh, or null. Hidden storeys and
 *  the overlays are passed through. */
export function elementAt(handle, px, py) {
  const rect = handle.canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2((px / rect.width) * 2 - 1, -(py / rect.height) * 2 + 1);
  const raycaster = new THREE.Raycaster();
  raycaster.layers.set(PICK_LAYER);
  raycaster.setFromCamera(ndc, handle.camera);
  const hits = raycaster.intersectObject(handle.building, true);
  const hit = hits.find((h) => shownAll(h.object) && h.object.userData.global_id);
  return hit ? hit.object : null;
}

function shownAll(object) {
  for (let o = object; o; o = o.parent) if (!o.visible) return false;
  return true;
}

/** Calls `onPick(x, y)` (CSS pixels in the canvas) on a click or tap that is not a drag of the camera. */
export function onClick(canvas, onPick) {
  let down = null;
  canvas.addEventListener("pointerdown", (event) => { down = [event.clientX, event.clientY]; });
  canvas.addEventListener("pointerup", (event) => {
    if (!down || Math.hypot(event.clientX - down[0], event.clientY - down[1]) > CLICK_PX) return;
    down = null;
    const rect = canvas.getBoundingClientRect();
    onPick(event.clientX - rect.left, event.clientY - rect.top);
  });
}
