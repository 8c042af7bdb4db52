"""The operator page's 3-D view in Debian's Chromium (WebGL through SwiftShader) against a real server on
the demo building: a wall clicked in the view shows its GlobalId, class and name (checked against the
model by IfcOpenShell), the robot moves in the view as it drives, and the findings stand on their elements."""

from __future__ import annotations

import math

import httpx
import ifcopenshell
import pytest
from test_gui import ARTIFACTS, _state, opened

from bimnav.navigation import Site
from conftest import HTTP_TIMEOUT_S, record_pallets_before_d04, running_server

pytestmark = pytest.mark.slow  # a real Chromium against a real server

DEVIATION_RED = 0xC0392B

# in the page: a point of the canvas where the first thing a ray from the camera meets is one of the
# walls named (the view's own scene, cast through by three.js's Raycaster), as [x, y, GlobalId]
AIM = """(walls) => {
  const v = bimnav.view3d, THREE = v.THREE, rect = v.canvas.getBoundingClientRect(), ray = new THREE.Raycaster();
  ray.layers.set(v.pickLayer);  // the elements' own meshes (the view draws them merged)
  for (const id of walls) {
    const mesh = v.elements.get(id);
    if (!mesh) continue;
    const position = mesh.geometry.attributes.position, index = mesh.geometry.index.array;
    for (let t = 0; t < index.length; t += 3) {
      const centre = new THREE.Vector3();
      for (let k = 0; k < 3; k++) centre.add(new THREE.Vector3().fromBufferAttribute(position, index[t + k]));
      centre.divideScalar(3).applyMatrix4(mesh.matrixWorld);
      const ndc = centre.clone().project(v.camera);
      if (Math.abs(ndc.x) > 0.9 || Math.abs(ndc.y) > 0.9 || ndc.z > 1) continue;
      ray.setFromCamera(new THREE.Vector2(ndc.x, ndc.y), v.camera);
      const hit = ray.intersectObject(v.building, true)[0];
      if (hit && hit.object === mesh) return [(ndc.x + 1) / 2 * rect.width, (1 - ndc.y) / 2 * rect.height, id];
    }
  }
  return null;
}"""

ROBOT_IN_VIEW = "(() => { const p = bimnav.view3d.marks.robot.position; return [p.x, -p.z]; })()"  # scene -> map


@pytest.fixture(scope="module")
def model(demo_ifc):
    return ifcopenshell.open(str(demo_ifc))


def test_a_wall_clicked_in_the_3d_view_shows_its_global_id_and_the_robot_moves_in_it(demo_building, model):
    site = Site(demo_building)
    door = record_pallets_before_d04(site, demo_building)
    with running_server(demo_building, site=site) as server, opened(server) as page:
        base, token, _ = server
        page.get_by_role("tab", name="3-D").click()
        page.wait_for_selector("#view3d[data-loaded=true]", state="attached", timeout=60000)
        assert page.locator("#map").is_hidden() and page.locator("#scene").is_visible()

        walls = [w.GlobalId for w in model.by_type("IfcWall")]
        aimed = page.evaluate(AIM, walls)
        assert aimed, "no wall of the model can be seen in the view"
        x, y, wall = aimed
        canvas = page.locator("#scene").bounding_box()
        page.mouse.click(canvas["x"] + x, canvas["y"] + y)
        page.wait_for_selector("#element-panel:not([hidden]) #element-id")
        shown = page.locator("#element-id").inner_text()
        element = model.by_guid(shown)
        assert shown == wall and element.is_a("IfcWall")
        details = page.locator("#element-details").inner_text()
        assert element.is_a() in details and (element.Name or "–") in details

        # the findings on their elements: the blocked door in red, the pallets as a block, a mark
        page.wait_for_function(f"bimnav.view3d.elements.get('{door.id}').material.color.getHex() === {DEVIATION_RED}")
        assert page.evaluate("bimnav.view3d.marks.findings.children.length") == 2

        # the robot drives, and the view follows it: where the view draws it is where the API says it is
        start = page.evaluate(ROBOT_IN_VIEW)
        assert math.dist(start, (_state(server)["robot"]["x"], _state(server)["robot"]["y"])) < 0.05
        headers = {"X-Bimnav-Token": token}
        httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, headers=headers,
                   timeout=HTTP_TIMEOUT_S).raise_for_status()
        page.wait_for_function("bimnav.view3d.marks.path.children.length === 1")  # the path, drawn
        httpx.post(f"{base}/api/mission/move", json={}, headers=headers, timeout=HTTP_TIMEOUT_S).raise_for_status()
        page.wait_for_function(f"(() => {{ const [x, y] = {ROBOT_IN_VIEW}; "
                               f"return Math.hypot(x - {start[0]}, y - {start[1]}) > 1.5; }})()", timeout=60000)
        # where the view draws it: what the live state said last, and a place the robot passed through
        drawn, said = page.evaluate(f"[{ROBOT_IN_VIEW}, bimnav.view.state.robot]")
        assert math.dist(drawn, (said["x"], said["y"])) < 0.5
        trail = httpx.get(f"{base}/api/trail", timeout=HTTP_TIMEOUT_S).json()["points"]
        assert min(math.dist(drawn, p) for p in trail) < 0.2
        page.wait_for_function("bimnav.view3d.marks.scan.children.length === 1 && "
                               "bimnav.view3d.marks.scan.children[0].geometry.attributes.position.count > 100")
        httpx.post(f"{base}/api/mission/stop", headers=headers, timeout=HTTP_TIMEOUT_S).raise_for_status()
        page.wait_for_selector("body[data-mission-state=CANCELED]", state="attached")
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "gui-3d.png"))
        print(f"screenshot: {ARTIFACTS / 'gui-3d.png'}")

        # the storey hidden: nothing of it is picked any more
        page.locator("#storeys3d input").first.uncheck()
        page.mouse.click(canvas["x"] + x, canvas["y"] + y)
        page.wait_for_selector("#element-panel", state="hidden")


def test_the_3d_view_draws_under_the_page_s_own_content_security_policy(server, demo_ifc):
    """three.js and the glTF come from the server itself: nothing the policy refuses (no eval, no inline
    script, no other origin), read from the DOM, the policy in force."""
    from bimnav.ifc.bodies import read_bodies

    with opened(server, bypass_csp=False) as tab:
        violations = []
        tab.on("console", lambda m: violations.append(m.text) if "Content Security Policy" in m.text else None)
        tab.get_by_role("tab", name="3-D").click()
        tab.wait_for_selector("#view3d[data-loaded=true]", state="attached", timeout=60000)
        bodies = len(read_bodies(demo_ifc).bodies)
        assert tab.locator("#view3d-status").inner_text() == f"{bodies} elements on 1 storey"
        tab.set_viewport_size({"width": 1024, "height": 768})  # a tablet: the view and its tabs fit
        for name in ("Map", "3-D"):
            box = tab.get_by_role("tab", name=name, exact=True).bounding_box()
            assert box and box["x"] + box["width"] <= 1024 and box["y"] + box["height"] <= 768
        scene = tab.locator("#scene").bounding_box()
        assert scene["width"] > 400 and scene["height"] > 400
        tab.get_by_role("tab", name="Map").click()  # and back: the map again, drawn
        assert tab.locator("#map").is_visible() and tab.locator("#view3d").is_hidden()
    assert violations == []
