"""A server's robots' ids: r1 … rN, or each namespace's without its slashes."""

from __future__ import annotations

from bimnav.app.server.robot_ids import robot_id, robot_ids


def test_robots_are_named_by_number_or_by_their_namespaces():
    assert robot_ids(3) == ["r1", "r2", "r3"] and robot_ids(1, ["/only"]) == ["r1"]
    assert robot_ids(1, ["/site/r1", "/", "b/"]) == ["site-r1", "robot", "b"]
    assert robot_id("r1") == "r1" and robot_id("/r2") == "r2" and robot_id("/site/r3/") == "site-r3"
    assert robot_id("") == "robot" and robot_id("//a//b//") == "a--b"
