"""The GUI's 3-D view of Office_A in headless Chromium: frames per second while the camera orbits the
building, every storey shown, against the 2-D map of the same page drawn each frame (the peer, the same run).

A real server on 127.0.0.1 serves the page; Debian's Chromium draws it headless, WebGL through SwiftShader
(the CPU: no GPU here), in a 1280 × 800 window. Each run orbits the camera for ``--seconds`` and counts the
frames the view drew; the median of ``--runs`` runs is reported for the view as it ships (its resolution
following the frame rate while it moves) and at a fixed full resolution, beside the map redrawn each
animation frame. Goal: the view as it ships ≥ 30 frames per second.

    python benchmarks/bench_gui3d.py [--seconds S] [--runs N] [--model FILE.ifc]
"""

from __future__ import annotations

import argparse
import contextlib
import socket
import statistics
import threading
import time
from pathlib import Path

import uvicorn
from playwright.sync_api import sync_playwright

from _page import MAP_FPS
from bimnav.app.server.api import create_app
from bimnav.app.server.session import OperatorSession
from bimnav.ifc import load_building
from bimnav.navigation import Site

ROOT = Path(__file__).resolve().parents[1]
OFFICE_A = ROOT.parent / "shared" / "ifc" / "Office_A_20110811.ifc"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

# in the page: the camera orbits the building for `seconds`; the frames the 3-D view drew meanwhile, per second
ORBIT = """async ([seconds, adaptive]) => {
  const v = bimnav.view3d, target = v.box.getCenter(new v.THREE.Vector3()), size = v.box.getSize(new v.THREE.Vector3());
  const reach = Math.max(size.x, size.z) * 0.9;
  v.adaptive = adaptive;
  if (!adaptive) v.renderer.setPixelRatio(v.sharp);
  const start = performance.now(), first = v.frames;
  await new Promise((done) => {
    const step = (now) => {
      const angle = (now - start) / 2000;
      v.camera.position.set(target.x + reach * Math.cos(angle), target.y + reach * 0.6, target.z + reach * Math.sin(angle));
      v.camera.lookAt(target);
      v.dirty = true;
      if (now - start < seconds * 1000) requestAnimationFrame(step); else done();
    };
    requestAnimationFrame(step);
  });
  const info = v.renderer.info.render;
  return { fps: (v.frames - first) / ((performance.now() - start) / 1000), ratio: v.renderer.getPixelRatio(),
           calls: info.calls, triangles: info.triangles };
}"""



@contextlib.contextmanager
def serving(building):
    """``(base_url, token)`` of an operator server on 127.0.0.1 for ``building``."""
    session = OperatorSession(Site(building))
    app = create_app(session, token="bench-token-0123456789")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.05)
    session.start()
    try:
        yield f"http://127.0.0.1:{port}", app.state.token
    finally:
        server.should_exit = True
        thread.join(timeout=5)
        session.close()


def measure(model: Path, *, seconds: float, runs: int) -> dict:
    building = load_building(model)
    with serving(building) as (base, token), sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)
        page.goto(f"{base}/?token={token}")
        page.wait_for_selector("body[data-mission-state]", state="attached", timeout=600000)
        started = time.perf_counter()
        page.get_by_role("tab", name="3-D").click()
        page.wait_for_selector("#view3d[data-loaded=true]", state="attached", timeout=600000)
        loaded_s = time.perf_counter() - started
        for box in page.locator("#storeys3d input").all():
            box.check()
        page.evaluate(ORBIT, [1.0, True])  # warm: shaders compiled, buffers uploaded
        shipped = [page.evaluate(ORBIT, [seconds, True]) for _ in range(runs)]
        full = [page.evaluate(ORBIT, [seconds, False]) for _ in range(runs)]
        renderer = page.evaluate("""(() => { const gl = bimnav.view3d.renderer.getContext();
            const e = gl.getExtension('WEBGL_debug_renderer_info'); return gl.getParameter(e.UNMASKED_RENDERER_WEBGL); })()""")
        elements = page.evaluate("bimnav.view3d.elements.size")
        page.get_by_role("tab", name="Map").click()
        peer = [page.evaluate(MAP_FPS, seconds) for _ in range(runs)]
        browser.close()
    return {"shipped": shipped, "full": full, "peer": peer, "loaded_s": loaded_s, "renderer": renderer,
            "elements": elements}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--model", type=Path, default=OFFICE_A)
    args = parser.parse_args()
    found = measure(args.model, seconds=args.seconds, runs=args.runs)
    peer = statistics.median(found["peer"])
    print(f"\nThe 3-D view of {args.model.name} ({found['elements']} elements, every storey shown) in headless "
          f"Chromium, 1280 x 800; WebGL: {found['renderer']}")
    print(f"  first switch to 3-D until drawn (the glTF made, sent and read): {found['loaded_s']:.1f} s")
    print(f"  {'case':<62} {'median fps':>10} {'ratio':>7}")
    for label, runs in (("3-D view as it ships (resolution follows the frame rate)", found["shipped"]),
                        ("3-D view at full resolution", found["full"])):
        fps = statistics.median(r["fps"] for r in runs)
        last = runs[-1]
        print(f"  {label:<62} {fps:10.1f} {fps / peer:7.3f}   (pixel ratio {last['ratio']:.2f}, "
              f"{last['calls']} draw calls, {last['triangles']:,} triangles)")
    print(f"  {'peer: the 2-D map of the same page, drawn each frame':<62} {peer:10.1f} {1.0:7.3f}")
    print("  goal: the 3-D view as it ships >= 30 frames per second")


if __name__ == "__main__":
    main()
