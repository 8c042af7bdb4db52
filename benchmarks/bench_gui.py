"""Viewers against the control loop: the loop's rate with 20 live viewers connected, against none.

A real server on 127.0.0.1 (uvicorn) drives the simulated robot on a mission in the demo
building at 20 Hz; 20 WebSocket clients receive the live state. Goal: the control loop's rate
drops by no more than 10 %, and each viewer receives ≥ 10 messages a second.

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
from websockets.sync.client import connect

from bimnav.app.server.api import create_app
from bimnav.app.server.session import OperatorSession
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site


def sample_rate(session: OperatorSession, seconds: float) -> float:
    rates = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        time.sleep(1.0)
        rates.append(session.loop_rate_hz)
    return statistics.median(rates[1:] or rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=6.0)
    parser.add_argument("--viewers", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    session = OperatorSession(Site(building))
    app = create_app(session, token="bench")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    threading.Thread(target=server.run, daemon=True).start()
    while not server.started:
        time.sleep(0.05)
    session.start()
    with session.lock:
        session.runtime.move("CORRIDOR EST")
    alone = sample_rate(session, args.seconds)
    received = [0] * args.viewers
    stop = threading.Event()

    def viewer(i: int) -> None:
        with connect(f"ws://127.0.0.1:{port}/ws") as ws:
            while not stop.is_set():
                ws.recv()
                received[i] += 1

    threads = [threading.Thread(target=viewer, args=(i,), daemon=True) for i in range(args.viewers)]
    for t in threads:
        t.start()
    time.sleep(1.0)
    counted_from = list(received)
    started = time.monotonic()
    watched = sample_rate(session, args.seconds)
    per_viewer = statistics.median((r - c) / (time.monotonic() - started) for r, c in zip(received, counted_from))
    stop.set()
    server.should_exit = True
    session.close()
    print("\nControl loop with live viewers (target 20 Hz)")
    print(f"  {'case':<40} {'median Hz':>10} {'ratio':>8}")
    print(f"  {'peer: no viewer':<40} {alone:10.1f} {1.0:8.3f}")
    print(f"  {f'{args.viewers} WebSocket viewers':<40} {watched:10.1f} {watched / alone:8.3f}")
    print(f"  each viewer received {per_viewer:.1f} messages/s")
    print("  goal: ratio >= 0.90, and >= 10 messages/s per viewer")


if __name__ == "__main__":
    main()
