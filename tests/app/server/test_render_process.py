"""The server's render process (bimnav.app.server.exports.RenderProcess) once the server stops."""

from __future__ import annotations

import multiprocessing

import pytest

from bimnav.app.server.exports import RenderClosedError, RenderProcess


def test_a_start_after_close_starts_no_process_and_a_render_after_it_is_a_503(demo_building):
    """The server starts the process on a thread of its own; where the server stops before that thread
    gets to it, the start must not leave a process behind the server."""
    before = set(multiprocessing.active_children())
    renderer = RenderProcess(demo_building)
    renderer.close()
    renderer.start()
    assert set(multiprocessing.active_children()) == before
    with pytest.raises(RenderClosedError) as refused:
        renderer.call(len, "x")
    assert refused.value.status_code == 503 and "stopping" in refused.value.detail
