"""The findings in the operator server, on 127.0.0.1: ``serve DESIGN.ifc --world ASBUILT.ifc`` plans on the
design and drives the twin in the as-built floor; the deviations come as JSON, every finding as a BCF file
that bcf-client reads back, and the GUI links to it."""

from __future__ import annotations

import httpx
import pytest

from bimnav.app.services.robot_backends import TwinBackend
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site
from bimnav.navigation.deviation_record import DOOR_BLOCKED
from bimnav.sim._raycast import FREE, WALL
from conftest import bimnav_process

bcf_v3 = pytest.importorskip("bcf.v3.bcfxml")


def test_the_server_plans_on_the_design_drives_as_built_and_hands_out_the_findings(demo_building, tmp_path):
    from conftest import record_pallets_before_d04, running_server

    as_built = load_building(write_demo_building(tmp_path / "asbuilt.ifc", as_built=True))
    site = Site(demo_building)
    # the deviation rests on an element: a runtime that finds the element gone clears the deviation (the
    # robot starts in CORRIDOR OUEST, too far to look at the pallets again)
    door = record_pallets_before_d04(site, demo_building)
    with running_server(demo_building, site=site, backend=TwinBackend(as_built)) as (base, _, session):
        at = session.grid.frame.to_cell(22.0, 10.5)  # the partition across HALL CENTRAL, built but not designed
        assert session.simulator.world.static[at] == WALL and not session.grid.occupied[at]
        assert session.runtime.deviations is not None and session.runtime.elements is not None
        listed = httpx.get(f"{base}/api/deviations", timeout=30).json()["deviations"]
        assert [(d["kind"], d["element"], d["title"]) for d in listed] == [(DOOR_BLOCKED, door.id, "Door found blocked")]
        reply = httpx.get(f"{base}/api/findings.bcf", timeout=120)
        assert reply.status_code == 200 and "attachment" in reply.headers["content-disposition"]
        (tmp_path / "got.bcf").write_bytes(reply.content)
        page = httpx.get(f"{base}/", timeout=30).text
        assert 'id="findings-bcf"' in page and 'href="/api/findings.bcf"' in page
    read = bcf_v3.BcfXml.load(tmp_path / "got.bcf")
    topics = {t.topic.title: t for t in read.topics.values()}
    blocked = topics["Door found blocked: D04"]
    (viewpoint,) = blocked.viewpoints.values()
    assert viewpoint.get_selected_guids() == [door.id, *door.spaces] and viewpoint.snapshot.startswith(b"\x89PNG")
    plain = Site(demo_building)  # without --world the twin drives in the design itself
    with running_server(demo_building, site=plain) as (_, _, session):
        assert session.simulator.world.static[session.grid.frame.to_cell(22.0, 10.5)] == FREE
        assert session.runtime.deviations is None


@pytest.mark.parametrize("extra, message", [(["--world", "missing.ifc"], "missing.ifc"),
                                            (["--world", "{demo}", "--robot", "ros2"], "does not go with --robot")])
def test_serve_refuses_a_world_it_cannot_drive_in_with_one_line(demo_ifc, tmp_path, extra, message):
    extra = [a.replace("{demo}", str(demo_ifc)).replace("missing.ifc", str(tmp_path / "missing.ifc")) for a in extra]
    out = bimnav_process("serve", demo_ifc, "--port", "0", *extra, timeout=120)
    assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_the_snapshots_of_a_findings_download_are_drawn_with_the_control_loop_free_to_run(demo_building, monkeypatch):
    import threading

    from bimnav.app.server.exports import RenderProcess
    from conftest import running_server

    render, free = RenderProcess.bcf, []

    def watched(self, job):  # another thread (the control loop's place) takes the session's lock while the
        # file is drawn: it may wait for a tick of the loop, never for the download (which waits for it here)
        other = threading.Thread(target=lambda: free.append(session.lock.acquire(timeout=10) and not session.lock.release()))
        other.start()
        other.join()
        return render(self, job)

    monkeypatch.setattr(RenderProcess, "bcf", watched)
    with running_server(demo_building) as (base, _, session):
        reply = httpx.get(f"{base}/api/findings.bcf", timeout=120)
    assert reply.status_code == 200
    assert free == [True]  # drawn (in a process of its own) with the lock free


def test_without_bcf_client_the_findings_download_is_a_501_naming_the_extra(demo_building, monkeypatch):
    import sys

    from conftest import running_server

    for name in [n for n in sys.modules if n == "bcf" or n.startswith("bcf.")] + ["bcf"]:
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError, as for a package not installed
    with running_server(demo_building) as (base, _, _session):
        reply = httpx.get(f"{base}/api/findings.bcf", timeout=120)
        assert httpx.get(f"{base}/api/state", timeout=120).status_code == 200  # the server goes on
    assert reply.status_code == 501 and "pip install 'bimnav[bcf]'" in reply.json()["detail"]


def test_findings_downloaded_at_once_are_built_once_while_the_site_is_unchanged(demo_building):
    from concurrent.futures import ThreadPoolExecutor

    from conftest import running_server

    with running_server(demo_building) as (base, token, session):
        with session.lock:  # every room scanned already: what the robot's lidar covers next changes nothing
            for space in demo_building.spaces:
                session.site.mark_scanned(space.id, 0.0)
        with ThreadPoolExecutor(8) as pool:
            replies = list(pool.map(lambda _: httpx.get(f"{base}/api/findings.bcf", timeout=120), range(8)))
        served = [r for r in replies if r.status_code == 200]
        assert served and all(r.status_code in (200, 503) for r in replies)  # past 4 waiting: "try again"
        assert len({r.content for r in served}) == 1  # one build: each names its topics by new random GUIDs
        httpx.post(f"{base}/api/hazards", json={"room": "CORRIDOR NORD"}, headers={"X-Bimnav-Token": token})
        changed = httpx.get(f"{base}/api/findings.bcf", timeout=120)
        assert changed.status_code == 200 and changed.content != served[0].content  # the site changed: built anew
