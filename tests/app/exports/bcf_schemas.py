"""The oracle of the BCF files bimnav writes: buildingSMART's official BCF-XML 3.0 schemas (tests/data/bcf,
from buildingSMART/BCF-XML's release_3_0 branch, commit bc48611), each part of a file checked against its own."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

SCHEMAS = Path(__file__).parents[2] / "data" / "bcf"
PARTS = {"markup.bcf": "markup", ".bcfv": "visinfo", "bcf.version": "version", "extensions.xml": "extensions",
         "project.bcfp": "project"}


def validate_bcf(path: Path) -> set[str]:
    """Validate every XML part of the BCF file ``path`` (raises on the first invalid one); the kinds of
    part it holds. The file must say it is BCF 3.0."""
    import xmlschema

    schemas = {name: xmlschema.XMLSchema(SCHEMAS / f"{name}.xsd") for name in set(PARTS.values())}
    checked = set()
    with zipfile.ZipFile(path) as bcf:
        for name in bcf.namelist():
            kind = next((k for suffix, k in PARTS.items() if name.endswith(suffix)), None)
            if kind is not None:
                schemas[kind].validate(io.BytesIO(bcf.read(name)))
                checked.add(kind)
        assert ET.fromstring(bcf.read("bcf.version")).get("VersionId") == "3.0"
    return checked
