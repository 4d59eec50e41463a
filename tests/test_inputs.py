"""The one declaration of the simulator's inputs, and what is built from it."""

import dataclasses
import math
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi.assumptions import ModelAssumptions, parameter_table_markdown
from highfi.damage.archard import LUBRICATION
from highfi.inputs import (DOE_INPUTS, INPUTS, LUBRICATION_STATES, TRACK_QUALITY_DEFAULT,
                           VEHICLE_DEFAULT, CategoricalInput, NumericInput, input_table_markdown)
from highfi.scenario import Scenario
from highfi.vehicle import PRESETS

NUMERIC = [spec for spec in INPUTS.values() if isinstance(spec, NumericInput)]
DOCS = Path(__file__).resolve().parents[1] / "docs"


def _generated_table(path: Path, marker: str) -> str:
    match = re.search(rf"<!-- BEGIN {marker}[^>]*-->\n(.*?)<!-- END {marker} -->",
                      path.read_text(encoding="utf-8"), re.S)
    assert match, f"{path.name} lacks the {marker} markers"
    return match.group(1)


def test_scenario_fields_are_the_declared_inputs_with_their_defaults():
    fields = {f.name: f.default for f in dataclasses.fields(Scenario)}
    assert set(fields) == set(INPUTS)
    for name, spec in INPUTS.items():
        expected = None if spec.default in (VEHICLE_DEFAULT, TRACK_QUALITY_DEFAULT) \
            else spec.default
        assert fields[name] == expected, name


def test_vehicle_defaults_come_from_the_preset():
    freight = PRESETS["freight"]
    s = Scenario(vehicle="freight")
    assert s.axle_load_kN == pytest.approx(freight.axle_load_N / 1e3)
    assert s.kx_MN_per_m == pytest.approx(freight.kx_N_per_m / 1e6)
    assert s.ky_MN_per_m == pytest.approx(freight.ky_N_per_m / 1e6)


@pytest.mark.parametrize("spec", NUMERIC, ids=lambda spec: spec.name)
def test_each_numeric_bound_is_enforced_by_the_scenario(spec):
    outside = [spec.low] if spec.low_open else [spec.low - 1.0]
    if math.isfinite(spec.high):
        outside.append(spec.high * 1.01 + 1.0 if not spec.high_open else spec.high)
    for value in outside + [math.nan]:
        with pytest.raises(ValueError) as info:
            Scenario(**{spec.name: value})
        message = str(info.value)
        assert message.startswith(f"{spec.name} must lie in {spec.domain()}")
        assert "\n" not in message


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_values_inside_the_domain_are_accepted_as_floats(data):
    spec = data.draw(st.sampled_from(NUMERIC))
    high = spec.high if math.isfinite(spec.high) else 1e5
    value = data.draw(st.floats(spec.low, high, exclude_min=spec.low_open,
                                exclude_max=spec.high_open, allow_nan=False))
    assert spec.contains(value)
    assert getattr(Scenario(**{spec.name: value}), spec.name) == value


def test_categorical_inputs_reject_unknown_values_listing_the_allowed_ones():
    with pytest.raises(ValueError,
                       match="^lubrication must be one of dry, wet, greased, got 'oily'$"):
        Scenario(lubrication="oily")
    with pytest.raises(ValueError, match="^vehicle must be one of passenger, "):
        Scenario(vehicle="tram")
    with pytest.raises(ValueError, match="^rail_profile must be a non-empty name"):
        Scenario(rail_profile="")


def test_a_bool_is_not_a_number():
    with pytest.raises(ValueError, match="friction must be a number, got True"):
        Scenario(friction=True)


def test_the_doe_declares_the_scenario_inputs_it_samples():
    assert set(DOE_INPUTS) <= set(INPUTS)
    # A spec samples a categorical input over a finite set of values.
    assert all(spec.allowed() for spec in DOE_INPUTS.values()
               if isinstance(spec, CategoricalInput))
    assert INPUTS["vehicle"].allowed() == tuple(PRESETS)
    assert set(LUBRICATION) == set(LUBRICATION_STATES)


def test_tables_in_the_docs_are_the_generated_ones():
    assert _generated_table(DOCS / "model_assumptions.md", "PARAMETER TABLE") \
        == parameter_table_markdown()
    assert _generated_table(DOCS / "inputs.md", "INPUT TABLE") == input_table_markdown()


def test_assumptions_json_round_trip_and_bad_values():
    changed = ModelAssumptions(greased_friction=0.15)
    text = '{"greased_friction": 0.15}'
    assert ModelAssumptions.from_json(text) == changed
    with pytest.raises(ValueError, match="unknown key 'gauge'"):
        ModelAssumptions.from_json('{"gauge": 0.3}')
    with pytest.raises(ValueError, match="greased_friction must be > 0"):
        ModelAssumptions(greased_friction=0.0)
    with pytest.raises(ValueError, match="gauge_angle_rad must be < flange_angle_rad"):
        ModelAssumptions(gauge_angle_rad=0.8)


def test_greased_friction_at_the_dry_value_gives_the_dry_equilibrium():
    """The assumptions reach the model: with a greased-gauge friction no lower than the
    rail top's, a greased rail steers like a dry one (only the wear factor differs)."""
    from highfi import simulate

    curve = dict(vehicle="freight", radius_m=400.0, cant_mm=100.0, speed_kmh=60.0, friction=0.3)
    dry = simulate(Scenario(**curve))
    same = simulate(Scenario(**curve, lubrication="greased"),
                    assumptions=ModelAssumptions(greased_friction=0.3))
    greased = simulate(Scenario(**curve, lubrication="greased"))
    assert same.angle_of_attack_mrad == dry.angle_of_attack_mrad
    assert same.lateral_shift_mm == dry.lateral_shift_mm
    assert greased.angle_of_attack_mrad != dry.angle_of_attack_mrad
    assert same.wear_area_mm2 < dry.wear_area_mm2
