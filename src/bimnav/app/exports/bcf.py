"""The site survey's findings as a BCF 3.0 file (buildingSMART's BIM Collaboration Format), which every
BIM tool opens: a topic per as-built deviation (a wall not built, a partition the model lacks, a door found
closed or blocked), newly seen element, located asset, construction zone (hazard) and unscanned room.

Each topic holds its title, a description with the evidence from the site state, and one viewpoint: a
camera above the finding looking straight down (north up), selecting the IFC GlobalIds concerned, with a
snapshot of the robot's map around it (:mod:`bimnav.app.exports.bcf_snapshot`). Written with IfcOpenShell's
``bcf-client`` (the ``bcf`` extra). Coordinates are the building's, in metres, as read from the IFC file.

A finding with a :class:`TopicHistory` (the change report's, :mod:`bimnav.app.exports.changes_bcf`) keeps
the GUID, status, dates and comments it gives, so that a BIM tool that reads the next file adds to the
topic it already holds; one without is a new topic, open, dated now.
"""

from __future__ import annotations

import datetime
import importlib.util
import uuid
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from pathlib import Path

from shapely import wkt

from bimnav.app.exports.bcf_snapshot import FIELD_OF_VIEW_DEG, camera_height_m, snapshot_png
from bimnav.app.sanitize import MAX_CHARS, shown, xml_text
from bimnav.building import Building, Space
from bimnav.errors import BimnavError, MissingExtraError
from bimnav.grid import OccupancyGrid
from bimnav.grid.frame import RESOLUTION_M
from bimnav.navigation import Site
from bimnav.navigation.deviation_record import Deviation

AUTHOR = "bimnav"
TOPIC_TYPES = {"deviation": "As-built deviation",
               "element": "Element not in the model", "asset": "Located asset", "hazard": "Construction zone",
               "unscanned": "Unscanned room", "moved": "Asset moved", "not_seen": "Room not seen",
               "late": "Task behind schedule"}
TOPIC_STATUS = "Open"
TOPIC_STATUSES = ("Open", "Closed")
MIN_HALF_WIDTH_M = 3.0  # the least the viewpoint and snapshot show either side of a finding
SNAPSHOT = "snapshot.png"


@dataclass(frozen=True)
class TopicComment:
    guid: str
    date_s: float  # seconds since the Unix epoch
    text: str


@dataclass(frozen=True)
class TopicHistory:
    """What a topic keeps from file to file: its GUID, status (one of :data:`TOPIC_STATUSES`), when it was
    made and last changed (seconds since the Unix epoch), and its comments, oldest first."""

    guid: str
    status: str
    created_s: float
    modified_s: float
    comments: tuple[TopicComment, ...] = ()


@dataclass(frozen=True)
class Finding:
    """One thing the survey tells the model's keepers, at a world point (metres) on a storey.

    ``kind`` is a key of :data:`TOPIC_TYPES`; ``global_ids`` the IFC elements it concerns; ``rooms`` the
    spaces to outline in its snapshot; ``half_width_m`` how much of the floor around it to show."""

    kind: str
    title: str
    description: str
    global_ids: tuple[str, ...]
    storey: str | None
    x_m: float
    y_m: float
    z_m: float
    half_width_m: float = MIN_HALF_WIDTH_M
    rooms: tuple[str, ...] = ()
    history: TopicHistory | None = None


def site_findings(site: Site) -> list[Finding]:
    """The findings of ``site``'s state: its as-built deviations, the elements the robot saw that the model
    lacks, its located assets, its hazards and its rooms never scanned, in that order (each group in the
    building's order)."""
    building, conditions = site.building, site.conditions
    findings = [deviation_finding(building, deviation) for deviation in site.deviations()]
    findings += [element_finding(building, element) for element in site.new_elements()]
    findings += [_asset_finding(building, asset) for asset in site.assets()]
    findings += [_room_finding(building, space, "hazard") for space in building.spaces if space.id in conditions.hazards]
    findings += [_room_finding(building, space, "unscanned") for space in building.spaces
                 if space.id not in conditions.last_scanned_s]
    return findings


def _no_bcf_client() -> MissingExtraError:
    return MissingExtraError("writing BCF", "IfcOpenShell's bcf-client", "bcf")


@dataclass(frozen=True)
class BcfJob:
    """What a BCF file of a site is made of, read from the site at once (under a server's lock): its
    findings and what their snapshots draw. Picklable: a server renders it in a process of its own."""

    project_name: str
    findings: tuple[Finding, ...]
    hazards: tuple[str, ...]
    closed_doors: tuple[str, ...]  # what the grids follow from, with the model
    grids: dict[str | None, OccupancyGrid]
    project_id: str | None = None  # the BCF project's GUID (default: a new one)

    @property
    def key(self) -> Hashable:
        """Equal for two jobs of the same site whose files are the same but for their GUIDs and dates."""
        return self.project_name, self.findings, self.hazards, self.closed_doors, self.project_id


def bcf_job(site: Site, findings: Sequence[Finding] | None = None, *, project_name: str | None = None,
            project_id: str | None = None, resolution_m: float = RESOLUTION_M) -> BcfJob:
    """The job of writing ``findings`` (default: :func:`site_findings` of ``site``) as BCF; raises
    :class:`MissingExtraError` before any work where bcf-client, which writes it, is not installed."""
    if importlib.util.find_spec("bcf") is None:
        raise _no_bcf_client()
    findings = tuple(site_findings(site) if findings is None else findings)
    grids = {storey: site.grid(storey, resolution_m=resolution_m)
             for storey in dict.fromkeys(finding.storey for finding in findings)}
    return BcfJob(project_name or site.building.name or "bimnav survey", findings,
                  tuple(sorted(site.conditions.hazards)), tuple(sorted(site.conditions.closed_doors)), grids,
                  project_id)


def write_bcf(path: str | Path, site: Site, findings: Sequence[Finding] | None = None, *,
              project_name: str | None = None, project_id: str | None = None,
              resolution_m: float = RESOLUTION_M) -> Path:
    """Write ``findings`` (default: :func:`site_findings` of ``site``) to ``path`` as a BCF 3.0 file."""
    return render_bcf(path, site.building, bcf_job(site, findings, project_name=project_name,
                                                    project_id=project_id, resolution_m=resolution_m))


def render_bcf(path: str | Path, building: Building, job: BcfJob) -> Path:
    """Write ``job`` to ``path`` as a BCF 3.0 file, a snapshot per finding (``building`` drawn in it)."""
    try:
        from bcf.v3 import model as mdl
        from bcf.v3.bcfxml import BcfXml
        from bcf.v3.visinfo import VisualizationInfoHandler
    except ImportError:
        raise _no_bcf_client() from None
    path = Path(path)
    now_s = float(datetime.datetime.now(datetime.UTC).replace(microsecond=0).timestamp())
    findings, hazards, grids = job.findings, job.hazards, job.grids
    extensions = mdl.Extensions(
        topic_types=mdl.ExtensionsTopicTypes(topic_type=sorted(set(TOPIC_TYPES.values()))),
        topic_statuses=mdl.ExtensionsTopicStatuses(topic_status=list(TOPIC_STATUSES)),
        topic_labels=mdl.ExtensionsTopicLabels(topic_label=[AUTHOR, *sorted(TOPIC_TYPES)]),
    )
    bcf = BcfXml.create_new(extensions=extensions)
    bcf.project_info = mdl.ProjectInfo(project=mdl.Project(name=xml_text(job.project_name, max_chars=MAX_CHARS),
                                                           project_id=job.project_id or str(uuid.uuid4())))
    for finding in findings:
        topic = _add_topic(bcf, finding, now_s)
        grid = grids[finding.storey]
        height_m = camera_height_m(finding.half_width_m)
        selected = [mdl.Component(ifc_guid=guid) for guid in finding.global_ids]
        visinfo = mdl.VisualizationInfo(
            guid=str(uuid.uuid4() if finding.history is None else uuid.uuid5(uuid.UUID(finding.history.guid),
                                                                              f"viewpoint {finding.history.modified_s!r}")),
            components=mdl.Components(
                selection=mdl.ComponentSelection(component=selected) if selected else None,
                visibility=mdl.ComponentVisibility(default_visibility=True)),
            perspective_camera=mdl.PerspectiveCamera(
                camera_view_point=mdl.Point(x=finding.x_m, y=finding.y_m, z=finding.z_m + height_m),
                camera_direction=mdl.Direction(x=0.0, y=0.0, z=-1.0),
                camera_up_vector=mdl.Direction(x=0.0, y=1.0, z=0.0),
                field_of_view=FIELD_OF_VIEW_DEG, aspect_ratio=1.0),
        )
        handler = VisualizationInfoHandler(visualization_info=visinfo)
        handler.snapshot = snapshot_png(building, grid, (finding.x_m, finding.y_m), finding.half_width_m,
                                        highlight=finding.rooms, hazards=hazards,
                                        cross=finding.kind in ("asset", "element", "deviation", "moved"))
        topic.add_visinfo_handler(handler, snapshot_filename=SNAPSHOT)
    path.parent.mkdir(parents=True, exist_ok=True)
    bcf.save(path)
    return path


def _add_topic(bcf, finding: Finding, now_s: float):
    """``finding``'s topic in ``bcf``: with its history's GUID, status, dates and comments, or a new one."""
    from bcf.v3 import model as mdl
    from bcf.v3.topic import TopicHandler

    history = finding.history or TopicHistory(str(uuid.uuid4()), TOPIC_STATUS, now_s, now_s)
    comments = [mdl.Comment(guid=c.guid, date=_date(c.date_s), author=AUTHOR, comment=xml_text(c.text))
                for c in history.comments]
    # the topic's folder in the file is named by its GUID; a plain path, as bcf-client's own create_new gives
    topic = TopicHandler(topic_dir=Path(history.guid))  # type: ignore[arg-type]
    topic.markup = mdl.Markup(topic=mdl.Topic(  # its text is the model's and the site's: only what XML may hold
        guid=history.guid, title=xml_text(finding.title, max_chars=4 * MAX_CHARS),
        description=xml_text(finding.description), creation_author=AUTHOR, creation_date=_date(history.created_s),
        modified_date=_date(history.modified_s) if history.modified_s != history.created_s else None,
        modified_author=AUTHOR if history.modified_s != history.created_s else None,
        topic_type=TOPIC_TYPES[finding.kind], topic_status=history.status,
        labels=mdl.TopicLabels(label=[AUTHOR, finding.kind]),
        comments=mdl.TopicComments(comment=comments) if comments else None))
    bcf.topics[history.guid] = topic
    return topic


def _date(when_s: float):
    from xsdata.models.datatype import XmlDateTime

    return XmlDateTime.from_datetime(datetime.datetime.fromtimestamp(round(when_s), datetime.UTC))


def deviation_finding(building: Building, deviation: Deviation) -> Finding:
    """The BCF finding of one deviation (also the survey report's)."""
    names = {**{w.id: shown(w.name) for w in building.walls}, **{d.id: shown(d.name) for d in building.doors}}
    footprint = wkt.loads(deviation.footprint_wkt)
    spaces = [s for s in building.spaces if s.id in deviation.global_ids]
    where = f" in {shown(spaces[0].label)}" if deviation.element is None and spaces else ""
    what = f" {names.get(deviation.element, deviation.element)}" if deviation.element else ""
    evidence = deviation.evidence
    description = (f"{deviation.title}{what}{where} (confidence {deviation.confidence:.2f}): {deviation.summary}. "
                   f"Evidence: {evidence.get('scans', 0)} scans, {deviation.pose_count} robot poses kept, "
                   f"{len(evidence.get('points', []))} points kept, between t={deviation.first_s:.1f} s and "
                   f"t={deviation.last_s:.1f} s. Where: {deviation.footprint_wkt}.")
    x0, y0, x1, y1 = footprint.bounds
    title = f"{deviation.title}:{what}" if what else f"{deviation.title}{where}"
    return Finding("deviation", title, description,
                   deviation.global_ids, deviation.storey, deviation.x_m, deviation.y_m,
                   elevation_m(building, deviation.storey),
                   half_width_m=max(MIN_HALF_WIDTH_M, max(x1 - x0, y1 - y0) / 2 + 1.5),
                   rooms=tuple(s.id for s in spaces))


def element_finding(building: Building, element: dict) -> Finding:
    """The BCF finding of one element the robot saw that the model lacks (a site state's ``new_elements`` row)."""
    footprint = wkt.loads(element["footprint_wkt"])
    centre = footprint.centroid
    space = next((s for s in building.spaces_on(element["storey"]) if s.footprint.contains(centre)), None)
    where = f" in {shown(space.label)}" if space is not None else ""
    x0, y0, x1, y1 = footprint.bounds
    description = (f"Something the model lacks stands{where} at x={centre.x:.2f} m, y={centre.y:.2f} m: the lidar "
                   f"returned from it in {element['scans']} scans, from {element['poses']} robot poses "
                   f"({element['points']} returns), between t={element['first_s']:.1f} s and t={element['last_s']:.1f} s. "
                   f"Seen footprint {x1 - x0:.2f} m × {y1 - y0:.2f} m ({element['area_m2']:.2f} m², its near side "
                   f"only): {element['footprint_wkt']}.")
    return Finding("element", f"Element not in the model{where} ({element['id']})", description, ids_of(space),
                   element["storey"], centre.x, centre.y, elevation_m(building, element["storey"]),
                   half_width_m=max(MIN_HALF_WIDTH_M, max(x1 - x0, y1 - y0) + 1.0),
                   rooms=(space.id,) if space is not None else ())


def _asset_finding(building: Building, asset: dict) -> Finding:
    space = space_or_none(building, asset["space"])
    storey = space.storey if space is not None else None
    where = f" in {shown(space.label)}" if space is not None else ""
    ids = ids_of(space)
    description = (f"Beacon {asset['id']} located{where} at x={asset['x']:.2f} m, y={asset['y']:.2f} m, "
                   f"z={asset['z']:.2f} m (standard deviation {asset['std_x']:.2f} m in x, {asset['std_y']:.2f} m "
                   f"in y) from {asset['detections']} UWB detections, last at t={asset['updated_s']:.1f} s.")
    return Finding("asset", f"Asset {asset['id']} located{where}", description, ids, storey,
                   float(asset["x"]), float(asset["y"]), float(asset["z"]), rooms=(space.id,) if space else ())


def _room_finding(building: Building, space: Space, kind: str) -> Finding:
    label = shown(space.label)
    if kind == "hazard":
        title = f"Construction zone: {label}"
        description = (f"{label} is flagged as a construction zone (hazard) in the site state: the robot's "
                       f"planner keeps out of it and its grid blocks it. Area {space.area_m2:.1f} m².")
    else:
        title = f"Unscanned room: {label}"
        description = (f"The robot's lidar has not covered {label} in this survey: the site state has no "
                       f"scan of it. Area {space.area_m2:.1f} m².")
    return room_finding(building, space, kind, title, description)


def room_finding(building: Building, space: Space, kind: str, title: str, description: str) -> Finding:
    """A finding of a whole room, ``space``: the camera above its interior point, seeing all of it."""
    x, y = space.interior_point
    x0, y0, x1, y1 = space.footprint.bounds
    half_width_m = max(MIN_HALF_WIDTH_M, max(abs(x - x0), abs(x1 - x), abs(y - y0), abs(y1 - y)) + 1.0)
    return Finding(kind, title, description, ids_of(space), space.storey, x, y, elevation_m(building, space.storey),
                   half_width_m=half_width_m, rooms=(space.id,))


def ids_of(space: Space | None) -> tuple[str, ...]:
    """The space's IFC GlobalId; none for a room bimnav derived itself, which the model does not hold."""
    return (space.id,) if space is not None and not space.derived else ()


def space_or_none(building: Building, key: str | None) -> Space | None:
    """The space of ``key`` (a GlobalId or a name), or None where the building has none."""
    if not key:
        return None
    try:
        return building.space(key)
    except BimnavError:
        return None


def elevation_m(building: Building, storey: str | None) -> float:
    """The floor level of ``storey`` (0 where unknown), in metres."""
    return next((s.elevation_m for s in building.storeys if s.id == storey), 0.0)
