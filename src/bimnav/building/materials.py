"""Classifying material names, as authoring tools write them, into what a robot cares about.

Material names in real models are free text in the author's language ("Glass", "Verre trempé",
"Vidrio", "玻璃", "Beton armé"). The robot cares about a few classes: glass fools a lidar,
metal reflects, concrete and masonry are good landmarks, gypsum partitions are ordinary walls.
"""

from __future__ import annotations

import re
import unicodedata
from functools import lru_cache

# Word stems meaning glass or glazing, in the languages of the authoring tools we meet.
_GLASS_STEMS = (
    "glass", "glas", "glaz", "verre", "vitre", "vitrage", "vidrio", "vidro", "cristal", "vetro",
    "vetrat", "szklo", "steklo", "sklo", "lasi", "uveg", "glazing",
    "стекл", "скло", "ガラス", "玻璃", "유리", "זכוכית", "زجاج",
)
# Materials whose names contain a glass word but are not glass (insulation, composites).
_NOT_GLASS = (
    "wool", "wolle", "laine", "fibre", "fiber", "faser", "fibra", "gfk", "grp", "reinforced plastic",
    "glaswol", "lana",
)
# In this order: a concrete word wins over a metal one, since reinforced concrete is named after its
# steel ("Stahlbeton", "steel-reinforced concrete", "钢筋混凝土").
_CLASSES = (
    ("concrete", ("concrete", "beton", "hormigon", "calcestruzzo", "cement", "混凝土", "砼")),
    ("metal", ("steel", "stahl", "acier", "acero", "acciaio", "alumin", "metal", "iron", "eisen", "zinc",
               "copper", "kupfer", "cuivre", "钢", "铝", "金属")),
    ("masonry", ("brick", "ziegel", "brique", "ladrillo", "masonry", "mauerwerk", "block", "stone",
                 "stein", "pierre", "kalksand", "砖", "砌")),
    ("gypsum", ("gypsum", "plaster", "gips", "platre", "yeso", "drywall", "plasterboard", "gyproc",
                "placo", "石膏")),
    ("wood", ("wood", "timber", "holz", "bois", "madera", "legno", "plywood", "木")),
)


def _fold(name: str) -> str:
    """Lower-case and strip accents, so "Béton" matches "beton" and "Szkło" matches "szklo"."""
    decomposed = unicodedata.normalize("NFKD", name.casefold())
    return "".join(c for c in decomposed if not unicodedata.combining(c)).replace("ł", "l")


@lru_cache(maxsize=4096)
def is_glass_material(name: str | None) -> bool:
    """Whether a material name denotes glass, in any of the languages above.

    >>> is_glass_material("Verre trempé"), is_glass_material("Glaswolle"), is_glass_material("玻璃")
    (True, False, True)
    """
    if not name:
        return False
    folded = _fold(name)
    if any(word in folded for word in _NOT_GLASS):
        return False
    for stem in _GLASS_STEMS:
        if stem.isascii():
            # Latin stems must start a word: "glas" in "Fensterglas" is fine (compound), but
            # "sklo" must not match inside unrelated words, so short stems need a boundary.
            pattern = rf"{stem}" if len(stem) >= 5 else rf"(?:^|[^a-z]){stem}|{stem}(?:$|[^a-z])"
            if re.search(pattern, folded):
                return True
        elif _fold(stem) in folded:
            return True
    return False


def material_class(name: str | None) -> str:
    """One of ``glass, metal, concrete, masonry, gypsum, wood, other`` for a material name.

    >>> [material_class(n) for n in ("Verre feuilleté", "Béton armé", "Plaque de plâtre BA13", "Mineral wool", None)]
    ['glass', 'concrete', 'gypsum', 'other', 'other']
    """
    if is_glass_material(name):
        return "glass"
    folded = _fold(name or "")
    for cls, stems in _CLASSES:
        if any(stem in folded for stem in stems):
            return cls
    return "other"
