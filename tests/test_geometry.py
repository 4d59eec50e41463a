"""Contact geometry: S1002 on UIC60 1:40, symmetry, an analytic cone, measured profiles."""

import math

import numpy as np
import pytest

from highfi.constants import (BACK_TO_BACK_MM, NOMINAL_WHEEL_RADIUS_M,
                              TAPE_CIRCLE_FROM_FLANGE_BACK_MM)
from highfi.geometry import FADE_GAP_MM, FIELDS, blend_rows, contact_geometry, contact_table
from highfi.profiles import Profile, measured, standard


@pytest.fixture(scope="module")
def s1002_uic60():
    return contact_geometry(standard("S1002"), standard("UIC60"))


def left_points(geometry, point=0):
    frame = geometry.to_frame()
    return frame[(frame.side == "left") & (frame.point == point)].set_index("lateral_shift_mm")


def test_table_columns_and_grid(s1002_uic60):
    frame = contact_table(standard("S1002"), standard("UIC60"), shifts_mm=np.arange(-5, 5.01, 0.1))
    for column in ("lateral_shift_mm", "side", "point", "contact_angle_rad", "rolling_radius_m",
                   "rail_contact_y_mm", "wheel_contact_y_mm", "curvature_wheel_per_m",
                   "curvature_rail_per_m", "gap_mm"):
        assert column in frame.columns
    assert set(frame.side) == {"left", "right"} and set(frame.point) <= {0, 1}
    assert np.allclose(np.diff(s1002_uic60.shifts_mm), 0.1)


def test_tread_contact_at_zero_shift(s1002_uic60):
    row = left_points(s1002_uic60).loc[0.0]
    assert row.gap_mm == 0
    assert abs(row.wheel_contact_y_mm) < 10  # near the tape circle
    assert row.rolling_radius_m == pytest.approx(NOMINAL_WHEEL_RADIUS_M, abs=1e-3)
    assert 0 < row.contact_angle_rad < 0.06  # about the 1:40 cone
    assert s1002_uic60.roll_rad[s1002_uic60.shifts_mm == 0][0] == pytest.approx(0, abs=1e-9)


def test_contact_angle_rises_to_flange_contact(s1002_uic60):
    angle = s1002_uic60.field("contact_angle_rad")[:, 0, :]  # left wheel, both points
    steepest = np.nanmax(angle, axis=1)
    shifts = s1002_uic60.shifts_mm
    at = {s: steepest[np.isclose(shifts, s)][0] for s in (0.0, 3.0, 6.0, 8.0)}
    assert at[0.0] < at[3.0] < at[6.0]
    assert at[8.0] > 0.8  # flange contact by about 8 mm
    first_flange = shifts[np.argmax(steepest > 0.8)]
    assert 5.0 <= first_flange <= 8.0
    # Towards the other side the left wheel stays on its tread.
    assert np.all(steepest[shifts < 0] < 0.1)


def test_second_point_found_in_the_flange_root(s1002_uic60):
    second = left_points(s1002_uic60, point=1)
    first = left_points(s1002_uic60, point=0).loc[second.index]
    assert len(second) > 0
    # The second point lies towards the flange, with a steeper contact angle.
    assert np.all(second.wheel_contact_y_mm < first.wheel_contact_y_mm - 2.0)
    assert np.all(second.contact_angle_rad > first.contact_angle_rad)
    # One of the two carries (zero gap), the other is within the elastic approach.
    gaps = np.vstack([first.gap_mm, second.gap_mm])
    assert np.all(gaps.min(axis=0) == 0) and np.all(gaps.max(axis=0) <= 0.1)


def test_left_right_mirror_symmetry(s1002_uic60):
    values = s1002_uic60.values
    mirrored = values[::-1, ::-1]  # shift -> -shift, left <-> right
    present = (values[..., 0] > 0) & (mirrored[..., 0] > 0)
    assert np.array_equal(values[..., 0] > 0, mirrored[..., 0] > 0)
    for index, name in enumerate(FIELDS[1:], start=1):
        np.testing.assert_allclose(values[..., index][present], mirrored[..., index][present],
                                   atol=1e-6, err_msg=name)
    np.testing.assert_allclose(s1002_uic60.roll_rad, -s1002_uic60.roll_rad[::-1], atol=1e-12)


def test_rolling_radius_difference_and_conicity(s1002_uic60):
    delta_r = s1002_uic60.rolling_radius_difference()
    shifts = s1002_uic60.shifts_mm
    np.testing.assert_allclose(delta_r, -delta_r[::-1], atol=1e-9)
    assert np.all(delta_r[shifts > 0.5] > 0)
    # The value itself is checked against the Manchester benchmark (test_manchester.py).
    with pytest.raises(ValueError, match="amplitude"):
        s1002_uic60.equivalent_conicity(50.0)


def test_cone_on_a_round_crown_has_the_analytic_conicity():
    # A 1:40 cone on the canted UIC60 touches the R300 crown where the slopes match.
    # The wheel contact moves with the shift y, plus the roll theta = delta_r / (2 l)
    # moves the tread by r0 theta and the rail contact by R theta, so
    # delta_r = 2 lam (y + (r0 + R) theta), i.e. lam_e = lam / (1 - lam (r0 + R) / l)
    # with l the half distance between the contact points.
    y = np.linspace(-69.0, 60.0, 1291)
    cone = Profile(y, -y / 40.0, "wheel", "cone 1:40")
    geometry = contact_geometry(cone, standard("UIC60"), shifts_mm=np.arange(-4, 4.001, 0.1))
    # The wheel's tape circle lies half the back-to-back distance plus 70 mm from the centre.
    tape_circle_mm = BACK_TO_BACK_MM / 2 + TAPE_CIRCLE_FROM_FLANGE_BACK_MM
    half_distance = tape_circle_mm + geometry.field("wheel_contact_y_mm")[40, 0, 0]  # zero shift
    r0_mm = NOMINAL_WHEEL_RADIUS_M * 1e3
    expected = (1 / 40) / (1 - (1 / 40) * (r0_mm + 300.0) / half_distance)
    assert geometry.equivalent_conicity(3.0) == pytest.approx(expected, rel=2e-3)
    positive = geometry.shifts_mm > 0.2
    slope = geometry.rolling_radius_difference()[positive] / geometry.shifts_mm[positive]
    assert np.ptp(slope) < 1e-3 * slope.mean()  # delta_r is linear in the shift
    rail_y = geometry.field("rail_contact_y_mm")[:, 0, 0]
    assert np.ptp(rail_y) < 0.5


def test_interpolation_between_grid_points(s1002_uic60):
    exact = s1002_uic60.interpolate(2.0)
    np.testing.assert_allclose(exact, s1002_uic60.values[s1002_uic60.shifts_mm == 2.0][0])
    between = s1002_uic60.interpolate(2.05)[0, 0]
    lo = s1002_uic60.values[np.isclose(s1002_uic60.shifts_mm, 2.0)][0, 0, 0]
    hi = s1002_uic60.values[np.isclose(s1002_uic60.shifts_mm, 2.1)][0, 0, 0]
    assert np.all((between >= np.minimum(lo, hi) - 1e-12) & (between <= np.maximum(lo, hi) + 1e-12))
    with pytest.raises(ValueError, match="outside"):
        s1002_uic60.interpolate(40.0)


@pytest.mark.parametrize("wheel_name", ["avg_wheel", "Car7216_0001r", "Car7358_0001r"])
def test_measured_profiles_give_continuous_tables(wheel_name):
    geometry = contact_geometry(measured(wheel_name), measured("avg_HR"))
    carrying = geometry.values[:, :, 0, :]
    assert np.all(carrying[..., 0] > 0)  # a contact on both sides at every shift
    assert np.all(np.isfinite(carrying[..., 1:]))
    radius = carrying[..., FIELDS.index("rolling_radius_m")]
    assert np.all(np.abs(radius - NOMINAL_WHEEL_RADIUS_M) < 0.03)
    # Flange contact is reached, and the angle stays below the flange's 80 degrees.
    angle = geometry.field("contact_angle_rad")
    assert 0.8 < np.nanmax(angle) < math.radians(80)


@pytest.mark.parametrize("wheel_name", ["S1002", "avg_wheel", "Car7216_0001r"])
@pytest.mark.parametrize("rail_name", ["UIC60", "avg_HR"])
def test_both_wheels_touch_their_rails_at_every_shift(wheel_name, rail_name):
    """Rigid contact: at every shift each side's lowest gap is zero, across the contact jumps.

    The roll is solved on the wheel points near the previous shift's contact
    and checked on all of them; the average wheel on UIC60 jumps 8 mm from
    the tread to the flange root between two shifts (-8.7 and -8.6 mm), where
    the check must find the new contact.
    """
    wheel = measured(wheel_name) if wheel_name != "S1002" else standard(wheel_name)
    rail = measured(rail_name) if rail_name != "UIC60" else standard(rail_name)
    geometry = contact_geometry(wheel, rail)
    gap = np.where(geometry.field("present") > 0, geometry.field("gap_mm"), np.inf)
    assert np.all(gap.min(axis=2) <= 1e-9)
    wheel_y = geometry.carrying_point("wheel_contact_y_mm")
    assert np.abs(np.diff(wheel_y, axis=0)).max() > 5.0  # a jump along the wheel is crossed


def test_tables_without_separation_samples_hold_the_same_points():
    """The separation samples serve the non-Hertzian patch alone; leaving them out
    changes nothing else, and that patch then asks for them."""
    from highfi.contact import contact_patch
    from highfi.geometry import SEPARATION_COLUMN

    wheel, rail = standard("S1002"), standard("UIC60")
    full = contact_geometry(wheel, rail)
    lean = contact_geometry(wheel, rail, separation=False)
    assert full.has_separation and not lean.has_separation
    assert lean.values.shape[-1] == len(FIELDS) == SEPARATION_COLUMN
    np.testing.assert_array_equal(lean.values, full.values[..., :len(FIELDS)])
    np.testing.assert_array_equal(lean.roll_rad, full.roll_rad)
    point = lean.interpolate(0.0)[0, 0]
    assert contact_patch(point, 50e3, 0.3, 0.0, -2e-3, 0.0)[1]["a_mm"] > 0
    with pytest.raises(ValueError, match="separation samples"):
        contact_patch(point, 50e3, 0.3, 0.0, -2e-3, 0.0, normal="non-hertzian")


def test_different_left_and_right_rails():
    worn_left = contact_geometry(standard("S1002"), (measured("avg_HR"), standard("UIC60")))
    assert worn_left.rail_names == ("avg_HR", "UIC60")
    assert np.all(worn_left.field("present")[:, :, 0] > 0)


def test_bad_inputs():
    wheel, rail = standard("S1002"), standard("UIC60")
    with pytest.raises(ValueError, match="expected a rail"):
        contact_geometry(wheel, wheel)
    with pytest.raises(ValueError, match="gauge_mm"):
        contact_geometry(wheel, rail, gauge_mm=-3)
    with pytest.raises(ValueError, match="unknown track parameter"):
        contact_geometry(wheel, rail, gage=1435)
    with pytest.raises(ValueError, match="uniform"):
        contact_geometry(wheel, rail, shifts_mm=[0.0, 0.3, 0.4])


def test_a_contact_jump_migrates_along_the_wheel_without_loading_a_leaving_point():
    """Tread and flange root at one grid shift, the flange flank alone at the next
    (the jump of a thin flange, S1002 at Sd 31 mm in R600-650).  Between them the
    root carries through, opening as the rows fade; the tread leaves in the first
    half and the flank comes in in the second, each FADE_GAP_MM above the root
    where they trade places, so neither carries load there; the carrying gap has
    no jump."""
    nf = len(FIELDS) + 2
    a, b = np.full((2, 2, nf), np.nan), np.full((2, 2, nf), np.nan)
    a[:, :, 0] = 0.0
    b[:, :, 0] = 0.0
    wheel_y, gap = FIELDS.index("wheel_contact_y_mm"), FIELDS.index("gap_mm")
    for row, point, y, g in ((a, 0, -21.0, 0.096), (a, 1, -31.3, 0.0), (b, 0, -39.9, 0.0)):
        row[0, point, 0], row[0, point, wheel_y], row[0, point, gap] = 1.0, y, g
    a[1], b[1] = a[0], a[0]
    out = np.empty_like(a)
    ts = np.linspace(0.0, 1.0, 2001)
    kept_gaps = []
    for t in ts:
        blend_rows(a, b, t, out)
        kept = {round(out[0, p, wheel_y], 1): out[0, p, gap] for p in range(2) if out[0, p, 0] > 0}
        fade = t * FADE_GAP_MM
        if t < 0.5:   # the tread, 0.096 mm above the root in its row, leaves
            assert kept == pytest.approx({-31.3: fade, -21.0: 0.096 + fade + 2 * fade})
        elif t > 0.5:   # the flank comes in, from FADE_GAP_MM above the root
            flank = (1.0 - t) * FADE_GAP_MM
            opened = 2 * (1.0 - t) * (FADE_GAP_MM + fade - flank)
            assert kept == pytest.approx({-31.3: fade, -39.9: flank + opened})
        kept_gaps.append(sorted(kept.values()))
    kept_gaps = np.array(kept_gaps)
    # The carrying point's gap has no jump; where the leaving and the coming point
    # trade places both stand more than the elastic approach of a second point
    # (0.1 mm, the table's max_gap) above it, so neither carries load.
    assert np.max(np.abs(np.diff(kept_gaps[:, 0]))) <= 5 * FADE_GAP_MM * (ts[1] - ts[0]) + 1e-12
    near = np.abs(ts - 0.5) < 0.01
    assert np.all(kept_gaps[near, 1] - kept_gaps[near, 0] > 0.1)


def test_a_tread_contact_sliding_past_the_match_tolerance_stays_one_point():
    """Flange-root contact in both rows and a tread contact that moves 2 mm along the
    wheel between them (a crown-worn head, passenger R428): the tread contact is one
    point sliding between its two positions, with its gap interpolated, not a point
    leaving and another arriving (which unloaded it in between)."""
    nf = len(FIELDS) + 2
    a, b = np.full((2, 2, nf), np.nan), np.full((2, 2, nf), np.nan)
    wheel_y, gap = FIELDS.index("wheel_contact_y_mm"), FIELDS.index("gap_mm")
    for row, ys, gaps in ((a, (-18.35, -28.98), (0.0627, 0.0)),
                          (b, (-20.35, -29.22), (0.0837, 0.0))):
        for point, (y, g) in enumerate(zip(ys, gaps)):
            row[:, point, 0], row[:, point, wheel_y], row[:, point, gap] = 1.0, y, g
    out = np.empty_like(a)
    for t in np.linspace(0.0, 1.0, 11):
        blend_rows(a, b, t, out)
        kept = sorted((out[0, p, wheel_y], out[0, p, gap]) for p in range(2))
        assert kept[0] == pytest.approx((-28.98 + t * (-29.22 + 28.98), 0.0))
        assert kept[1] == pytest.approx((-18.35 - 2.0 * t, 0.0627 + t * (0.0837 - 0.0627)))
