"""Tests for highfi.profiles.flange: flange dimensions (EN 15313, EN 13715) and thin flanges.

Coordinates are the package's wheel coordinates (highfi.profiles.profile): ``y``
lateral in mm towards the field side, the tape circle at ``y = 0`` and the
flange back at ``y = -70`` mm; ``z`` in mm positive downward, which for a wheel
means a larger radius: the steel of the wheel lies at smaller ``z`` than its
surface, towards the axle.  Removing material therefore can only LOWER ``z``
(``worn z <= original z`` at every ``y``), and moving the flange face towards
the flange back moves its points to more negative ``y``.
"""

from functools import cache
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi import profiles as P
from highfi.constants import TAPE_CIRCLE_FROM_FLANGE_BACK_MM
from highfi.profiles import flange
from highfi.profiles.smoothing import facing_surface

DATA = Path(str(files("highfi") / "data" / "profiles"))
MEASURED_WHEELS = ["avg_wheel", "Car7216_0001r", "Car7358_0001r"]
WHEELS = ["S1002", *MEASURED_WHEELS]

#: The (Sd, Sh, qR) triple [mm] in the header of all three shipped MiniProf wheel files.
HEADER_TRIPLE = (32.58, 37.11, 14.71)
#: Agreement expected between a MiniProf header and the dimensions measured on the
#: file's own points [mm]: a few point spacings of the face (0.2-0.3 mm apart, face
#: slope about 3:1 at 10 mm height) plus MiniProf's rounding to 0.01 mm.
HEADER_TOLERANCE_MM = 0.1
#: Flange dimensions of the shipped measured wheels [mm], as measured on their points
#: (regression values; the raw-file test below checks them independently).
MEASURED_DIMENSIONS = {
    "avg_wheel": (30.14, 28.03, 8.08),
    "Car7216_0001r": (33.06, 27.72, 11.69),
    "Car7358_0001r": (31.76, 26.86, 9.32),
}


@cache
def wheel(name: str) -> P.Profile:
    return P.standard(name) if name == "S1002" else P.measured(name)


def dimensions(profile):
    dims = P.flange_dimensions(profile)
    return dims["flange_thickness_mm"], dims["flange_height_mm"], dims["qr_mm"]


def synthetic_wheel(name, flange_height_mm=30.0, flange_width_mm=8.0, flange_y_mm=-45.0):
    """A 1:40 cone with a Gaussian flange at flange_y_mm (no flange for height 0)."""
    y = np.linspace(-70.0, 60.0, 1301)
    z = -y / 40.0 + flange_height_mm * np.exp(-(((y - flange_y_mm) / flange_width_mm) ** 2))
    return P.Profile(y, z, "wheel", name)


def surface(profile, step_mm=0.01):
    """The wheel surface seen from the rail (largest z per y) on the grid k * step_mm."""
    y, z = facing_surface(profile.y, profile.z, step_mm, keep_min=False)
    return dict(zip(np.round(y / step_mm).astype(int), z))


def first_crossing(x, h, start, level):
    """x where h first reaches level after index start (linear interpolation)."""
    for i in range(start, len(h) - 1):
        if (h[i] - level) * (h[i + 1] - level) <= 0 and h[i] != h[i + 1]:
            return x[i] + (level - h[i]) / (h[i + 1] - h[i]) * (x[i + 1] - x[i])
    raise AssertionError(f"no crossing of {level}")


def envelope_at(profile, query):
    """Largest z of the profile's polyline at each query y (nan outside it)."""
    ya, yb = profile.y[:-1], profile.y[1:]
    za, zb = profile.z[:-1], profile.z[1:]
    q = np.asarray(query)[:, None]
    covers = (np.minimum(ya, yb) <= q) & (q <= np.maximum(ya, yb)) & (ya != yb)
    t = (q - ya) / np.where(ya != yb, yb - ya, 1.0)
    values = np.where(covers, za + t * (zb - za), -np.inf).max(axis=1)
    return np.where(np.isfinite(values), values, np.nan)


def numeric_rows(path):
    """The leading two numbers of the data rows of a profile file (header lines skipped)."""
    rows = []
    for line in path.read_text(encoding="latin-1").splitlines():
        if "Sd/Sh/qR" in line:
            continue
        parts = line.replace("\t", " ").split()
        try:
            rows.append([float(parts[0]), float(parts[1])])
        except (IndexError, ValueError):
            continue
    return np.array(rows)


# --------------------------------------------------------------------------
# flange_dimensions
# --------------------------------------------------------------------------


def test_s1002_nominal_dimensions_match_en13715():
    # EN 13715:2020, profile S1002: flange thickness Sd = 32.5 mm (at 10 mm above the
    # tape circle, from the flange back 70 mm away), flange height Sh = 28 mm, and
    # qR = 10.8 mm, the nominal flange slope dimension quoted for the new S1002.
    sd, sh, qr = dimensions(wheel("S1002"))
    assert sd == pytest.approx(32.5, abs=0.01)
    assert sh == pytest.approx(28.0, abs=0.01)
    assert qr == pytest.approx(10.8, abs=0.05)


def test_s1002_file_places_the_flange_back_at_minus_70_mm():
    # The S1002 file's first row, commented out, is the top of the flange back
    # (y = 70 mm, mirrored to -70 mm); the data start 0.39 mm inside it.  Sd is
    # measured from that plane, as from MiniProf's X = 0 reference.
    text = (DATA / "MBench_S1002_v3.prw").read_text()
    assert "!7.0000000E+01\t9.5192593E+00" in text
    first_y = -TAPE_CIRCLE_FROM_FLANGE_BACK_MM + 0.387
    assert wheel("S1002").y.min() == pytest.approx(first_y, abs=1e-3)


@pytest.mark.parametrize("name", ["Car7216_0001r", "Car7358_0001r"])
def test_measured_flange_back_faces_lie_on_the_minus_70_mm_plane(name):
    # These two files measure the flange back face itself: below the rounding into the
    # flange top it lies within 0.2 mm of X = 0 (y = -70 mm) over 28 mm of height; that
    # plane is the reference Sd is measured from.
    profile = wheel(name)
    back = (profile.y < -65.0) & (profile.z > -20.0) & (profile.z < 8.0)
    assert back.sum() > 70
    assert np.all(np.abs(profile.y[back] + TAPE_CIRCLE_FROM_FLANGE_BACK_MM) < 0.2)


def test_s1002_dimensions_from_the_raw_simpack_rows():
    # Independent of the readers: the file's y is measured from the tape circle towards
    # the flange (mirror.y = 1), so Sd = 70 - y at the face point 10 mm above z(y=0).
    rows = numeric_rows(DATA / "MBench_S1002_v3.prw")
    rows = rows[np.argsort(rows[:, 0])]
    y_file, z = rows[:, 0], rows[:, 1]
    height = z - np.interp(0.0, y_file, z)
    tip = int(np.argmax(height))
    # the face runs from the tip towards y_file = 0: walk down in y_file
    face_y, face_h = y_file[: tip + 1][::-1], height[: tip + 1][::-1]
    sd = TAPE_CIRCLE_FROM_FLANGE_BACK_MM - first_crossing(face_y, face_h, 0, 10.0)
    assert dimensions(wheel("S1002"))[0] == pytest.approx(sd, abs=1e-6)
    assert dimensions(wheel("S1002"))[1] == pytest.approx(height[tip], abs=1e-9)


@pytest.mark.parametrize("name", MEASURED_WHEELS)
def test_measured_dimensions_from_the_raw_miniprof_rows(name):
    # Independent of the readers: MiniProf's X is measured from the flange back, so
    # Sd = X at the face point 10 mm above the tread at X = 70 mm.
    rows = numeric_rows(DATA / f"{name}.whl")
    x, height = rows[:, 0], rows[:, 1]
    tread = (x > 60.0) & (x < 80.0)
    order = np.argsort(x[tread])
    height = height - np.interp(TAPE_CIRCLE_FROM_FLANGE_BACK_MM, x[tread][order],
                                height[tread][order])
    tip = int(np.argmax(np.where(x < TAPE_CIRCLE_FROM_FLANGE_BACK_MM, height, -np.inf)))
    sd = first_crossing(x, height, tip, 10.0)
    sh = height[tip]
    qr = sd - first_crossing(x, height, tip, sh - 2.0)
    assert dimensions(wheel(name)) == pytest.approx((sd, sh, qr), abs=1e-6)
    assert dimensions(wheel(name)) == pytest.approx(MEASURED_DIMENSIONS[name], abs=0.006)


@pytest.mark.parametrize("name", MEASURED_WHEELS)
def test_miniprof_headers_hold_one_template_triple_not_the_wheels_own(name):
    # The headers of all three files hold the same "32.58 37.11 14.71 (Sd/Sh/qR)",
    # although the files are three different wheels from two MiniProf versions (a
    # 1994 "MINIPROF 101" header and "MINIPROF 2020" ones) and their points give
    # different flanges.  The triple is not any of these wheels': their flange tips are
    # 26.9-28.0 mm above the tape circle, not 37.11 mm (which would also exceed the
    # 36 mm in-service maximum of EN 15313), and the Sd measured on the points differs
    # from 32.58 by -2.44 (avg_wheel), +0.48 (Car7216) and -0.82 mm (Car7358), beyond
    # HEADER_TOLERANCE_MM.  The values were most likely carried over from a template
    # file; use flange_dimensions, not the header.  If real headers are ever
    # shipped, this test should turn into an agreement within HEADER_TOLERANCE_MM.
    profile = wheel(name)
    header = tuple(profile.metadata[key] for key in ("flange_thickness_mm",
                                                     "flange_height_mm", "qr_mm"))
    assert header == HEADER_TRIPLE
    sd, sh, qr = dimensions(profile)
    assert abs(sd - header[0]) > HEADER_TOLERANCE_MM
    assert header[1] - sh > 9.0
    assert abs(qr - header[2]) > 2.0


def test_dimensions_ignore_the_wheels_inclination_and_origin():
    s1002 = wheel("S1002")
    expected = dimensions(s1002)
    assert dimensions(s1002.inclined(0.02)) == pytest.approx(expected, abs=1e-6)
    lifted = P.Profile(s1002.y, s1002.z + 3.0, "wheel", "lifted")
    assert dimensions(lifted) == pytest.approx(expected, abs=1e-9)


def test_flange_dimensions_reject_a_rail_and_a_wheel_without_flange():
    with pytest.raises(ValueError, match="is a rail, not a wheel") as rail:
        P.flange_dimensions(P.standard("UIC60"))
    with pytest.raises(ValueError, match="has no flange") as cone:
        P.flange_dimensions(synthetic_wheel("cone", flange_height_mm=0.0))
    for error in (rail, cone):
        assert "\n" not in str(error.value)


# --------------------------------------------------------------------------
# with_flange_thickness
# --------------------------------------------------------------------------


@settings(max_examples=30, deadline=None, derandomize=True)
@given(name=st.sampled_from(WHEELS), fraction=st.floats(0.0, 1.0))
def test_thinned_flange_has_the_requested_thickness(name, fraction):
    profile = wheel(name)
    sd0, sh0, qr0 = dimensions(profile)
    thickness = P.MIN_FLANGE_THICKNESS_MM + fraction * (sd0 - P.MIN_FLANGE_THICKNESS_MM)
    worn = P.with_flange_thickness(profile, thickness)
    sd, sh, qr = dimensions(worn)
    assert sd == pytest.approx(thickness, abs=0.05)
    assert sd == pytest.approx(thickness, abs=1e-5)  # what the solver actually achieves
    assert sh == sh0  # the flange tip is kept
    assert qr <= qr0 + 1e-9  # the face steepens
    assert worn.metadata["flange_thickness_mm"] == sd
    assert worn.metadata["flange_thinning_mm"] == pytest.approx(sd0 - thickness)
    assert worn.name == f"{name} Sd{thickness:g}"
    assert worn.kind == "wheel" and worn.source == profile.source


@settings(max_examples=30, deadline=None, derandomize=True)
@given(name=st.sampled_from(WHEELS), thickness=st.floats(22.0, 30.0))
def test_thinning_only_removes_material(name, thickness):
    # z grows with the wheel radius, so the worn surface must nowhere lie at a larger z
    # than the original one (compared on a common 0.01 mm grid, and at the worn
    # profile's own points).
    profile = wheel(name)
    worn = P.with_flange_thickness(profile, thickness)
    before, after = surface(profile), surface(worn)
    common = sorted(set(before) & set(after))
    assert len(common) > 0.95 * len(after)
    excess = np.array([after[k] - before[k] for k in common])
    assert excess.max() <= 1e-9
    # and material was removed: at least the thinning, as the face is steeper than 45 deg
    assert -excess.min() >= dimensions(profile)[0] - thickness
    # at every point of the worn profile, against the original polyline itself
    original = envelope_at(profile, worn.y)
    inside = ~np.isnan(original)
    assert inside.sum() > 0.95 * worn.y.size
    assert np.all(worn.z[inside] <= original[inside] + 1e-9)


@pytest.mark.parametrize("name", WHEELS)
@pytest.mark.parametrize("thickness", [22.0, 25.0, 28.0])
def test_tread_and_flange_back_are_unchanged(name, thickness):
    profile = wheel(name)
    worn = P.with_flange_thickness(profile, thickness)
    # from the tape circle to the field side: the very same points
    assert np.array_equal(worn.y[worn.y >= 0.0], profile.y[profile.y >= 0.0])
    assert np.array_equal(worn.z[worn.y >= 0.0], profile.z[profile.y >= 0.0])
    # the tread up to the blend's end (face 1 mm above the tape circle) too
    tread = profile.y >= -5.0
    assert np.array_equal(worn.y[-tread.sum():], profile.y[tread])
    assert np.array_equal(worn.z[-tread.sum():], profile.z[tread])
    # the flange back and the tip: the points up to the highest one
    tip = int(np.argmax(np.where(profile.y < 0, profile.z, -np.inf)))
    assert np.array_equal(worn.y[: tip + 1], profile.y[: tip + 1])
    assert np.array_equal(worn.z[: tip + 1], profile.z[: tip + 1])


@pytest.mark.parametrize("thickness", [30.0, 25.0, 22.0])
def test_s1002_face_moves_smoothly_towards_the_flange_back(thickness):
    s1002 = wheel("S1002")
    worn = P.with_flange_thickness(s1002, thickness)
    assert worn.y.size == s1002.y.size  # S1002's face falls monotonically: no points added
    assert np.array_equal(worn.z, s1002.z)  # each point keeps its height
    shift = s1002.y - worn.y
    assert shift.min() == 0.0  # only towards the flange back
    assert shift.max() >= dimensions(s1002)[0] - thickness - 1e-9  # A >= the thinning
    assert np.all(np.diff(worn.y) > 0)  # still a function of y: no lip, no undercut
    # the shift is smooth: its slope changes little from point to point, except at the
    # tip where it starts (the surface is level there, so the surface slope stays
    # continuous)
    tip = int(np.argmax(s1002.z))
    slope = np.diff(shift) / np.diff(s1002.y)
    steps = np.abs(np.diff(slope))
    steps[tip - 1] = 0.0
    assert steps.max() < 0.2 * slope.max()
    # surface slope continuous at the tip: both neighbours nearly level
    tip_slopes = np.diff(worn.z[tip - 1: tip + 2]) / np.diff(worn.y[tip - 1: tip + 2])
    assert np.all(np.abs(tip_slopes) < 0.1)


def test_repeated_thinning_renames_and_accumulates():
    s1002 = wheel("S1002")
    twice = P.with_flange_thickness(P.with_flange_thickness(s1002, 30.0), 28.0)
    assert twice.name == "S1002 Sd28"
    assert dimensions(twice)[0] == pytest.approx(28.0, abs=1e-5)
    assert twice.metadata["flange_thinning_mm"] == pytest.approx(dimensions(s1002)[0] - 28.0)


def test_inclined_wheel_is_thinned_in_its_own_axes():
    inclined = wheel("S1002").inclined(0.02)
    worn = P.with_flange_thickness(inclined, 27.0)
    assert worn.inclination_rad == 0.02
    assert dimensions(worn)[0] == pytest.approx(27.0, abs=1e-5)


def test_own_thickness_gives_the_same_surface():
    s1002 = wheel("S1002")
    same = P.with_flange_thickness(s1002, dimensions(s1002)[0])
    assert np.array_equal(same.y, s1002.y) and np.array_equal(same.z, s1002.z)


@pytest.mark.parametrize("thickness", [21.9, 32.6, 40.0, float("nan"), float("inf")])
def test_thickness_outside_the_range_is_rejected_naming_it(thickness):
    with pytest.raises(ValueError, match=r"thickness_mm must lie in \[22, 32\.50\] mm") as error:
        P.with_flange_thickness(wheel("S1002"), thickness)
    assert "\n" not in str(error.value)


def test_thickness_that_is_not_a_number_is_rejected():
    with pytest.raises(ValueError, match="thickness_mm must be a number in mm, got 'thin'"):
        P.with_flange_thickness(wheel("S1002"), "thin")


def test_bad_profiles_are_rejected_in_one_line():
    cases = [
        (P.standard("UIC60"), 28.0, "is a rail, not a wheel"),
        (synthetic_wheel("cone", flange_height_mm=0.0), 28.0, "has no flange"),
        # a narrow flange (Sd 28.3 mm, qR 2.5 mm): its tip cannot take 6 mm of thinning
        (synthetic_wheel("narrow", flange_width_mm=3.0), 22.5, "too narrow"),
        # a flange already thinner than the limit (Sd 21.1 mm)
        (synthetic_wheel("thin", flange_width_mm=3.0, flange_y_mm=-52.0), 22.0,
         "below the 22 mm limit"),
    ]
    for profile, thickness, message in cases:
        with pytest.raises(ValueError, match=message) as error:
            P.with_flange_thickness(profile, thickness)
        assert "\n" not in str(error.value)


def test_module_constants_are_the_standards_heights():
    # EN 15313 / EN 13715: Sd at 10 mm above the tread datum, qR's point 2 mm below the tip.
    assert flange.SD_MEASURING_HEIGHT_MM == 10.0
    assert flange.QR_DEPTH_BELOW_TIP_MM == 2.0
    assert P.MIN_FLANGE_THICKNESS_MM == flange.MIN_FLANGE_THICKNESS_MM == 22.0
