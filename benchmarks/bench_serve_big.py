"""``bimnav serve`` on a big model: how long after the model is read the first page answers, and how fast the
page draws the storey shown.

Each run starts two new processes on the same model, opened from the building cache (a first run reads
it into the cache): the peer reads the model alone (``load_building`` in a fresh Python, its start and
imports included) and ``bimnav serve FILE.ifc`` runs until its first page (``GET /``) answers, then until it
is ready (``/api/health``), its first live state comes on the WebSocket (``/ws``) and the map of its storey
(``GET /api/map``) and that storey's rooms (``GET /api/rooms?storey=``) answer.
The serve's times less the read's are what the server adds after the model is read. Goal: the first page
≤ 1 s after the model opens from the building cache.

Then the page in headless Chromium (1280 × 800) on a server ready on the same model: the 2-D map of the storey
shown drawn each animation frame for ``--seconds``, ``--runs`` times (what ``bench_gui3d.py`` calls its peer).
Goal: ≥ 30 frames per second.

    python benchmarks/make_big_ifc.py build/big200.ifc
    python benchmarks/bench_serve_big.py build/big200.ifc [--runs N] [--storey NAME] [--seconds S]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import httpx
from websockets.sync.client import connect

from _page import MAP_FPS

TOKEN = "bench-serve-big-token-0123456789"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def read_alone(model: Path) -> float:
    started = time.monotonic()
    subprocess.run([sys.executable, "-c", f"from bimnav.ifc import load_building; load_building({str(model)!r})"],
                   check=True)
    return time.monotonic() - started


@contextlib.contextmanager
def serving(model: Path, extra: list[str]):
    """``(base_url, process, started)`` of ``bimnav serve MODEL`` on a free port (``started``: monotonic)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    started = time.monotonic()
    server = subprocess.Popen([sys.executable, "-m", "bimnav", "serve", str(model), "--port", str(port), *extra],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=os.environ | {"BIMNAV_TOKEN": TOKEN})
    try:
        yield f"http://127.0.0.1:{port}", server, started
    finally:
        server.terminate()
        server.wait(timeout=60)


POLL_S = 0.1  # between polls: one every 20 ms made the start it measured 2–3 s slower (its requests and its own
# client's work on the same two cores); the page polls every 0.3 s


def _until(server: subprocess.Popen, answered) -> None:
    while True:
        if server.poll() is not None:
            raise SystemExit(f"bimnav serve ended: {server.stderr.read().decode() if server.stderr else ''}")
        try:
            if answered():
                return
        except httpx.TransportError:
            pass
        time.sleep(POLL_S)


def serve_until_answered(model: Path, extra: list[str]) -> tuple[float, float, float, float]:
    """Seconds from the process's start to the first page, to the server ready, to the storey's map and its rooms
    (what the page asks for), and to the first live state on the WebSocket (what the page waits for)."""
    with serving(model, extra) as (base, server, started):
        _until(server, lambda: httpx.get(f"{base}/", timeout=5).status_code == 200)
        page = time.monotonic() - started
        _until(server, lambda: httpx.get(f"{base}/api/health", timeout=5).json()["ready"])
        ready = time.monotonic() - started
        with connect(f"ws://{base.removeprefix('http://')}/ws", open_timeout=120) as socket:
            socket.recv(timeout=120)
            live = time.monotonic() - started
        storey = httpx.get(f"{base}/api/map", timeout=120).raise_for_status().json()["storey"]
        httpx.get(f"{base}/api/rooms", params={"storey": storey}, timeout=120).raise_for_status()
        return page, ready, time.monotonic() - started, live


# in the page: milliseconds one draw of the map takes, the median of 41 (what the drawing costs, apart from the
# browser's frames)
DRAW = """() => { const t = [];
  for (let i = 0; i < 41; i++) { const s = performance.now(); bimnav.draw(); t.push(performance.now() - s); }
  return t.sort((a, b) => a - b)[20]; }"""
SHOWN = """() => ({ walls: bimnav.view.map.walls.length, doors: bimnav.view.map.doors.length,
  rooms: bimnav.view.rooms.filter((r) => r.storey === bimnav.view.map.storey).length,
  all_rooms: bimnav.view.rooms.length, storey: bimnav.view.map.storey })"""


def map_frame_rate(model: Path, extra: list[str], *, seconds: float, runs: int) -> tuple[list[float], dict, float]:
    """The map's frames per second, ``runs`` times; what it draws; seconds from the page's load to its live map."""
    from playwright.sync_api import sync_playwright

    with serving(model, extra) as (base, server, _), sync_playwright() as playwright:
        _until(server, lambda: httpx.get(f"{base}/api/health", timeout=5).json()["ready"])
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)
        opened = time.monotonic()
        page.goto(f"{base}/?token={TOKEN}")
        page.wait_for_selector("body[data-mission-state]", state="attached", timeout=600000)
        live = time.monotonic() - opened
        page.evaluate(MAP_FPS, 1.0)  # warm
        rates = [page.evaluate(MAP_FPS, seconds) for _ in range(runs)]
        shown = page.evaluate(SHOWN) | {"draw_ms": page.evaluate(DRAW)}
        browser.close()
    return rates, shown, live


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model", type=Path)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--storey", help="serve only this storey (serve --storey)")
    parser.add_argument("--seconds", type=float, default=3.0, help="how long each frame-rate run draws")
    args = parser.parse_args()
    extra = ["--storey", args.storey] if args.storey else []
    print(f"{args.model} ({args.model.stat().st_size / 1e6:.1f} MB), {os.cpu_count()} cores; warming the cache",
          flush=True)
    serve_until_answered(args.model, extra)
    reads, pages, readies, maps, lives = [], [], [], [], []
    for run in range(args.runs):
        reads.append(read_alone(args.model))
        page, ready, drawn, live = serve_until_answered(args.model, extra)
        pages.append(page)
        readies.append(ready)
        maps.append(drawn)
        lives.append(live)
        print(f"run {run + 1} (load average {os.getloadavg()[0]:.1f}): read alone {reads[-1]:.2f} s, serve's first "
              f"page {page:.2f} s, ready {ready:.2f} s, first live state {live:.2f} s, its map and rooms {drawn:.2f} s",
              flush=True)
    read, page, ready, drawn, live = (statistics.median(v) for v in (reads, pages, readies, maps, lives))
    print(f"median of {args.runs}: read alone {read:.2f} s; first page {page:.2f} s ({page - read:+.2f} s after "
          f"the read); ready {ready:.2f} s ({ready - read:+.2f} s after the read); the first live state {live:.2f} s "
          f"({live - read:+.2f} s after the read); the map and its rooms {drawn:.2f} s ({drawn - read:+.2f} s after "
          f"the read)", flush=True)
    rates, shown, live = map_frame_rate(args.model, extra, seconds=args.seconds, runs=args.runs)
    print(f"the page in headless Chromium: live {live:.2f} s after it was opened; the map of storey {shown['storey']} "
          f"({shown['walls']} walls, {shown['doors']} doors, {shown['rooms']} of {shown['all_rooms']} rooms) drawn at "
          f"{', '.join(f'{r:.1f}' for r in rates)} frames per second, median {statistics.median(rates):.1f} "
          f"(goal >= 30); one draw {shown['draw_ms']:.1f} ms (median of 41)")


if __name__ == "__main__":
    main()
