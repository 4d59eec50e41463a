"""Wheel populations, the rail's damage sums, the field-calibrated wear set and rail evolution."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi import Scenario, evolve, simulate
from highfi.damage import DamageParameters
from highfi.damage.archard import jendel_wear_coefficient
from highfi.profiles import flange_dimensions
from highfi.rail_damage import RAIL_GRID_MM, RailDamage
from highfi.scenario_geometry import _prepared_wheel
from highfi.vehicle import preset_names
from highfi.wheel_population import DEFAULT_MIXES, MEASURED_WHEELS, wheel_states

# --- wheel populations -------------------------------------------------------------------------


@pytest.mark.parametrize("vehicle", preset_names())
def test_every_preset_has_a_mix_of_new_and_worn_wheels(vehicle):
    states = wheel_states(vehicle, "S1002")
    assert sum(s.weight for s in states) == pytest.approx(1.0)
    assert states[0].label == "design" and len(states) >= 3
    for state in states:
        thickness = flange_dimensions(_prepared_wheel(state.profile,
                                                      state.flange_thickness_mm))
        if state.flange_thickness_mm is not None:
            # EN 15313's flange thickness, measured on the worn wheel the tables use.
            assert thickness["flange_thickness_mm"] == pytest.approx(state.flange_thickness_mm,
                                                                     abs=0.05)
    assert set(DEFAULT_MIXES) == set(preset_names())


def test_single_population_and_an_overriding_mix():
    assert [s.label for s in wheel_states("freight", "S1002", "single")] == ["design"]
    states = wheel_states("passenger", "S1002", mix={"design": 0.5, "avg_wheel": 0.5,
                                                     "Sd 29 mm": 0.0})
    assert [(s.label, s.profile, s.weight) for s in states] == [
        ("design", "S1002", 0.5), ("avg_wheel", "avg_wheel", 0.5)]
    assert set(MEASURED_WHEELS) <= {"avg_wheel", "Car7216_0001r", "Car7358_0001r"}


@pytest.mark.parametrize("mix, message", [
    ({"design": 0.5, "Sd 29 mm": 0.4}, "wheel mix: shares must sum to 1, got 0.9"),
    ({"design": 1.5, "Sd 29 mm": -0.5}, "wheel mix: share of 'design' must lie in [0, 1], "
                                          "got 1.5"),
    ({"hollow": 1.0}, "wheel mix: unknown wheel state 'hollow'; use 'design', "
                      "'Sd <thickness> mm' or one of avg_wheel, Car7216_0001r, Car7358_0001r"),
    ({"Sd 21 mm": 1.0}, "wheel mix: flange thickness 21 mm must lie in (22, 32.5] mm"),
    ({}, "wheel mix: needs at least one wheel state"),
])
def test_bad_mixes_are_one_line(mix, message):
    with pytest.raises(ValueError) as error:
        wheel_states("passenger", "S1002", mix=mix)
    assert str(error.value) == message


def test_a_fleet_is_the_weighted_sum_of_its_wheel_states():
    base = dict(vehicle="freight", radius_m=1000.0, cant_mm=60.0, speed_kmh=90.0)
    mix = {"design": 0.6, "Sd 29.5 mm": 0.4}
    fleet = simulate(Scenario(**base, wheel_population="fleet"), wheel_mix=mix)
    alone = [simulate(Scenario(**base, wheel_population="fleet"), wheel_mix={label: 1.0})
             for label in mix]
    assert [e["wheel"].label for e in fleet.equilibria] == list(mix)
    for name in ("wear_area_mm2", "di_per_axle", "tgamma_N", "low_wear_area_mm2"):
        expected = sum(w * r.to_dict()[name] for w, r in zip(mix.values(), alone))
        assert fleet.to_dict()[name] == pytest.approx(expected, rel=1e-9), name
    np.testing.assert_allclose(
        fleet.wear_depth_mm["high"],
        sum(w * r.wear_depth_mm["high"] for w, r in zip(mix.values(), alone)), rtol=1e-9,
        atol=1e-18)


# --- the rail's damage sums --------------------------------------------------------------------


def _patch(centre_mm, depth_mm, crack_mm, area=1.0):
    y = centre_mm + np.linspace(-2.0, 2.0, 9)
    shape = 1.0 - ((y - centre_mm) / 2.0) ** 2
    return {"rail_y_mm": y, "depth_mm": depth_mm * shape, "load_share": shape,
            "crack_depth_mm": crack_mm, "wear_area_mm2": area, "di": 1e-6}


def test_crack_growth_and_the_wear_that_truncates_it_are_read_at_the_cracks():
    damage = RailDamage()
    damage.add(_patch(-30.0, 1e-6, 4e-6), 0.5)   # gauge corner: cracks grow
    damage.add(_patch(0.0, 5e-6, 0.0), 0.5)      # crown: wears, no cracks
    y, growth, wear = damage.crack_site()
    # The cracks sit under the gauge-corner band only: their growth is the
    # band's peak, and the wear they see is the band's own, weighted as the
    # growth (the crown's wear does not truncate them).
    assert y == pytest.approx(-30.0)
    assert growth == pytest.approx(2e-6)
    shape = np.clip(1.0 - ((RAIL_GRID_MM + 30.0) / 2.0) ** 2, 0.0, None)
    assert wear == pytest.approx(0.5e-6 * np.sum(shape ** 2) / np.sum(shape))
    assert damage.wear_area_mm2 == pytest.approx(1.0) and damage.damage_index == pytest.approx(1e-6)
    results = damage.results(Scenario(vehicle="freight"), "")
    passages = 1e6 / (Scenario(vehicle="freight").axle_load_kN / 9.81)
    assert results["critical_y_mm"] == pytest.approx(-30.0)
    assert results["crack_growth_mm_per_MGT"] == pytest.approx(2e-6 * passages)
    assert results["natural_wear_mm_per_MGT"] == pytest.approx(wear * passages)
    assert results["wear_depth_max_mm"] == pytest.approx(2.5e-6)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.floats(-65.0, 65.0), st.floats(0.2, 8.0), st.floats(0.0, 1e-5),
                          st.booleans()), min_size=1, max_size=6))
def test_patches_are_laid_on_the_grid_as_by_linear_interpolation(patches):
    """The compiled sums equal numpy's interpolation of each patch's strips (zero outside
    them), also for strips given in falling order and for patches off the grid's edge."""
    damage = RailDamage()
    records, weights = [], []
    expected_depth, expected_growth = np.zeros_like(RAIL_GRID_MM), np.zeros_like(RAIL_GRID_MM)
    for n, (centre, half_width, crack, falling) in enumerate(patches):
        record = _patch(centre, 1e-6 * (n + 1), crack)
        record["rail_y_mm"] = centre + (record["rail_y_mm"] - centre) * half_width / 2.0
        if falling:
            record = {k: v[::-1] if isinstance(v, np.ndarray) else v for k, v in record.items()}
        weight = 0.5 / (n + 1)
        records.append(record)
        weights.append(weight)
        order = np.argsort(record["rail_y_mm"])
        y = record["rail_y_mm"][order]
        expected_depth += weight * np.interp(RAIL_GRID_MM, y, record["depth_mm"][order],
                                             left=0.0, right=0.0)
        expected_growth += weight * crack * np.interp(RAIL_GRID_MM, y,
                                                      record["load_share"][order],
                                                      left=0.0, right=0.0)
    damage.add_all(records, weights)
    # To rounding: the two interpolation formulas differ in their last digits.
    for laid, expected in ((damage.depth_mm, expected_depth),
                           (damage.crack_growth_mm, expected_growth)):
        np.testing.assert_allclose(laid, expected, rtol=1e-9, atol=1e-12 * expected.max())
    assert damage.wear_area_mm2 == pytest.approx(sum(weights))


def test_a_patch_of_one_strip_is_refused():
    patch = {"rail_y_mm": np.array([1.0]), "depth_mm": np.array([1e-6]),
             "load_share": np.array([1.0]), "crack_depth_mm": 0.0, "wear_area_mm2": 1.0,
             "di": 0.0}
    with pytest.raises(ValueError, match="strips"):
        RailDamage().add(patch, 1.0)


def test_two_crack_bands_weigh_their_wear_by_their_growth():
    damage = RailDamage()
    damage.add(_patch(-30.0, 1e-6, 3e-6), 0.5)
    damage.add(_patch(10.0, 4e-6, 1e-6), 0.5)
    y, growth, wear = damage.crack_site()
    assert growth == pytest.approx(1.5e-6)
    assert y == pytest.approx((3 * -30.0 + 1 * 10.0) / 4)
    assert 0.5e-6 * 0.5 < wear < 2e-6  # between the two bands' own wear, nearer the first


def test_without_crack_growth_the_deepest_wear_is_read():
    damage = RailDamage()
    damage.add(_patch(10.0, 3e-6, 0.0), 1.0)
    y, growth, wear = damage.crack_site()
    assert (y, growth, wear) == (10.0, 0.0, pytest.approx(3e-6))


# --- the field-calibrated wear set ---------------------------------------------------------------


def test_laboratory_set_is_jendels_published_map():
    lab = DamageParameters.laboratory()
    assert (lab.field_wear_factor, lab.seizure_slip_m_per_s, lab.severe_work_density_N_per_mm2,
            lab.seizure_work_density_N_per_mm2) == (1.0, 0.0, 0.0, 0.0)
    # The defaults are the field set.
    assert DamageParameters.field() == DamageParameters() != lab
    # Jendel, Wear 253 (2002): k1 = 300-400e-4 above 0.8 H whatever the slip.
    assert jendel_wear_coefficient(3e9, 0.05, 2.55e9, params=lab) == pytest.approx(350e-4)


def test_field_set_scales_the_map_and_keeps_seizure_to_sliding_contacts():
    lab, field = DamageParameters.laboratory(), DamageParameters.field()
    hardness = 2.55e9
    # Below 0.8 H every region scales by Lewis and Olofsson's (2004) field factor 1/4.
    for v in (0.05, 0.4, 2.0):
        assert jendel_wear_coefficient(1e9, v, hardness, params=field) == pytest.approx(
            0.25 * jendel_wear_coefficient(1e9, v, hardness, params=lab))
    # Above 0.8 H at rolling slip: the mild region k2, not seizure.
    assert jendel_wear_coefficient(3e9, 0.05, hardness, params=field) == pytest.approx(
        0.25 * 5.5e-4)
    # Above 0.8 H while sliding fast: seizure, k1, times the field factor, where the
    # work density exceeds the USFD catastrophic transition (or is not given) ...
    assert jendel_wear_coefficient(3e9, 1.0, hardness, params=field) == pytest.approx(
        0.25 * 350e-4)
    assert jendel_wear_coefficient(3e9, 2.0, hardness, params=field,
                                   work_density_Pa=120e6) == pytest.approx(0.25 * 350e-4)
    # ... and the velocity map's k4 (mild) below that transition's band.
    assert jendel_wear_coefficient(3e9, 2.0, hardness, params=field,
                                   work_density_Pa=40e6) == pytest.approx(0.25 * 5.5e-4)


def test_field_set_on_a_crown_contact_is_a_quarter_of_the_laboratory_wear():
    # With the same severe region: the field set differs from Jendel's map in it as well.
    scenario = Scenario(vehicle="passenger", radius_m=3000.0, cant_mm=40.0, speed_kmh=120.0)
    lab = simulate(scenario, replace(DamageParameters.laboratory(),
                                     severe_work_density_N_per_mm2=10.4,
                                     seizure_work_density_N_per_mm2=77.2)).to_dict()
    field = simulate(scenario, DamageParameters.field()).to_dict()
    assert field["low_wear_area_mm2"] == pytest.approx(0.25 * lab["low_wear_area_mm2"],
                                                       rel=1e-9)
    assert field["tgamma_N"] == lab["tgamma_N"]


def test_a_rail_wet_every_day_wears_as_a_wet_rail():
    base = dict(vehicle="commuter", radius_m=1200.0, cant_mm=80.0, speed_kmh=100.0)
    always_wet = replace(DamageParameters(), wet_share=1.0)
    dry = simulate(Scenario(**base, lubrication="dry"), always_wet).to_dict()
    wet = simulate(Scenario(**base, lubrication="wet")).to_dict()
    assert dry["wear_area_mm2"] == pytest.approx(wet["wear_area_mm2"], rel=1e-12)


@pytest.mark.parametrize("fields, message", [
    ({"field_wear_factor": 0.0}, "field_wear_factor"),
    ({"seizure_slip_m_per_s": -0.1}, "seizure_slip_m_per_s"),
    ({"severe_work_density_N_per_mm2": -1.0}, "severe_work_density_N_per_mm2"),
    ({"seizure_work_density_N_per_mm2": 250.0}, "seizure_work_density_N_per_mm2"),
    ({"wet_share": 1.5}, "wet_share"),
])
def test_field_parameters_are_range_checked(fields, message):
    with pytest.raises(ValueError, match=message):
        DamageParameters(**fields)


# --- rail profile evolution --------------------------------------------------------------


#: Passenger traffic in a wide curve on one new wheel without scatter: about 0.4 mm/MGT at
#: the deepest with the field set.
WIDE_CURVE = dict(vehicle="passenger", radius_m=2500.0, cant_mm=80.0, speed_kmh=160.0,
                  track_quality="ideal", wheel_population="single")


@pytest.fixture(scope="module")
def wide_curve_evolution():
    return evolve(Scenario(**WIDE_CURVE), 0.6, DamageParameters.field(), max_steps=3)


def test_evolution_runs_the_traffic_in_steps(wide_curve_evolution):
    steps = wide_curve_evolution.steps
    assert steps["MGT_end"].iloc[-1] == pytest.approx(0.6)
    assert np.all(np.diff(steps["MGT_end"]) > 0) and steps["converged"].all()
    assert len(wide_curve_evolution.profiles) == len(steps) + 1
    assert np.all(np.diff(steps["worn_area_mm2"]) > 0)
    frame = wide_curve_evolution.profile_frame()
    assert set(frame["rail"]) == {"high", "low"} and frame["MGT"].nunique() == len(steps) + 1


def test_evolution_removes_the_worn_area_the_rates_predict(wide_curve_evolution):
    steps = wide_curve_evolution.steps
    # The area removed from the profile equals the simulated worn area per MGT
    # times the traffic of each step (area is conserved by the smoothing and
    # the removal); the deposit on the 0.5 mm grid costs a few per cent.
    predicted = float(np.sum(steps["wear_area_mm2_per_MGT"]
                             * (steps["MGT_end"] - steps["MGT_start"])))
    assert steps["worn_area_mm2"].iloc[-1] == pytest.approx(predicted, rel=0.05)
    low = float(np.sum(steps["low_wear_area_mm2_per_MGT"]
                       * (steps["MGT_end"] - steps["MGT_start"])))
    assert steps["low_worn_area_mm2"].iloc[-1] == pytest.approx(low, rel=0.05)


def test_evolved_rails_change_the_contact(wide_curve_evolution):
    scenario = Scenario(**WIDE_CURVE)
    _, high, low = wide_curve_evolution.profiles[-1]
    new = simulate(scenario).to_dict()
    worn = simulate(scenario, rails=(high, low)).to_dict()
    assert worn["wear_area_mm2"] != new["wear_area_mm2"]
    assert math.isfinite(worn["wear_area_mm2"])


def test_high_rail_runs_in_instead_of_grooving():
    # Passenger traffic in R1100 with QN1 scatter on the fleet's wheels: the new gauge
    # corner's wear settles instead of cutting a groove.  With the moving average of 5 mm
    # the kinks it left at the ends of each band grew into a groove (deepest rate 1.6 ->
    # 15 mm/MGT by 0.8 MGT, states not converging); with the Gaussian and the field set's
    # work-density conditions on the severe and seizure regions the deepest rate falls
    # from 0.150 to 0.143 mm/MGT and the natural wear from 0.080 to 0.071 mm/MGT over
    # 1.2 MGT (0.1 mm steps).
    scenario = Scenario(vehicle="passenger", radius_m=1100.0, cant_mm=80.0, speed_kmh=118.0,
                        track_quality="QN1", wheel_population="fleet")
    steps = evolve(scenario, 1.2, DamageParameters.field()).steps
    assert steps["converged"].all()
    deepest = steps["wear_depth_rate_max_mm_per_MGT"].to_numpy()
    assert np.all(deepest <= deepest[0])
    assert deepest[-1] < 0.98 * deepest[0]
    assert steps["natural_wear_mm_per_MGT"].iloc[-1] < 0.95 * steps[
        "natural_wear_mm_per_MGT"].iloc[0]


def test_bad_smoothing_kernel_is_one_line():
    with pytest.raises(ValueError, match="^evolve: smoothing_kernel must be one of "
                                         "moving_average, gaussian, got 'box'$"):
        evolve(Scenario(), 1.0, smoothing_kernel="box")


@pytest.mark.parametrize("mgt, options, message", [
    (0.0, {}, "evolve: mgt must lie in (0, 1000] MGT, got 0.0"),
    (5.0, {"max_step_depth_mm": 2.0}, "evolve: max_step_depth_mm must lie in (0, 1] mm, got 2.0"),
    (5.0, {"max_steps": 0}, "evolve: max_steps must be a whole number >= 1, got 0"),
    (3.0, {"max_steps": 1}, "evolve: step 1 would wear"),
])
def test_bad_evolution_input_is_one_line(mgt, options, message):
    with pytest.raises(ValueError) as error:
        evolve(Scenario(vehicle="freight", radius_m=600.0, cant_mm=100.0), mgt, **options)
    assert str(error.value).startswith(message) and "\n" not in str(error.value)


def test_gauge_face_wear_widens_the_flangeway_of_the_worn_rails():
    from highfi.assumptions import ModelAssumptions
    from highfi.curving.offsets import flange_limits_mm
    from highfi.profiles import remove_wear, smoothed_wear_depth
    from highfi.scenario_geometry import prepared_rail, scenario_geometry

    new = prepared_rail("UIC60")
    # 1 mm off the gauge corner and face (rail y below -30 mm), none on the crown.
    depth = smoothed_wear_depth(RAIL_GRID_MM, np.where(RAIL_GRID_MM < -30.0, 1.0, 0.0), 10.0)
    worn = remove_wear(new, RAIL_GRID_MM, depth)
    shift = worn.metadata["gauge_point_shift_mm"]
    assert 0.5 < shift < 1.1  # about the depth: the gauge face is near vertical
    scenario = Scenario()
    angle = ModelAssumptions().flange_angle_rad
    low_new, high_new = flange_limits_mm(scenario_geometry(scenario, 0.46, rails=(new, new)),
                                         angle)
    low_worn, high_worn = flange_limits_mm(scenario_geometry(scenario, 0.46,
                                                             rails=(worn, worn)), angle)
    # The rails stay where they are fastened: each flange meets its rail later by the
    # side wear (within the 0.1 mm step of the table).
    assert high_worn - high_new == pytest.approx(shift, abs=0.15)
    assert low_new - low_worn == pytest.approx(shift, abs=0.15)
