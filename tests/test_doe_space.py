"""Parameter-space specs: the default spec, and one-line errors for invalid ones."""

from pathlib import Path

import pytest

from highfi.doe import SpecError, load_space, parse_space, sample
from highfi.doe.space import Choice, Fixed, Range

from doe_spec_blocks import CURVE_PARAMETERS

DEFAULT = Path(__file__).resolve().parents[1] / "datasets" / "default_space.toml"

BASE = """
name = "base"

""" + CURVE_PARAMETERS + """[parameters.rail_wear_mm]
value = 0.0
unit = "mm"

[parameters.vehicle]
values = ["passenger", "freight"]

[constraints.cant_deficiency]
radius = "radius_m"
cant = "cant_mm"
speed = "speed_kmh"
deficiency_max_mm = 150.0
excess_max_mm = 110.0

[outputs]
keep = ["tgamma_N"]
"""


def edited(old: str, new: str) -> str:
    assert old in BASE, old
    return BASE.replace(old, new, 1)


def test_default_spec_covers_the_issue_ranges():
    space = load_space(DEFAULT)
    p = space.parameters
    expected = {"axle_load_kN": (80, 300, "linear", "kN"), "radius_m": (150, 5000, "log", "m"),
                "speed_kmh": (30, 160, "linear", "km/h"),
                "kx_MN_per_m": (0.3, 40, "log", "MN/m"), "ky_MN_per_m": (0.3, 40, "log", "MN/m"),
                "cant_mm": (0, 160, "linear", "mm"), "friction": (0.1, 0.6, "linear", "-"),
                "hardness_HB": (250, 400, "linear", "HB"), "rail_wear_mm": (0, 12, "linear", "mm")}
    for name, (low, high, scale, unit) in expected.items():
        assert p[name] == Range(name, low, high, scale, unit, p[name].description)
    assert p["vehicle"].values == ("passenger", "commuter", "freight", "heavy_haul")
    assert p["lubrication"].values == ("dry", "wet", "greased")
    c = space.constraint
    assert (c.deficiency_max_mm, c.excess_max_mm) == (150.0, 110.0)
    assert c.coefficient == pytest.approx(11.8, abs=0.01)
    # The speed is replaced by the cant deficiency as a Latin-hypercube dimension.
    names = [d.name for d in space.dimensions]
    assert "speed_kmh" not in names and "cant_deficiency_mm" in names and len(names) == 11
    assert "magic_wear_rate_mm_per_MGT" in space.outputs


def test_parse_kinds_defaults_and_order():
    space = parse_space(BASE)
    assert space.parameters["kx_MN_per_m"] == Fixed("kx_MN_per_m", 10.0, "MN/m")
    assert space.parameters["friction"].scale == "linear"  # the default scale
    assert isinstance(space.parameters["vehicle"], Choice)
    assert "lubrication" not in space.parameters  # optional input
    assert list(space.parameters)[:3] == ["axle_load_kN", "radius_m", "speed_kmh"]


def test_fingerprint_ignores_order_comments_and_descriptions_but_not_content():
    reordered = edited('[parameters.axle_load_kN]\nlow = 80.0\nhigh = 300.0\nunit = "kN"\n', "")
    reordered += '\n[parameters.axle_load_kN]\nunit = "kN"\nhigh = 300.0\nlow = 80.0\n'
    reordered = reordered.replace('name = "base"', '# a comment\nname = "other"\n'
                                                   'description = "words"')
    assert parse_space(reordered).fingerprint == parse_space(BASE).fingerprint
    changed = edited("high = 0.6", "high = 0.5")
    assert parse_space(changed).fingerprint != parse_space(BASE).fingerprint


def test_every_fixed_parameter_is_refused():
    text = BASE
    for old, new in (('low = 80.0\nhigh = 300.0\nunit = "kN"', 'value = 80.0\nunit = "kN"'),
                     ('low = 150.0\nhigh = 5000.0\nscale = "log"\nunit = "m"',
                      'value = 500.0\nunit = "m"'),
                     ('low = 0.0\nhigh = 160.0\nunit = "mm"', 'value = 0.0\nunit = "mm"'),
                     ('low = 0.1\nhigh = 0.6\nunit = "-"', 'value = 0.3\nunit = "-"'),
                     ('values = ["passenger", "freight"]', 'value = "freight"'),
                     ('low = 30.0\nhigh = 160.0\nunit = "km/h"', 'value = 80.0\nunit = "km/h"')):
        text = text.replace(old, new)
    text = text[:text.index("[constraints")] + text[text.index("[outputs]"):]
    with pytest.raises(SpecError, match="parameters: every parameter is fixed"):
        parse_space(text)


@pytest.mark.parametrize("old, new, key, reason", [
    ('name = "base"', 'name = "base"\ncolour = "red"', "colour", "unknown key"),
    ("[parameters.friction]", "[parameters.friction_coefficient]",
     "parameters.friction_coefficient", "unknown parameter"),
    ("high = 0.6", "hi = 0.6", "parameters.friction.hi", "unknown key"),
    ("high = 0.6", "high = 0.05", "parameters.friction", "low (0.1) must be below high (0.05)"),
    ("high = 0.6", "high = 0.1", "parameters.friction", "must be below high"),
    ('high = 160.0\nunit = "mm"', 'high = 160.0\nscale = "log"\nunit = "mm"',
     "parameters.cant_mm.low", "log scale needs low > 0"),
    ('scale = "log"', 'scale = "logarithmic"', "parameters.radius_m.scale", "unknown scale"),
    ("low = 0.1\nhigh = 0.6\n", "", "parameters.friction", "missing range"),
    ("high = 0.6\n", "", "parameters.friction.high", "missing"),
    ('[parameters.hardness_HB]\nvalue = 300.0\nunit = "HB"\n', "", "parameters.hardness_HB",
     "missing; the simulator needs it"),
    ('unit = "m"', 'unit = "km"', "parameters.radius_m.unit", "not the simulator's unit 'm'"),
    ('unit = "-"', "", "parameters.friction.unit", "missing"),
    ("high = 0.6", "high = 1.5", "parameters.friction.high",
     "1.5 is outside the simulator's domain (0, 1]"),
    # The simulator's own domain (highfi.inputs) bounds a spec when it loads, not per scenario.
    ("value = 300.0", "value = 700.0", "parameters.hardness_HB.value",
     "700 is outside the simulator's domain [150, 500] HB"),
    ("high = 300.0", "high = 900.0", "parameters.axle_load_kN.high",
     "900 is outside the simulator's domain (0, 600] kN"),
    ("low = 150.0", "low = 20.0", "parameters.radius_m.low",
     "20 is outside the simulator's domain [50, inf] m"),
    ("high = 0.6", 'high = "0.6"', "parameters.friction.high", "must be a number"),
    ("value = 10.0\n", "value = 10.0\nlow = 1.0\n", "parameters.kx_MN_per_m", "not both"),
    ('values = ["passenger", "freight"]', 'values = ["passenger", "tram"]',
     "parameters.vehicle.values", "unknown vehicle 'tram'; available: passenger"),
    ('values = ["passenger", "freight"]', 'values = ["freight"]', "parameters.vehicle.values",
     "a single value is fixed"),
    ('values = ["passenger", "freight"]', 'values = ["freight", "freight"]',
     "parameters.vehicle.values", "twice"),
    ('values = ["passenger", "freight"]', 'values = ["passenger", "freight"]\n\n'
     '[parameters.lubrication]\nvalue = "oily"', "parameters.lubrication.value",
     "unknown lubrication 'oily'"),
    ('speed = "speed_kmh"', 'speed = "speed_mph"', "constraints.cant_deficiency.speed",
     "unknown parameter 'speed_mph'"),
    ('radius = "radius_m"', 'radius = "friction"', "constraints.cant_deficiency.radius",
     "not a radius in m"),
    ("[constraints.cant_deficiency]", "[constraints.max_speed]", "constraints.max_speed",
     "unknown constraint"),
    ("excess_max_mm = 110.0", "excess_max_mm = 50.0", "constraints.cant_deficiency",
     "no feasible speed at radius_m = 5000 and cant_mm = 160"),
    ("deficiency_max_mm = 150.0", "deficiency_max_mm = 40.0", "constraints.cant_deficiency",
     "no feasible speed at radius_m = 150 and cant_mm = 0"),
    ("excess_max_mm = 110.0", "excess_max_mm = -5.0", "constraints.cant_deficiency.excess_max_mm",
     "must be >= 0"),
    ("excess_max_mm = 110.0\n", "", "constraints.cant_deficiency.excess_max_mm", "missing"),
    ('low = 30.0\nhigh = 160.0\nunit = "km/h"', 'value = 80.0\nunit = "km/h"',
     "constraints.cant_deficiency.speed", "must be a linear range"),
    ('keep = ["tgamma_N"]', "keep = []", "outputs.keep", "non-empty list"),
    ('keep = ["tgamma_N"]', 'keep = ["tgamma_N", "radius_m"]', "outputs.keep",
     "'radius_m' is an input"),
    ('keep = ["tgamma_N"]', 'kept = ["tgamma_N"]', "outputs.kept", "unknown key"),
    ("[parameters.friction]", "[parameters.friction", "invalid TOML", ""),
])
def test_invalid_specs_fail_with_one_line_naming_the_key(old, new, key, reason):
    with pytest.raises(SpecError) as info:
        parse_space(edited(old, new), source="bad.toml")
    message = str(info.value)
    assert message.startswith(f"bad.toml: {key}") and reason in message
    assert "\n" not in message


def test_load_space_names_the_file(tmp_path):
    path = tmp_path / "space.toml"
    path.write_text(edited("high = 0.6", "high = 0.05"))
    with pytest.raises(ValueError, match=f"^{path}: parameters.friction: "):
        load_space(path)
    with pytest.raises(OSError):
        load_space(tmp_path / "missing.toml")


def test_a_spec_may_sample_the_contact_scatter_and_the_track_class():
    space = parse_space(BASE + '\n[parameters.lateral_sigma_mm]\nlow = 0.0\nhigh = 5.0\n'
                               'unit = "mm"\n\n[parameters.track_quality]\n'
                               'values = ["QN1", "QN2"]\n')
    assert space.parameters["lateral_sigma_mm"] == Range("lateral_sigma_mm", 0.0, 5.0,
                                                         "linear", "mm")
    frame = sample(space, 40, 3)
    assert frame["lateral_sigma_mm"].between(0.0, 5.0).all()
    assert set(frame["track_quality"]) == {"QN1", "QN2"}
    with pytest.raises(SpecError, match=r"lateral_sigma_mm.*\[0, 10\] mm"):
        parse_space(BASE + '\n[parameters.lateral_sigma_mm]\nlow = 0.0\nhigh = 12.0\n'
                           'unit = "mm"\n')
