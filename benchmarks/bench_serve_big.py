"""``bimnav serve`` on a big model: how long after the model is read the first page answers.

Each run starts two new processes on the same model, opened from the building cache (a first run reads
it into the cache): the peer reads the model alone (``load_building`` in a fresh Python, its start and
imports included) and ``bimnav serve FILE.ifc`` runs until its first page (``GET /``) and the map of its
storey (``GET /api/map``) answer. The serve's time less the read's is what the server adds after the
model is read. Goal: the first page ≤ 1 s after the model opens from the building cache.

    python benchmarks/make_big_ifc.py build/big-200.ifc --target-mb 200
    python benchmarks/bench_serve_big.py build/big-200.ifc [--runs N] [--storey NAME]
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import httpx

TOKEN = "bench-serve-big-token-0123456789"


def read_alone(model: Path) -> float:
    started = time.monotonic()
    subprocess.run([sys.executable, "-c", f"from bimnav.ifc import load_building; load_building({str(model)!r})"],
                   check=True)
    return time.monotonic() - started


def serve_until_answered(model: Path, extra: list[str]) -> tuple[float, float]:
    """Seconds from the process's start to the first page, and to the storey's map."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    started = time.monotonic()
    server = subprocess.Popen([sys.executable, "-m", "bimnav", "serve", str(model), "--port", str(port), *extra],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=os.environ | {"BIMNAV_TOKEN": TOKEN})
    try:
        while True:
            if server.poll() is not None:
                raise SystemExit(f"bimnav serve ended: {server.stderr.read().decode()}")
            try:
                if httpx.get(f"http://127.0.0.1:{port}/", timeout=5).status_code == 200:
                    page = time.monotonic() - started
                    httpx.get(f"http://127.0.0.1:{port}/api/map", timeout=120).raise_for_status()
                    return page, time.monotonic() - started
            except httpx.TransportError:
                time.sleep(0.05)
    finally:
        server.terminate()
        server.wait(timeout=60)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model", type=Path)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--storey", help="serve only this storey (serve --storey)")
    args = parser.parse_args()
    extra = ["--storey", args.storey] if args.storey else []
    print(f"{args.model} ({args.model.stat().st_size / 1e6:.1f} MB), {os.cpu_count()} cores; warming the cache",
          flush=True)
    serve_until_answered(args.model, extra)
    reads, pages, maps = [], [], []
    for run in range(args.runs):
        reads.append(read_alone(args.model))
        page, drawn = serve_until_answered(args.model, extra)
        pages.append(page)
        maps.append(drawn)
        print(f"run {run + 1}: read alone {reads[-1]:.2f} s, serve's first page {page:.2f} s, its map {drawn:.2f} s",
              flush=True)
    read, page, drawn = (statistics.median(v) for v in (reads, pages, maps))
    print(f"median of {args.runs}: read alone {read:.2f} s; first page {page:.2f} s ({page - read:+.2f} s after "
          f"the read, ratio {page / read:.2f}); the map {drawn:.2f} s ({drawn - read:+.2f} s after the read)")


if __name__ == "__main__":
    main()
