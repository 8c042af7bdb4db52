"""Opening an IFC file, with one clear error for every way a file can be unreadable."""

from __future__ import annotations

import re
from pathlib import Path

import ifcopenshell

from bimnav.errors import IfcFileError, UnsupportedSchemaError

SUPPORTED_SCHEMAS = ("IFC2X3", "IFC4", "IFC4X3")
_SCHEMA = re.compile(rb"FILE_SCHEMA\s*\(\s*\(\s*'([^']*)'", re.IGNORECASE)


def open_ifc(path: str | Path) -> ifcopenshell.file:
    """Open an IFC-SPF file for reading; raise :class:`IfcFileError` naming what is wrong.

    Checks, in order: the path exists and is a file; it starts with the STEP header
    ``ISO-10303-21;`` (so a ZIP, an XML or a random file is named as such); it ends with
    ``END-ISO-10303-21;`` (a truncated download or copy); its schema is one bimnav reads; it holds
    entities, and every entity it refers to (a file cut short and closed again with a trailer
    refers to entities that were cut off); IfcOpenShell parses it.
    """
    path = Path(path)
    if not path.exists():
        raise IfcFileError(f"{path}: no such file")
    if not path.is_file():
        raise IfcFileError(f"{path}: not a file")
    with path.open("rb") as stream:
        head = stream.read(8192)
        stream.seek(0, 2)
        size = stream.tell()
        stream.seek(max(0, size - 1024))
        tail = stream.read()
    if not head.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"ISO-10303-21"):
        raise IfcFileError(f"{path}: not an IFC file ({_what_it_is(head)})")
    if b"END-ISO-10303-21" not in tail:
        raise IfcFileError(f"{path}: the IFC file is truncated (it does not end with END-ISO-10303-21;)")
    match = _SCHEMA.search(head)
    schema = match.group(1).decode("ascii", "replace").upper() if match else "unknown"
    if not schema.startswith(SUPPORTED_SCHEMAS):
        raise UnsupportedSchemaError(
            f"{path}: IFC schema {schema} is not supported (bimnav reads {', '.join(SUPPORTED_SCHEMAS)})"
        )
    _check_references(path)
    try:
        return ifcopenshell.open(str(path))
    except Exception as exc:  # IfcOpenShell raises bare RuntimeErrors and its own Error
        detail = str(exc).strip().splitlines()[0].removesuffix(", check logs") if str(exc).strip() else type(exc).__name__
        if "schema" in detail.lower():
            raise UnsupportedSchemaError(f"{path}: IFC schema {schema} cannot be read: {detail}") from None
        raise IfcFileError(f"{path}: the IFC file is corrupted and cannot be parsed: {detail}") from None


_STRING = re.compile(rb"'(?:[^']|'')*'")
_DEFINED = re.compile(rb"(?m)^\s*#(\d+)\s*=")
_REFERENCE = re.compile(rb"#(\d+)")


def _check_references(path: Path) -> None:
    """Refuse a file with no entities, or with references to entities it does not define."""
    data = path.read_bytes()
    start = data.find(b"DATA;")
    body = _STRING.sub(b"''", data[start:] if start >= 0 else data)  # a name may hold '#3'
    defined_text = set(_DEFINED.findall(body))
    if not defined_text:
        raise IfcFileError(f"{path}: the IFC file holds no entities (its DATA section is empty)")
    # compared as written first (no int made per reference: a second of a 50 MB file); only where some
    # differ (a name written #012, or truly missing) as numbers
    missing_text = set(_REFERENCE.findall(body)) - defined_text
    missing = {int(n) for n in missing_text} - {int(n) for n in defined_text} if missing_text else set()
    if missing:
        shown = ", ".join(f"#{n}" for n in sorted(missing)[:3])
        raise IfcFileError(f"{path}: the IFC file is cut short or corrupted: {len(missing)} entities it refers to "
                           f"are not in it ({shown}{', …' if len(missing) > 3 else ''})")


def _what_it_is(head: bytes) -> str:
    if head.startswith(b"PK"):
        return "it looks like a ZIP archive; unzip an .ifczip first"
    if head.lstrip().startswith(b"<"):
        return "it looks like XML; ifcXML is not supported, export IFC-SPF (.ifc)"
    if not head.strip():
        return "it is empty"
    return "the STEP header ISO-10303-21; is missing"
