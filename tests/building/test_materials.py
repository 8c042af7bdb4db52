import pytest

from bimnav.building.materials import is_glass_material, material_class


@pytest.mark.parametrize(
    "name",
    ["Glass", "Clear glazing", "Glas", "Fensterglas", "Verre trempé", "VITRAGE", "Vidrio templado", "Cristal",
     "Vetro stratificato", "玻璃", "Szkło hartowane", "Стекло", "ガラス", "유리", "Isolierglas 3-fach"],
)
def test_glass_is_recognised_in_many_languages(name):
    assert is_glass_material(name)


@pytest.mark.parametrize(
    "name",
    ["Concrete", "Glaswolle", "Glass wool insulation", "Laine de verre", "Fiberglass reinforced plastic",
     "Gypsum board", "Classic oak", "Plasterboard", "", None],
)
def test_things_that_only_look_like_glass_are_not_glass(name):
    assert not is_glass_material(name)


@pytest.mark.parametrize(
    ("name", "expected"),
    [("Béton armé", "concrete"), ("Concrete", "concrete"), ("Gypsum board", "gypsum"), ("Aluminium", "metal"),
     ("Steel stud", "metal"), ("Brick, common", "masonry"), ("Verre trempé", "glass"), ("Mystery", "other"),
     # reinforced concrete, named after its steel: concrete, not metal
     ("Stahlbeton 65690", "concrete"), ("Steel-reinforced concrete", "concrete"), ("钢筋混凝土", "concrete"),
     ("Stahl S235", "metal")],
)
def test_material_classes(name, expected):
    assert material_class(name) == expected
