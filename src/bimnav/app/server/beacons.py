"""The beacon panel of the operator session: the UWB beacons the robot hears, and the active
survey (:class:`bimnav.navigation.BeaconSurvey`) that locates one of them as an asset."""

from __future__ import annotations

from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from bimnav.errors import BimnavError
from bimnav.geometry.messages import UwbRange
from bimnav.navigation import BeaconSurvey, MissionState

if TYPE_CHECKING:
    from bimnav.building import Building
    from bimnav.navigation import MissionRuntime


class BeaconHost(Protocol):
    """What the beacon panel reads of the operator session: its lock, the building, the runtime of the
    storey shown (which a survey drives), and the bump that makes viewers refetch."""

    @property
    def lock(self) -> AbstractContextManager: ...

    @property
    def building(self) -> Building: ...

    @property
    def runtime(self) -> MissionRuntime: ...

    def bump(self) -> None: ...


@dataclass
class HeardBeacon:
    """How often a beacon was heard, and the last range to it."""

    id: str
    ranges: int = 0
    last_range_m: float = 0.0
    last_heard_s: float = 0.0


class BeaconPanel:
    """Who was heard on this storey, and the survey going on.

    A survey corrects ranges by the tag's bias ``bias_m`` (from ``bimnav uwb-calibrate``) and
    takes the beacon's mounting height from ``heights_m`` (the equipment register) unless the
    operator gives it.
    """

    def __init__(self, host: BeaconHost, *, heights_m: dict[str, float], bias_m: float):
        self.host = host
        self.heights_m = dict(heights_m)
        self.bias_m = bias_m
        self.heard: dict[str, HeardBeacon] = {}
        self.survey: BeaconSurvey | None = None

    def listen(self, ranges: list[UwbRange]) -> None:
        """The ranges since the last tick: who was heard, and the survey's share of them."""
        for r in ranges:
            heard = self.heard.setdefault(r.beacon_id, HeardBeacon(r.beacon_id))
            heard.ranges += 1
            heard.last_range_m, heard.last_heard_s = round(r.range_m, 3), round(r.time_s, 2)
        survey = self.survey
        if survey is not None and survey.phase in ("listening", "surveying"):
            survey.step(ranges)
            if survey.phase in ("done", "failed"):
                self.host.bump()  # a new asset on the map, or a reason to show

    def locate(self, beacon_id: str, *, room: str | None = None, height_m: float | None = None) -> None:
        """Survey one heard beacon: listen while the robot drives (to ``room``, when given and the
        robot stands still), loop round the beacon's rough position, and record it as an asset."""
        host = self.host
        with host.lock:
            if beacon_id not in self.heard:
                heard = ", ".join(sorted(self.heard)) or "none yet"
                raise BimnavError(f"beacon {beacon_id!r} has not been heard (heard: {heard})")
            height = self.heights_m.get(beacon_id) if height_m is None else height_m
            if height is None:
                raise BimnavError(f"the mounting height of beacon {beacon_id!r} is not known: give height_m")
            space = host.building.space(room) if room is not None else None
            runtime = host.runtime
            if self.survey is not None:
                self.survey.close()
            self.survey = BeaconSurvey(runtime, beacon_id, anchor_z=height, bias_m=self.bias_m, room=space)
            if space is not None and runtime.state not in (MissionState.MOVING, MissionState.PAUSED):
                runtime.move(space.id, mode="semantic")
            host.bump()

    def reset(self) -> None:
        """Forget who was heard and the survey (on another storey)."""
        self.heard.clear()
        if self.survey is not None:
            self.survey.close()
        self.survey = None
