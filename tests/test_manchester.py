"""The Manchester contact benchmark (Shackleton and Iwnicki, VSD 46, 2008), case A-2.2,
against CONTACT's published results (highfi.manchester: Kalker's exact theory as run by
CONTACT, examples/mbench_a22_*.ref_out of its open-source release)."""

from __future__ import annotations

import numpy as np
import pytest

from highfi.manchester import benchmark_geometry, manchester_benchmark, manchester_reference
from planner.cli import main


@pytest.fixture(scope="module")
def table():
    return manchester_benchmark()


def test_every_shift_of_the_benchmark(table):
    assert np.allclose(table.shift_mm, np.arange(21) * 0.5)
    assert np.allclose(table.yaw_rad, np.arange(21) * 1.2e-3)


def test_contact_angles_within_0_03_rad_at_every_shift(table):
    """The issue's criterion; measured at most 0.022 rad (6 mm, on the gauge corner)."""
    assert np.max(np.abs(table.contact_angle_rad - table.contact_contact_angle_rad)) < 0.03
    assert np.max(np.abs(table.other_contact_angle_rad
                         - table.contact_other_contact_angle_rad)) < 0.03


def test_rolling_radius_difference(table):
    """Within 0.2 mm at every shift (measured 0.18 mm at most: CONTACT's contact point
    leads the axle by up to 12 mm at 24 mrad of yaw, which our plane geometry omits)."""
    assert np.max(np.abs(table.delta_r_mm - table.contact_delta_r_mm)) < 0.2
    # The flange comes into contact between 6.0 and 6.5 mm in both.
    jump = table.set_index("shift_mm").delta_r_mm
    assert jump[6.0] < 6 and jump[6.5] > 15


@pytest.mark.parametrize("amplitude_mm", [3.0, 4.0])
def test_equivalent_conicity(amplitude_mm):
    """EN 15302's harmonic linearisation of CONTACT's rolling-radius difference (odd in
    the shift, interpolated between its 0.5 mm steps) against ours: within 5 %
    (measured 2.2 % at 3 mm: 0.186 against 0.182)."""
    flanging, other = manchester_reference()
    shift = flanging.shift_mm.to_numpy()
    delta_r = (flanging.wheel_z_mm - other.wheel_z_mm).to_numpy()
    shifts = np.concatenate([-shift[:0:-1], shift])
    radii = np.concatenate([-delta_r[:0:-1], delta_r])
    t = np.linspace(0.0, 2.0 * np.pi, 721)
    theirs = np.trapezoid(np.interp(amplitude_mm * np.sin(t), shifts, radii) * np.sin(t), t) / (
        2.0 * np.pi * amplitude_mm)
    ours = benchmark_geometry().equivalent_conicity(amplitude_mm)
    assert ours == pytest.approx(theirs, rel=0.05)


def test_contact_positions_beyond_the_tread_kink(table):
    """From 1 mm on, the contact points lie within 0.5 mm of CONTACT's on both
    wheels.  At 0 and 0.5 mm S1002 touches UIC60 at two candidate points that
    CONTACT merges into one patch (their reference point lies between)."""
    beyond = table[table.shift_mm >= 1.0]
    assert np.max(np.abs(beyond.wheel_y_mm - beyond.contact_wheel_y_mm)) < 0.5
    assert np.max(np.abs(beyond.other_wheel_y_mm - beyond.contact_other_wheel_y_mm)) < 0.5
    assert np.max(np.abs(beyond.rail_y_mm - beyond.contact_rail_y_mm)) < 0.5
    assert table.points.iloc[0] == 2


def test_creepages(table):
    """With the benchmark's pitch rate the creepages follow CONTACT's: lateral and spin
    within 5 %, longitudinal within 10 % (from 1 mm on)."""
    beyond = table[table.shift_mm >= 1.0]
    for ours, theirs, tolerance in (("eta", "contact_eta", 0.05),
                                    ("phi_per_m", "contact_phi_per_m", 0.05),
                                    ("xi", "contact_xi", 0.10)):
        np.testing.assert_allclose(beyond[ours], beyond[theirs], rtol=tolerance)


def test_normal_and_creep_forces(table):
    """Normal force within 2 % where one point carries the wheel (with the lateral creep
    force's vertical share: 15.4 kN on the flange at 6.5 mm for a 10 kN wheel); FASTSIM's
    creep forces against the exact theory within 5 % laterally, 15 % longitudinally."""
    single = table[(table.shift_mm >= 1.0) & (table.points == 1)]
    np.testing.assert_allclose(single.normal_force_N, single.contact_normal_force_N, rtol=0.02)
    np.testing.assert_allclose(single.Fy_N, single.contact_Fy_N, rtol=0.05)
    np.testing.assert_allclose(single.Fx_N, single.contact_Fx_N, rtol=0.15)


def test_cli_prints_the_benchmark(capsys):
    assert main(["contact", "--benchmark", "manchester"]) == 0
    out = capsys.readouterr().out
    assert "Manchester" in out and "CONTACT" in out
    assert len([line for line in out.splitlines() if line.strip().startswith("10.0")]) == 1
