"""Smoothing a wear-depth distribution and removing it from a rail.

Tests of :mod:`highfi.profiles.wear_removal`.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi.constants import RAIL_INCLINATION_RAD
from highfi.geometry import contact_geometry, prepared_profile
from highfi.profiles import gauge_point_y_mm
from highfi.profiles import Profile, measured, remove_wear, smoothed_wear_depth, standard

SETTINGS = settings(derandomize=True, deadline=None, max_examples=40)
#: The simulator's depth grid (highfi.rail_damage.RAIL_GRID_MM).
GRID = np.arange(-60.0, 60.0001, 0.5)


@pytest.fixture(scope="module")
def uic60():
    """The rail the simulator's contact tables are built from (its depth's frame)."""
    return prepared_profile(standard("UIC60"), 0.1, RAIL_INCLINATION_RAD)


def plateau(y, depth, lo, hi, taper=1.0):
    """``depth`` on [lo, hi], falling to 0 over ``taper`` mm outside (a cosine ramp)."""
    outside = np.maximum(lo - y, 0.0) + np.maximum(y - hi, 0.0)
    ramp = 0.5 * (1.0 + np.cos(np.pi * np.clip(outside / taper, 0.0, 1.0)))
    return depth * ramp


def distance_to_polyline(points_y, points_z, y, z):
    """Shortest distance from each point to the polyline (y, z) [mm]."""
    ay, az, by, bz = y[:-1], z[:-1], y[1:], z[1:]
    dy, dz = by - ay, bz - az
    length2 = dy**2 + dz**2
    t = ((points_y[:, None] - ay) * dy + (points_z[:, None] - az) * dz) / length2
    t = np.clip(t, 0.0, 1.0)
    return np.min(np.hypot(points_y[:, None] - ay - t * dy, points_z[:, None] - az - t * dz),
                  axis=1)


def area_between(old, new):
    """Cross-section area between two rails on the same y grid (vertical strips) [mm^2]."""
    assert np.array_equal(old.y, new.y)
    return float(np.trapezoid(new.z - old.z, old.y))


def depth_integral(rail, y, depth):
    """Integral of the depth along the rail's surface, on the rail's own points [mm^2]."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(rail.y), np.diff(rail.z)))])
    return float(np.trapezoid(np.interp(rail.y, y, depth, left=0.0, right=0.0), s))


def sign_changes(z):
    """How often the surface's slope changes sign (1 for a head with a single top)."""
    signs = np.sign(np.diff(z))
    signs = signs[signs != 0]
    return int(np.count_nonzero(np.diff(signs)))


# --- removal: analytic cases ----------------------------------------------------

def test_uniform_depth_moves_a_circular_crown_to_the_concentric_circle():
    radius, d = 80.0, 0.7
    y = np.round(np.arange(-30.0, 30.0001, 0.1), 10)
    crown = Profile(y, radius - np.sqrt(radius**2 - y**2), "rail", "R80")
    worn = remove_wear(crown, GRID, np.full(GRID.size, d))
    np.testing.assert_array_equal(worn.y, crown.y)  # a rail on the grid keeps its points
    # The circle of radius R - d about the same centre, except near the ends, which
    # move d sin(angle) inwards: the grid points they leave keep the moved end's depth.
    reach = 30.0 - d * 30.0 / radius
    inside = np.abs(worn.y) < reach
    inner = radius - np.sqrt((radius - d) ** 2 - worn.y[inside] ** 2)
    np.testing.assert_allclose(worn.z[inside], inner, atol=2e-5)
    end_depth = radius - np.sqrt((radius - d) ** 2 - reach**2)
    np.testing.assert_allclose(worn.z[~inside], end_depth, atol=5e-4)
    assert np.all(worn.z >= crown.z)
    # The offset removes d L - d^2/2 per radian turned: the exact annulus sector.
    angle = 2.0 * math.asin(30.0 / radius)
    sector = 0.5 * angle * (radius**2 - (radius - d) ** 2)
    assert worn.metadata["worn_area_mm2"] == pytest.approx(sector, rel=1e-4)


@pytest.mark.parametrize("d", [0.05, 0.5, 2.0])
def test_uniform_depth_moves_the_uic60_head_by_the_depth_along_the_normal(uic60, d):
    depth = plateau(GRID, d, -60.0, 28.0)
    worn = remove_wear(uic60, GRID, depth)
    np.testing.assert_array_equal(worn.y, uic60.y)
    # Within the plateau every worn point lies d from the old surface, on the
    # crown, the gauge corner and the gauge face alike (the end of the face
    # moves d inwards: the grid points it leaves are filled at its depth).
    inside = (worn.y > uic60.y[0] + 1.05 * d + 0.1) & (worn.y < 27.0 - d)
    assert np.any(inside & (worn.z > 14.0))  # points on the gauge face are checked
    gap = distance_to_polyline(worn.y[inside], worn.z[inside], uic60.y, uic60.z)
    np.testing.assert_allclose(gap, d, atol=5e-4)
    # The top of rail is lowered by d and NOT re-zeroed.
    assert worn.z.min() == pytest.approx(uic60.z.min() + d, abs=1e-4)
    # The gauge face moves d towards the field side (it is steep, 1:40 in track).
    assert worn.metadata["gauge_point_shift_mm"] == pytest.approx(
        gauge_point_y_mm(worn, 14.0) - gauge_point_y_mm(uic60, 14.0), abs=1e-12)
    assert worn.metadata["gauge_point_shift_mm"] == pytest.approx(d, rel=0.15)


def test_uniform_depth_over_the_whole_profile_removes_the_offset_area(uic60):
    """A normal offset by d removes d L - d^2 Theta / 2 (Theta: the angle the surface turns)."""
    angle = np.unwrap(np.arctan2(np.diff(uic60.z), np.diff(uic60.y)))
    turned = angle[-1] - angle[0]
    length = float(np.sum(np.hypot(np.diff(uic60.y), np.diff(uic60.z))))
    for d in (0.2, 1.0, 3.0):
        worn = remove_wear(uic60, GRID, np.full(GRID.size, d))
        assert worn.metadata["worn_area_mm2"] == pytest.approx(d * length - 0.5 * d**2 * turned,
                                                               rel=1e-4)
        assert worn.metadata["wear_step"]["depth_integral_mm2"] == pytest.approx(d * length,
                                                                                 rel=1e-6)
        # The worn rail keeps its extent and its single top: no loops, no lips.
        np.testing.assert_array_equal(worn.y, uic60.y)
        assert sign_changes(worn.z) == 1


@pytest.mark.parametrize("d", [0.01, 0.1, 0.3])
def test_removed_area_equals_the_integral_of_the_depth(uic60, d):
    depth = plateau(GRID, d, -41.0, 27.0, taper=3.0)
    worn = remove_wear(uic60, GRID, depth)
    integral = depth_integral(uic60, GRID, depth)
    assert area_between(uic60, worn) == pytest.approx(integral, rel=0.01)
    assert worn.metadata["worn_area_mm2"] == pytest.approx(integral, rel=0.01)
    assert worn.metadata["wear_step"]["depth_integral_mm2"] == pytest.approx(integral, rel=1e-3)


@pytest.mark.parametrize("centre, amplitude, sigma", [(0.0, 0.5, 6.0), (-20.0, 1.0, 4.0),
                                                      (12.0, 0.2, 2.0), (-34.0, 0.1, 2.5)])
def test_a_gaussian_depth_bump_removes_the_area_of_the_bump(uic60, centre, amplitude, sigma):
    depth = amplitude * np.exp(-0.5 * ((GRID - centre) / sigma) ** 2)
    worn = remove_wear(uic60, GRID, depth)
    bump = amplitude * sigma * math.sqrt(2.0 * math.pi)
    # Along the surface the bump is longer than its lateral width by
    # sqrt(1 + slope^2) = 1 / cos(contact angle): a few per cent on the gauge corner.
    stretch = np.sqrt(1.0 + np.interp(GRID, uic60.y, uic60.slope()) ** 2)
    along_surface = float(np.trapezoid(depth * stretch, GRID))
    assert depth_integral(uic60, GRID, depth) == pytest.approx(along_surface, rel=1e-3)
    assert area_between(uic60, worn) == pytest.approx(along_surface, rel=0.01)
    if abs(centre) <= 20.0:  # on the crown, the bump's own area
        assert area_between(uic60, worn) == pytest.approx(bump, rel=0.01)
    assert worn.metadata["wear_step"]["depth_max_mm"] == pytest.approx(amplitude, rel=1e-3)
    # Far from the bump nothing changes (to rounding).
    far = np.abs(worn.y - centre) > 8.0 * sigma
    np.testing.assert_allclose(worn.z[far], uic60.z[far], rtol=0.0, atol=1e-12)


def test_zero_depth_returns_the_same_coordinates(uic60):
    for rail in (uic60, standard("UIC60"), measured("avg_HR")):
        for depth in (np.zeros(GRID.size), np.where(GRID > 50.0, 1.0, 0.0)):
            worn = remove_wear(rail, GRID, depth)
            np.testing.assert_array_equal(worn.y, rail.y)
            np.testing.assert_array_equal(worn.z, rail.z)
            assert worn.metadata["worn_area_mm2"] == 0.0
            assert worn.metadata["wear_steps"] == 1
            assert worn.inclination_rad == rail.inclination_rad


def test_a_tiny_depth_keeps_the_grid_and_changes_the_surface_by_as_little(uic60):
    worn = remove_wear(uic60, GRID, np.full(GRID.size, 1e-6))
    np.testing.assert_array_equal(worn.y, uic60.y)
    assert np.all(worn.z >= uic60.z)
    # 1e-6 along the normal is at most 1e-6 * |slope| at a fixed y (40 on the gauge face).
    assert np.max(worn.z - uic60.z) < 1e-6 * (1.0 + np.abs(uic60.slope()).max())


def test_a_raw_rail_is_worn_on_its_facing_surface_grid():
    raw = standard("UIC60")
    worn = remove_wear(raw, GRID, plateau(GRID, 0.2, -40.0, 25.0))
    assert np.all(np.diff(worn.y) > 0)
    np.testing.assert_allclose(np.diff(worn.y), 0.1, atol=1e-9)
    assert np.all(np.abs(worn.y / 0.1 - np.rint(worn.y / 0.1)) < 1e-9)
    assert worn.z.min() == pytest.approx(0.2, abs=1e-3)
    assert worn.metadata["worn_area_mm2"] == pytest.approx(
        depth_integral(raw, GRID, plateau(GRID, 0.2, -40.0, 25.0)), rel=0.01)


def smooth_depths(max_amplitude):
    """Sums of up to three Gaussian bumps across the head of the UIC60."""
    bump = st.tuples(st.floats(0.0, max_amplitude), st.floats(-42.0, 28.0), st.floats(1.5, 10.0))
    return st.lists(bump, min_size=1, max_size=3).map(
        lambda bumps: sum(a * np.exp(-0.5 * ((GRID - c) / s) ** 2) for a, c, s in bumps))


@SETTINGS
@given(depth=smooth_depths(1.0))
def test_material_is_only_removed(uic60, depth):
    worn = remove_wear(uic60, GRID, depth)
    np.testing.assert_array_equal(worn.y, uic60.y)
    assert np.all(np.diff(worn.y) > 0)
    assert np.all(worn.z >= uic60.z)
    # No point moves further from the old surface than the largest depth.
    gap = distance_to_polyline(worn.y, worn.z, uic60.y, uic60.z)
    assert gap.max() <= depth.max() + 1e-6
    assert worn.metadata["worn_area_mm2"] >= 0.0


@SETTINGS
@given(depth=smooth_depths(0.15))
def test_the_area_identity_holds_for_any_smooth_small_depth(uic60, depth):
    worn = remove_wear(uic60, GRID, depth)
    integral = worn.metadata["wear_step"]["depth_integral_mm2"]
    assert worn.metadata["worn_area_mm2"] == pytest.approx(integral, rel=0.01, abs=1e-9)


@pytest.mark.parametrize("d", [1.0, 3.0])
def test_no_loops_or_lips_for_depths_of_a_few_mm(d):
    for rail in (prepared_profile(standard("UIC60"), 0.1, RAIL_INCLINATION_RAD),
                 prepared_profile(measured("avg_HR"), 0.1, RAIL_INCLINATION_RAD)):
        worn = remove_wear(rail, GRID, np.full(GRID.size, d))
        assert np.all(np.diff(worn.y) > 0)
        assert sign_changes(worn.z) == sign_changes(rail.z) == 1
        # The surface stays as smooth as it was: no spike, no step.
        assert np.abs(np.diff(worn.z)).max() <= np.abs(np.diff(rail.z)).max() + 1e-6


# --- metadata, frame and level ---------------------------------------------------

def test_steps_accumulate_in_the_metadata(uic60):
    first_depth = plateau(GRID, 0.1, -30.0, 10.0, taper=4.0)
    second_depth = plateau(GRID, 0.2, -20.0, 20.0, taper=4.0)
    first = remove_wear(uic60, GRID, first_depth)
    second = remove_wear(first, GRID, second_depth)
    at_once = remove_wear(uic60, GRID, first_depth + second_depth)
    meta = second.metadata
    assert meta["wear_steps"] == 2
    assert meta["worn_area_mm2"] == pytest.approx(
        first.metadata["worn_area_mm2"] + meta["wear_step"]["area_mm2"])
    assert meta["worn_area_mm2"] == pytest.approx(at_once.metadata["worn_area_mm2"], rel=2e-3)
    np.testing.assert_allclose(meta["wear_depth_mm"]["depth_mm"], first_depth + second_depth)
    assert meta["wear_depth_max_mm"] == pytest.approx(np.max(first_depth + second_depth))
    assert meta["gauge_point_shift_mm"] == pytest.approx(
        gauge_point_y_mm(second, 14.0) - gauge_point_y_mm(uic60, 14.0), abs=1e-12)
    # Two steps make the same rail as one of their sum (normal offsets add).
    np.testing.assert_allclose(second.z, at_once.z, atol=2e-3)
    # The input keeps its metadata; the resampling record is passed on.
    assert "worn_area_mm2" not in uic60.metadata
    assert meta["resampling"] == uic60.metadata["resampling"]
    assert not meta["wear_depth_mm"]["depth_mm"].flags.writeable


def test_depth_distributions_on_different_grids_add_on_their_union(uic60):
    coarse = np.arange(-50.0, 50.001, 1.0)
    first = remove_wear(uic60, coarse, plateau(coarse, 0.1, -10.0, 10.0, taper=5.0))
    second = remove_wear(first, GRID, plateau(GRID, 0.1, -10.0, 10.0, taper=5.0))
    grid = second.metadata["wear_depth_mm"]["y_mm"]
    np.testing.assert_array_equal(grid, np.union1d(coarse, GRID))
    assert second.metadata["wear_depth_max_mm"] == pytest.approx(0.2)


def test_the_contact_point_coordinate_is_the_prepared_rails_y(uic60):
    """rail_contact_y_mm is y of prepared_profile(rail, 0.1, 1:40): the contact angle of
    every point, tread to flange, is -atan of that rail's slope there."""
    table = contact_geometry(standard("S1002"), standard("UIC60"))
    present = table.field("present") > 0
    u = table.field("rail_contact_y_mm")[present]
    angle = table.field("contact_angle_rad")[present]
    assert angle.max() > 1.0  # flange contact on the gauge face is included
    np.testing.assert_allclose(-np.arctan(np.interp(u, uic60.y, uic60.slope())), angle,
                               atol=1e-9)
    # The file of the shipped UIC60 already carries 1:40: same y as the file.
    assert uic60.y[0] == pytest.approx(standard("UIC60").y.min(), abs=0.01)
    # An upright frame would not match.
    upright = prepared_profile(standard("UIC60").inclined(0.0), 0.1)
    mismatch = np.abs(-np.arctan(np.interp(u, upright.y, upright.slope())) - angle)
    assert mismatch.max() > 0.02


def test_the_worn_rail_is_not_relevelled_and_its_vertical_wear_tilts_the_wheelset(uic60):
    d = 0.6
    worn = remove_wear(uic60, GRID, np.full(GRID.size, d))
    assert prepared_profile(worn, 0.1, RAIL_INCLINATION_RAD) is worn  # used as it is
    assert worn.z.min() == pytest.approx(uic60.z.min() + d, abs=1e-4)
    shifts = np.arange(-2.0, 2.0001, 0.1)
    wheel = standard("S1002")
    # Both rails worn alike: the wheelset just sits lower; re-zeroing changes nothing.
    both = contact_geometry(wheel, worn, shifts_mm=shifts)
    both_zeroed = contact_geometry(wheel, replace(worn, z=worn.z - worn.z.min()),
                                   shifts_mm=shifts)
    np.testing.assert_allclose(both.roll_rad, both_zeroed.roll_rad, atol=1e-12)
    # Only the left rail worn: the wheelset rolls by about -d / 1500 mm towards it,
    # which re-zeroing the worn rail would hide.
    left = contact_geometry(wheel, (worn, uic60), shifts_mm=shifts)
    left_zeroed = contact_geometry(wheel, (replace(worn, z=worn.z - worn.z.min()), uic60),
                                   shifts_mm=shifts)
    assert left.interpolate_roll(0.0) == pytest.approx(-d / 1500.0, rel=0.05)
    assert abs(left_zeroed.interpolate_roll(0.0)) < 0.1 * d / 1500.0


# --- smoothing ---------------------------------------------------------------------

@st.composite
def distributions(draw):
    n = draw(st.integers(2, 60))
    steps = np.array(draw(st.lists(st.floats(0.05, 3.0), min_size=n - 1, max_size=n - 1)))
    y = draw(st.floats(-60.0, 0.0)) + np.concatenate([[0.0], np.cumsum(steps)])
    depth = np.array(draw(st.lists(st.floats(0.0, 5.0), min_size=n, max_size=n)))
    return y, depth


@SETTINGS
@given(data=distributions(), length=st.floats(0.0, 30.0),
       kernel=st.sampled_from(["moving_average", "gaussian"]))
def test_smoothing_conserves_the_area_and_stays_non_negative(data, length, kernel):
    y, depth = data
    smooth = smoothed_wear_depth(y, depth, length, kernel)
    assert smooth.shape == depth.shape
    assert np.all(smooth >= 0.0)
    assert np.trapezoid(smooth, y) == pytest.approx(np.trapezoid(depth, y), rel=1e-12,
                                                    abs=1e-12)


def test_smoothing_is_a_moving_average_away_from_the_ends():
    y = np.arange(-20.0, 20.001, 0.5)
    depth = np.where(np.abs(y) <= 5.0, 1.0, 0.0) + 0.01 * y + 0.3
    smooth = smoothed_wear_depth(y, depth, 2.0)
    # Width 2 mm on a 0.5 mm grid: the samples at -1, -0.5, 0, 0.5, 1 mm weigh 1/8, 1/4,
    # 1/4, 1/4, 1/8 (the end cells half inside the window).
    weights = np.array([0.125, 0.25, 0.25, 0.25, 0.125])
    expected = np.convolve(depth, weights, mode="same")
    np.testing.assert_allclose(smooth[4:-4], expected[4:-4], atol=1e-12)
    # A linear depth stays linear and a constant constant, away from the ends.
    linear = smoothed_wear_depth(y, 0.01 * y + 0.3, 3.0)
    np.testing.assert_allclose(linear[6:-6], 0.01 * y[6:-6] + 0.3, atol=1e-12)
    flat = smoothed_wear_depth(y, np.full(y.size, 0.2), 4.0)
    np.testing.assert_allclose(flat[8:-8], 0.2, atol=1e-12)


def test_gaussian_smoothing_has_the_moving_averages_variance():
    y = np.arange(-30.0, 30.001, 0.1)
    spike = np.where(np.abs(y) < 0.05, 1.0, 0.0)
    for length in (3.0, 6.0):
        for kernel in ("moving_average", "gaussian"):
            smooth = smoothed_wear_depth(y, spike, length, kernel)
            mass = np.trapezoid(smooth, y)
            variance = np.trapezoid(smooth * y**2, y) / mass
            assert variance == pytest.approx(length**2 / 12.0, rel=0.02)


def test_smoothing_over_zero_length_returns_the_depth():
    y = np.linspace(0.0, 10.0, 11)
    depth = np.linspace(0.0, 1.0, 11) ** 2
    np.testing.assert_array_equal(smoothed_wear_depth(y, depth, 0.0), depth)


def test_smoothed_wear_removes_the_same_area(uic60):
    depth = np.where(np.abs(GRID + 5.0) <= 3.0, 0.1, 0.0)
    smooth = smoothed_wear_depth(GRID, depth, 4.0)
    raw_area = remove_wear(uic60, GRID, depth).metadata["worn_area_mm2"]
    smooth_area = remove_wear(uic60, GRID, smooth).metadata["worn_area_mm2"]
    assert smooth_area == pytest.approx(raw_area, rel=2e-3)


# --- bad input -----------------------------------------------------------------------

BAD_DEPTHS = [
    (GRID, np.full(GRID.size, -0.1), "depth_mm must be >= 0"),
    (GRID, np.where(GRID == 0.0, np.nan, 0.1), "finite"),
    (GRID, np.where(GRID == 0.0, np.inf, 0.1), "finite"),
    (GRID, np.zeros(GRID.size - 1), "equal length"),
    (GRID[::-1], np.zeros(GRID.size), "strictly increasing"),
    (np.zeros(GRID.size), np.zeros(GRID.size), "strictly increasing"),
    (GRID[:1], np.zeros(1), "at least 2 points"),
    (GRID.reshape(-1, 1), np.zeros((GRID.size, 1)), "1-D"),
    (["a", "b"], [0.0, 0.1], "arrays of numbers"),
]


def one_line(excinfo):
    message = str(excinfo.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize("y, depth, match", BAD_DEPTHS)
def test_bad_depths_are_rejected_in_one_line(uic60, y, depth, match):
    with pytest.raises(ValueError, match=match) as excinfo:
        remove_wear(uic60, y, depth)
    assert one_line(excinfo).startswith("remove_wear: ")
    with pytest.raises(ValueError, match=match) as excinfo:
        smoothed_wear_depth(y, depth, 2.0)
    assert one_line(excinfo).startswith("smoothed_wear_depth: ")


@pytest.mark.parametrize("kwargs, match", [
    ({"rail": "wheel"}, "is a wheel, not a rail"),
    ({"rail": "list"}, "must be a Profile"),
    ({"depth": 25.0}, "below 20 mm"),
    ({"step_mm": 0.0}, "step_mm must be positive"),
    ({"step_mm": float("nan")}, "step_mm must be positive"),
    ({"inclination_rad": 0.0}, "frame of inclination"),
])
def test_bad_removal_arguments_are_rejected_in_one_line(uic60, kwargs, match):
    rail = {"wheel": standard("S1002"), "list": [1, 2]}.get(kwargs.pop("rail", None), uic60)
    depth = np.full(GRID.size, kwargs.pop("depth", 0.1))
    with pytest.raises(ValueError, match=match) as excinfo:
        remove_wear(rail, GRID, depth, **kwargs)
    assert one_line(excinfo).startswith("remove_wear: ")


@pytest.mark.parametrize("length, kernel, match", [
    (-1.0, "moving_average", "length_mm"), (float("nan"), "gaussian", "length_mm"),
    ("3", "gaussian", "length_mm"), (2.0, "triangle", "kernel must be one of"),
])
def test_bad_smoothing_arguments_are_rejected_in_one_line(length, kernel, match):
    with pytest.raises(ValueError, match=match) as excinfo:
        smoothed_wear_depth(GRID, np.zeros(GRID.size), length, kernel)
    assert one_line(excinfo).startswith("smoothed_wear_depth: ")


def test_the_inclination_guard_accepts_the_simulators_frame(uic60):
    worn = remove_wear(uic60, GRID, np.full(GRID.size, 0.1), inclination_rad=RAIL_INCLINATION_RAD)
    assert worn.metadata["wear_steps"] == 1
