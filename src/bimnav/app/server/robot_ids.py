"""The ids of a server's robots, apart from the fleet (:mod:`bimnav.app.server.fleet`, seconds of imports):
``bimnav serve`` checks each robot's profile by id before it listens."""

from __future__ import annotations

from collections.abc import Sequence


def robot_id(namespace: str) -> str:
    """A robot on the wire's id in the API: its ROS 2 namespace without its slashes (``/site/r1`` → ``site-r1``)."""
    return namespace.strip("/").replace("/", "-") or "robot"


def robot_ids(robots: int, namespaces: Sequence[str] = ()) -> list[str]:
    """The ids of a server's robots: each namespace's, for several on the wire; else ``r1`` to ``rN``.

    >>> robot_ids(2), robot_ids(1, ["/a", "/b"])
    (['r1', 'r2'], ['a', 'b'])
    """
    if len(namespaces) > 1:
        return [robot_id(ns) for ns in namespaces]
    return [f"r{i + 1}" for i in range(robots)]
