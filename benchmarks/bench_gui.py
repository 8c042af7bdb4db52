"""Viewers against the control loop: the loop's rate with 20 live viewers connected, against none.

A real server on 127.0.0.1 (uvicorn) drives the simulated robot back and forth between the demo
building's two corridors; 20 WebSocket clients receive the live state. Two loops: the GUI's, capped
at 20 Hz (it sleeps out each period, so up to its headroom a rate at the cap says nothing of the
cost), and the same loop uncapped (``speedup`` so large that it never sleeps), whose rate is what
the viewers really cost. Goal: the capped loop's rate drops by no more than 10 %, each viewer
receives ≥ 10 messages a second; the uncapped rows are reported beside.

    python benchmarks/bench_gui.py [--seconds S]
"""

from __future__ import annotations

import argparse
import socket
import statistics
import tempfile
import threading
import time
from pathlib import Path

import uvicorn
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from bimnav.app.server.api import create_app
from bimnav.app.server.session import OperatorSession
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site
from bimnav.navigation.mission import TERMINAL


def sample_rate(session: OperatorSession, seconds: float) -> float:
    rates = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        time.sleep(1.0)
        rates.append(session.loop_rate_hz)
    return statistics.median(rates[1:] or rates)


def measure(building, *, speedup: float, seconds: float, viewers: int) -> tuple[float, float, float]:
    """The loop's median rate alone and with ``viewers`` WebSocket clients, and each viewer's messages/s."""
    session = OperatorSession(Site(building), speedup=speedup)
    app = create_app(session, token="bench")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    serving = threading.Thread(target=server.run, daemon=True)
    serving.start()
    while not server.started:
        time.sleep(0.05)
    goals = ["CORRIDOR EST", "CORRIDOR OUEST"]

    def back_and_forth(runtime) -> None:  # a mission always under way, however fast the loop
        if runtime.state in TERMINAL:
            goals.reverse()
            runtime.move(goals[0])

    session.watchers.append(back_and_forth)
    session.start()
    with session.lock:
        session.runtime.move(goals[0])
    alone = sample_rate(session, seconds)
    received = [0] * viewers
    stop = threading.Event()

    def viewer(i: int) -> None:
        try:
            with connect(f"ws://127.0.0.1:{port}/ws") as ws:
                while not stop.is_set():
                    try:
                        ws.recv(timeout=0.5)
                    except TimeoutError:
                        continue
                    received[i] += 1
        except (ConnectionClosed, OSError):  # the server going away at the end is no error
            return

    threads = [threading.Thread(target=viewer, args=(i,), daemon=True) for i in range(viewers)]
    for t in threads:
        t.start()
    time.sleep(1.0)
    counted_from = list(received)
    started = time.monotonic()
    watched = sample_rate(session, seconds)
    per_viewer = statistics.median((r - c) / (time.monotonic() - started) for r, c in zip(received, counted_from))
    stop.set()
    for t in threads:  # the viewers close their sockets first, then the server stops
        t.join(timeout=5)
    server.should_exit = True
    serving.join(timeout=5)
    session.close()
    return alone, watched, per_viewer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=6.0)
    parser.add_argument("--viewers", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    print("\nControl loop with live viewers")
    print(f"  {'case':<58} {'median Hz':>10} {'ratio':>8} {'msg/s per viewer':>17}")
    for label, speedup in (("capped at 20 Hz (the GUI's loop)", 1.0), ("uncapped (never sleeps)", 1e6)):
        alone, watched, per_viewer = measure(building, speedup=speedup, seconds=args.seconds, viewers=args.viewers)
        print(f"  {f'{label}: peer, no viewer':<58} {alone:10.1f} {1.0:8.3f}")
        print(f"  {f'{label}: {args.viewers} WebSocket viewers':<58} {watched:10.1f} {watched / alone:8.3f} "
              f"{per_viewer:17.1f}")
    print("  goal: capped ratio >= 0.90, and >= 10 messages/s per viewer; the uncapped ratio is the viewers' cost")


if __name__ == "__main__":
    main()
