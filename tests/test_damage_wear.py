"""T-gamma, Archard wear with Jendel's map, and USFD energy wear."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi.damage import (BRINELL_TO_PA, DamageParameters, archard_wear,
                           jendel_wear_coefficient, lubrication_factor, patch_tgamma, tgamma,
                           usfd_wear, usfd_wear_rate)
from highfi.fastsim import fastsim

H260 = 260 * BRINELL_TO_PA
SETTINGS = settings(derandomize=True, deadline=None, max_examples=40)


def patch(xi=1e-3, eta=5e-4, phi=0.0, N=1e5, n=20):
    return fastsim(6e-3, 4e-3, N, 0.3, xi, eta, phi, nx=n, ny=n)


# --- T-gamma -------------------------------------------------------------

def test_tgamma_is_the_magnitude_of_the_creep_work():
    assert tgamma(-2000.0, -1000.0, 1e-3, 2e-3) == pytest.approx(4.0)
    assert tgamma(2000.0, -1000.0, 1e-3, 2e-3) == pytest.approx(0.0)
    assert tgamma(-2000.0, 0.0, 1e-3, 0.0, Mz=-30.0, phi=0.1) == pytest.approx(2.0)
    assert tgamma(-2000.0, 0.0, 1e-3, 0.0, Mz=-30.0, phi=0.1,
                  include_spin=True) == pytest.approx(5.0)


def test_tgamma_broadcasts_arrays():
    out = tgamma(np.array([-1000.0, -3000.0]), 0.0, np.array([1e-3, 2e-3]), 0.0)
    np.testing.assert_allclose(out, [1.0, 6.0])


def test_patch_tgamma_uses_the_fastsim_totals():
    r = patch(2e-3, 1e-3, 0.5)
    assert patch_tgamma(r) == pytest.approx(abs(r.Fx * 2e-3 + r.Fy * 1e-3))
    assert patch_tgamma(r, include_spin=True) == pytest.approx(
        abs(r.Fx * 2e-3 + r.Fy * 1e-3) + abs(r.Mz * 0.5))


# --- Jendel's map ---------------------------------------------------------

#: Jendel's step map: no blending bands.
# Jendel's published map (the laboratory set), as a step function and blended.
LAB = DamageParameters.laboratory()
STEP_MAP = replace(LAB, jendel_velocity_band=1.0, jendel_pressure_band=1.0)
#: The default wear coefficients of the map's regions (seizure, then by slip velocity).
K1, K2, K3, K4 = (getattr(DamageParameters(), f"jendel_k{i}") for i in (1, 2, 3, 4))


def test_jendel_step_map_regions_at_their_boundaries():
    p = STEP_MAP
    below, above = 0.8 * H260 * (1 - 1e-9), 0.8 * H260 * (1 + 1e-9)
    assert jendel_wear_coefficient(above, 0.0, H260, params=p) == K1
    assert jendel_wear_coefficient(above, 5.0, H260, params=p) == K1
    assert jendel_wear_coefficient(below, 0.2, H260, params=p) == K2
    assert jendel_wear_coefficient(below, 0.2 + 1e-9, H260, params=p) == K3
    assert jendel_wear_coefficient(below, 0.7, H260, params=p) == K3
    assert jendel_wear_coefficient(below, 0.7 + 1e-9, H260, params=p) == K4


def test_jendel_blended_map_keeps_the_region_values_outside_the_bands():
    below = 0.8 * H260 / 1.1
    assert jendel_wear_coefficient(below, [0.0, 0.2 / 1.5, 0.2 * 1.5, 0.7 / 1.5, 0.7 * 1.5, 3.0],
                                   H260, params=LAB).tolist() == [K2, K2, K3, K3, K4, K4]
    assert jendel_wear_coefficient(0.8 * H260 * 1.1, [0.1, 0.4, 2.0], H260,
                                   params=LAB).tolist() == [K1] * 3


def test_jendel_blended_map_is_continuous_and_monotonic_between_regions():
    v = np.linspace(0.05, 1.5, 20001)
    k = jendel_wear_coefficient(1e9, v, H260, params=LAB)
    # On a 7e-5 m/s grid no step exceeds a thousandth of the step map's jump.
    assert np.max(np.abs(np.diff(k))) < 1e-3 * (K3 - K2)
    rising, falling = (v > 0.2 / 1.5) & (v < 0.2 * 1.5), (v > 0.7 / 1.5) & (v < 0.7 * 1.5)
    assert np.all(np.diff(k[rising]) > 0) and np.all(np.diff(k[falling]) < 0)
    # The boundary itself sits halfway between the two regions (smoothstep at 1/2).
    assert jendel_wear_coefficient(1e9, 0.2, H260, params=LAB) == pytest.approx(0.5 * (K2 + K3))
    p = np.linspace(0.6, 1.0, 20001) * H260
    kp = jendel_wear_coefficient(p, 0.35, H260, params=LAB)
    assert np.all(np.diff(kp) >= 0) and np.max(np.diff(kp)) < 1e-3 * (K1 - K3)
    assert jendel_wear_coefficient(0.8 * H260, 0.35, H260, params=LAB) == pytest.approx(
        0.5 * (K3 + K1))


def test_jendel_bands_must_keep_the_velocity_regions_apart():
    with pytest.raises(ValueError, match="jendel_velocity_band"):
        DamageParameters(jendel_velocity_band=2.0)      # 0.2 * 2 > 0.7 / 2
    with pytest.raises(ValueError, match="jendel_pressure_band"):
        DamageParameters(jendel_pressure_band=0.9)


def test_jendel_array_in_array_out_and_lubrication():
    k = jendel_wear_coefficient([1e9, 1e9, 3e9], [0.1, 0.35, 0.1], H260, lubrication="wet",
                                params=LAB)
    np.testing.assert_allclose(k, np.array([K2, K3, K1]) / 4)   # Jendel: wet rail 1/4 of dry
    assert jendel_wear_coefficient(1e9, 0.35, H260, "greased", params=LAB) == pytest.approx(
        K3 * DamageParameters().lubrication_greased)
    assert lubrication_factor("dry") == 1.0


def test_jendel_map_follows_the_parameters():
    params = replace(LAB, jendel_k3=30e-4, jendel_v2_m_per_s=1.0, jendel_velocity_band=1.0)
    assert jendel_wear_coefficient(1e9, 0.9, H260, params=params) == 30e-4
    blended = replace(LAB, jendel_v2_m_per_s=1.0, jendel_velocity_band=1.2)
    assert jendel_wear_coefficient(1e9, 0.8, H260, params=blended) == K3
    assert K4 < jendel_wear_coefficient(1e9, 1.0, H260, params=blended) < K3


def test_severe_region_needs_its_work_density_where_a_threshold_is_set():
    # The USFD twin-disc mild/severe transition, 10.4 N/mm^2 (Braghin et al., Wear 261, 2006).
    rolling = replace(LAB, severe_work_density_N_per_mm2=10.4)
    below, above = 0.8 * H260 / 1.1, 10.4e6
    # In the severe slip-velocity band: mild below the work-density band, severe above it,
    # halfway on the threshold (the slip-velocity band's smoothstep, 1/1.5 to 1.5 times).
    k = jendel_wear_coefficient(below, 0.35, H260, params=rolling,
                                work_density_Pa=[2e6, above / 1.5, above, above * 1.5, 60e6])
    assert k.tolist() == pytest.approx([K2, K2, 0.5 * (K2 + K3), K3, K3])
    # No work density given, or no threshold (Jendel's map): the slip velocity alone.
    assert jendel_wear_coefficient(below, 0.35, H260, params=rolling) == K3
    assert jendel_wear_coefficient(below, 0.35, H260, params=LAB, work_density_Pa=1e3) == K3
    # The other regions do not depend on it.
    assert jendel_wear_coefficient([below, below, 3e9], [0.05, 2.0, 0.05], H260, params=rolling,
                                   work_density_Pa=1e3).tolist() == [K2, K4, K1]
    with pytest.raises(ValueError, match="work_density_Pa"):
        jendel_wear_coefficient(below, 0.35, H260, params=rolling, work_density_Pa=-1.0)


def test_seizure_region_needs_its_work_density_where_a_threshold_is_set():
    # The USFD twin-disc severe/catastrophic transition, 77.2 N/mm^2 (Braghin et al.,
    # Wear 261, 2006), on Jendel's map otherwise (seizure at any slip velocity).
    rolling = replace(LAB, seizure_work_density_N_per_mm2=77.2)
    above = 77.2e6
    # Above 0.8 H at 0.1 m/s of slip (Jendel's mild velocity region): mild below the
    # work-density band, seizure above it, halfway on the threshold.
    k = jendel_wear_coefficient(3e9, 0.1, H260, params=rolling,
                                work_density_Pa=[10e6, above / 1.5, above, above * 1.5, 300e6])
    assert k.tolist() == pytest.approx([K2, K2, 0.5 * (K2 + K1), K1, K1])
    # In the severe velocity band the cell below the threshold keeps the severe region.
    assert jendel_wear_coefficient(3e9, 0.4, H260, params=rolling,
                                   work_density_Pa=20e6) == pytest.approx(K3)
    # No work density given, or no threshold (Jendel's map): pressure alone.
    assert jendel_wear_coefficient(3e9, 0.1, H260, params=rolling) == K1
    assert jendel_wear_coefficient(3e9, 0.1, H260, params=LAB, work_density_Pa=1e3) == K1
    # Below 0.8 H it changes nothing.
    assert jendel_wear_coefficient(1e9, [0.05, 0.4, 2.0], H260, params=rolling,
                                   work_density_Pa=1e3).tolist() == [K2, K3, K4]


# --- Archard --------------------------------------------------------------

def test_no_archard_wear_in_pure_rolling():
    w = archard_wear(patch(0.0, 0.0, 0.0), 20.0, H260)
    assert np.all(w.depth_per_strip_m == 0.0) and w.area_mm2 == 0.0


def test_archard_matches_cellwise_formula_and_skips_stick_cells():
    r = patch(2e-3, 1e-3, 0.3)
    assert 0 < r.slip_fraction < 1
    speed = 13.0
    s = np.hypot(r.slip_x, r.slip_y)
    # A slipping cell's traction is mu p, its frictional work per rolled distance mu p |s|.
    k = jendel_wear_coefficient(r.pressure, s * speed, H260,
                                work_density_Pa=r.mu * r.pressure * s)
    dz = np.where(r.slipping, k * r.pressure * s * r.dx[:, None] / H260, 0.0)
    w = archard_wear(r, speed, H260)
    np.testing.assert_allclose(w.depth_per_strip_m, dz.sum(axis=1), rtol=1e-12)
    assert w.area_mm2 == pytest.approx(dz.sum(axis=1).sum() * r.dy * 1e6, rel=1e-12)
    np.testing.assert_array_equal(w.strip_y_m, r.y[:, 0])
    assert w.basis == "per rail passage"


def test_archard_below_the_work_density_threshold_wears_at_the_mild_coefficient():
    r = patch(4e-3, 1e-3, 0.3)
    speed, s = 60.0, np.hypot(r.slip_x, r.slip_y)
    w = archard_wear(r, speed, H260)
    # At 60 m/s this patch slips in the severe band of slip velocity, at work densities
    # below the threshold's band (10.4 / 1.5 N/mm^2): it wears as on a map without the
    # severe region, less than on Jendel's.
    assert (s * speed)[r.slipping].max() > 0.3 and (r.mu * r.pressure * s).max() < 6.9e6
    mild = archard_wear(r, speed, H260, params=replace(DamageParameters(), jendel_k3=K2))
    np.testing.assert_allclose(w.depth_per_strip_m, mild.depth_per_strip_m, rtol=1e-12)
    assert w.area_mm2 < archard_wear(r, speed, H260, params=replace(
        DamageParameters(), severe_work_density_N_per_mm2=0.0)).area_mm2


def test_archard_depth_depends_on_speed_only_through_the_wear_map():
    # All slip velocities stay below 0.2 m/s at both speeds: the same k, the same depth.
    r = patch(1e-3, 0.0, 0.0)
    assert np.hypot(r.slip_x, r.slip_y).max() * 6.0 < 0.2
    np.testing.assert_allclose(archard_wear(r, 3.0, H260).depth_per_strip_m,
                               archard_wear(r, 6.0, H260).depth_per_strip_m, rtol=1e-14)


def test_archard_area_is_inversely_proportional_to_hardness():
    # Low load: the pressure stays below 0.8 H for both grades, so k is the same.
    r = patch(3e-3, 0.0, 0.0, N=2e4)
    soft = archard_wear(r, 10.0, 200 * BRINELL_TO_PA)
    hard = archard_wear(r, 10.0, 400 * BRINELL_TO_PA)
    assert soft.area_mm2 > 0
    assert soft.area_mm2 / hard.area_mm2 == pytest.approx(2.0, rel=1e-12)


def test_archard_pressure_above_0p8_hardness_wears_at_k1():
    r = patch(3e-3, 0.0, 0.0, N=2e4)
    p_max = r.pressure.max()
    soft = archard_wear(r, 10.0, 1.1 * p_max / 0.8, params=LAB)
    softer = archard_wear(r, 10.0, 0.9 * p_max / 0.8, params=LAB)
    # Jendel's map (seizure at any slip): some cells move into the seizure region, far more
    # than the 1.1/0.9 hardness ratio.
    assert softer.area_mm2 / soft.area_mm2 > 5.0


def test_archard_area_scales_with_lubrication_factor():
    r = patch()
    dry = archard_wear(r, 20.0, H260).area_mm2
    assert archard_wear(r, 20.0, H260, "wet").area_mm2 == pytest.approx(dry / 4, rel=1e-12)
    assert archard_wear(r, 20.0, H260, "greased").area_mm2 == pytest.approx(
        dry * DamageParameters().lubrication_greased, rel=1e-12)
    custom = DamageParameters(lubrication_greased=0.1)
    assert archard_wear(r, 20.0, H260, "greased", custom).area_mm2 == pytest.approx(
        dry / 10, rel=1e-12)


def test_archard_area_grows_with_creepage():
    # 5 m/s keeps every slip velocity below 0.2 m/s: one region of the map.
    areas = [archard_wear(patch(c, 0.5 * c), 5.0, H260).area_mm2
             for c in (5e-4, 1e-3, 2e-3, 4e-3, 8e-3)]
    assert np.all(np.diff(areas) > 0), areas


def test_wheel_wear_per_revolution_equals_rail_wear_with_wheel_hardness():
    r = patch()
    rail = archard_wear(r, 20.0, 300 * BRINELL_TO_PA)
    wheel = archard_wear(r, 20.0, 300 * BRINELL_TO_PA, body="wheel")
    np.testing.assert_array_equal(wheel.depth_per_strip_m, rail.depth_per_strip_m)
    assert wheel.basis == "per wheel revolution"


@SETTINGS
@given(xi=st.floats(-0.02, 0.02), eta=st.floats(-0.02, 0.02), phi=st.floats(-2.0, 2.0),
       speed=st.floats(1.0, 80.0), hb=st.floats(200.0, 400.0),
       lub=st.sampled_from(["dry", "wet", "greased"]))
def test_archard_wear_is_non_negative_and_integrates_to_the_area(xi, eta, phi, speed, hb, lub):
    r = fastsim(6e-3, 4e-3, 1e5, 0.3, xi, eta, phi, nx=10, ny=10)
    w = archard_wear(r, speed, hb * BRINELL_TO_PA, lub)
    assert np.all(w.depth_per_strip_m >= 0.0)
    width = np.diff(w.strip_y_m)
    np.testing.assert_allclose(width, w.strip_width_m, rtol=1e-9)
    assert np.sum(w.depth_per_strip_m) * w.strip_width_m * 1e6 == pytest.approx(
        w.area_mm2, rel=1e-12, abs=1e-300)


# --- USFD -----------------------------------------------------------------

def test_usfd_regime_values():
    np.testing.assert_allclose(usfd_wear_rate([0.0, 5.0, 10.0]), [0.0, 26.5, 53.0])
    np.testing.assert_allclose(usfd_wear_rate([10.4, 40.0, 77.2]), [55.0, 55.0, 55.0])
    assert usfd_wear_rate(100.0) == pytest.approx(61.9 * 100.0)


def test_usfd_regime_boundaries():
    # Mild meets severe almost continuously (5.3 * 10.4 = 55.1); the catastrophic
    # regime starts with a step to 61.9 * 77.2 = 4779.
    below, above = usfd_wear_rate([10.4 - 1e-9, 10.4 + 1e-9])
    assert above == pytest.approx(below, rel=0.015)
    below, above = usfd_wear_rate([77.2, 77.2 + 1e-9])
    assert below == 55.0 and above == pytest.approx(61.9 * 77.2)
    assert usfd_wear_rate(200.0) > usfd_wear_rate(100.0) > usfd_wear_rate(77.2)


def test_usfd_worn_area_from_rate_area_and_density():
    r = patch(3e-3, 1e-3)
    area_mm2 = math.pi * r.a * r.b * 1e6
    rate = usfd_wear_rate(patch_tgamma(r) / area_mm2)
    expected_mm2 = rate * area_mm2 * 1e-9 / 7850.0 * 1e6
    w = usfd_wear(r)
    assert w.area_mm2 == pytest.approx(expected_mm2, rel=1e-12)
    assert usfd_wear(r, body="wheel").area_mm2 == w.area_mm2


@pytest.mark.parametrize("spin", [False, True])
def test_usfd_depth_follows_strip_frictional_work(spin):
    # Strong spin turns the lateral traction across the patch, so the cell
    # work terms have both signs.
    r = patch(2e-3, 5e-4, 2.0)
    cell = np.abs(r.px * r.xi + r.py * r.eta)
    if spin:
        cell = cell + np.abs(r.phi * (r.x * r.py - r.y * r.px))
    work = np.sum(cell * r.cell_area, axis=1)
    w = usfd_wear(r, include_spin=spin)
    np.testing.assert_allclose(w.depth_per_strip_m / w.depth_per_strip_m.sum(),
                               work / work.sum(), rtol=1e-10)


def test_usfd_without_creepage_does_not_wear():
    w = usfd_wear(patch(0.0, 0.0, 0.0))
    assert w.area_mm2 == 0.0 and np.all(w.depth_per_strip_m == 0.0)


@SETTINGS
@given(xi=st.floats(-0.02, 0.02), eta=st.floats(-0.02, 0.02), phi=st.floats(-2.0, 2.0),
       spin=st.booleans())
def test_usfd_depth_is_non_negative_and_integrates_to_the_area(xi, eta, phi, spin):
    r = fastsim(6e-3, 4e-3, 1e5, 0.3, xi, eta, phi, nx=10, ny=10)
    w = usfd_wear(r, include_spin=spin)
    assert np.all(w.depth_per_strip_m >= 0.0)
    assert np.sum(w.depth_per_strip_m) * w.strip_width_m * 1e6 == pytest.approx(
        w.area_mm2, rel=1e-9, abs=1e-300)


# --- bad inputs -----------------------------------------------------------

@pytest.mark.parametrize("call, name", [
    (lambda: jendel_wear_coefficient(-1.0, 0.1, H260), "p_Pa"),
    (lambda: jendel_wear_coefficient(1e9, -0.1, H260), "v_slip_m_per_s"),
    (lambda: jendel_wear_coefficient(1e9, 0.1, 260.0), "hardness_Pa"),
    (lambda: jendel_wear_coefficient(1e9, 0.1, H260, "oily"), "lubrication"),
    (lambda: archard_wear(patch(), 0.0, H260), "speed_m_per_s"),
    (lambda: archard_wear(patch(), 20.0, float("nan")), "hardness_Pa"),
    (lambda: archard_wear(patch(), 20.0, H260, body="axle"), "body"),
    (lambda: archard_wear({"Fx": 1.0}, 20.0, H260), "patch"),
    (lambda: usfd_wear_rate(-1.0), "tgamma_over_area_N_per_mm2"),
    (lambda: tgamma("a", 0.0, 0.0, 0.0), "Fx"),
])
def test_bad_inputs_give_one_line_errors(call, name):
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    assert name in message and "\n" not in message
