"""Helpers of the DDS tests that run bimnav, or a fake Nav2, in a process of its own: ``bimnav twin
--ros2`` as the robot and ``bimnav serve --robot ros2|nav2`` as the operator side, driven through the HTTP
API; the fake Nav2 of test_nav2_fake_peer.py, its JSON lines collected."""

from __future__ import annotations

import functools
import json
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest
from ros2_domains import wait_until

TOKEN = "twin-over-dds-test-token"
HEADERS = {"X-Bimnav-Token": TOKEN}
START_DEADLINE_S = 60.0
PEER = Path(__file__).with_name("test_nav2_fake_peer.py")


class Process:
    """A ``bimnav`` command in a subprocess, its stdout read line by line on a thread."""

    def __init__(self, args: list[str], env: dict[str, str]) -> None:
        self.popen = subprocess.Popen([sys.executable, "-m", "bimnav", *args], env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True)
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.put(line.strip())

    def json_line(self, key: str, timeout_s: float) -> dict:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                if self.popen.poll() is not None:
                    break
                continue
            if line.startswith("{") and key in (document := json.loads(line)):
                return document[key]
        stderr = self.popen.stderr.read() if self.popen.poll() is not None else "(still running)"
        pytest.fail(f"no {key!r} line from bimnav {self.popen.args[3]} within {timeout_s} s: {stderr}")

    def end(self) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def dds_env(domain: int) -> dict[str, str]:
    return os.environ | {"ROS_DOMAIN_ID": str(domain), "BIMNAV_TOKEN": TOKEN}


@contextmanager
def operator(ifc: Path, domain: int, *args: str):
    """``base_url`` of ``bimnav serve IFC ARGS`` (``--robot ros2`` or ``nav2``, ...) on ``domain``, once
    it answers and hears its robot (which the caller starts)."""
    port = free_port()
    process = Process(["serve", str(ifc), *args, "--port", str(port)], dds_env(domain))
    try:
        base = f"http://127.0.0.1:{port}"
        until(lambda: _answers(base, process) and not state(base)["link"]["silent"], "operator server hearing its robot",
              START_DEADLINE_S)
        yield base
    finally:
        process.end()


@contextmanager
def twin_and_operator(demo_ifc, domain: int, *serve_args: str):
    """``(twin, base_url)``: the twin on the wire and the operator server driving it, both on ``domain``."""
    twin = Process(["twin", str(demo_ifc), "--ros2"], dds_env(domain))
    try:  # both start at once (some 5 s each): the operator side waits for a silent robot to speak
        with operator(demo_ifc, domain, "--robot", "ros2", *serve_args) as base:
            twin.json_line("ready", START_DEADLINE_S)
            yield twin, base
    finally:
        twin.end()


def _answers(base: str, process: Process) -> bool:
    if process.popen.poll() is not None:
        pytest.fail(f"bimnav serve ended (status {process.popen.returncode}): {process.popen.stderr.read()}")
    try:
        return httpx.get(f"{base}/api/state", timeout=2).status_code == 200
    except httpx.HTTPError:
        return False


def state(base: str) -> dict:
    return httpx.get(f"{base}/api/state", timeout=5).raise_for_status().json()


until = functools.partial(wait_until, every_s=0.05)  # the server's state over HTTP: polled every 50 ms


class FakeNav2:
    """The fake Nav2 process (test_nav2_fake_peer.py), its JSON lines collected on a thread."""

    def __init__(self, domain: int, start, probes: list[tuple[float, float]]) -> None:
        self.popen = subprocess.Popen(
            [sys.executable, str(PEER), str(domain), str(start.x_m), str(start.y_m), str(start.yaw_rad),
             json.dumps(probes)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines: list[dict] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            if line.startswith("{"):
                try:
                    document = json.loads(line)
                except json.JSONDecodeError:
                    document = {"garbled": line}  # wait_for says so, rather than this thread ending unseen
                with self._lock:
                    self.lines.append(document)

    def said(self, key: str) -> list:
        with self._lock:
            return [line[key] for line in self.lines if key in line]

    def wait_for(self, key: str, condition=lambda values: bool(values), timeout_s: float = 20.0) -> list:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            values = self.said(key)
            if condition(values):
                return values
            if self.popen.poll() is not None or self.said("garbled"):
                break
            time.sleep(0.02)
        stderr = self.popen.stderr.read() if self.popen.poll() is not None and self.popen.stderr else "(running)"
        pytest.fail(f"the fake Nav2 said no fitting {key!r} within {timeout_s} s: {self.said(key)} {stderr} "
                    f"{self.said('garbled')}")

    def end(self) -> list:
        """Close its stdin; its last pose."""
        if self.popen.poll() is None:
            assert self.popen.stdin is not None
            self.popen.stdin.close()
            try:
                self.popen.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        poses = self.said("pose")
        return poses[-1] if poses else []
