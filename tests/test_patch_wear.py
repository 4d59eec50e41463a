"""The compiled patch chain of the scatter's points against the one-point-at-a-time chain."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi.contact import contact_patch
from highfi.damage import DamageParameters, archard_wear
from highfi.damage.archard import jendel_table
from highfi.geometry import FIELDS
from highfi.patch_wear import hertz_patches_wear

_NAMES = ("contact_angle_rad", "rolling_radius_m", "curvature_wheel_per_m", "curvature_rail_per_m")


def _geometry_point(angle, radius, kw, kr):
    """A contact-geometry row of one point (separation samples not read by Hertz)."""
    row = np.zeros(len(FIELDS) + 4)
    row[0] = 1.0
    for name, value in zip(_NAMES, (angle, radius, kw, kr)):
        row[FIELDS.index(name)] = value
    return row


points = st.tuples(
    st.floats(0.0, 1.2),                     # contact angle: tread to flange
    st.floats(0.42, 0.50),                   # rolling radius [m]
    st.floats(-3.0, 80.0),                   # wheel profile curvature [1/m]
    st.floats(1.0, 80.0),                    # rail profile curvature [1/m]
    st.floats(5e3, 120e3),                   # normal load [N]
    st.floats(0.1, 0.5),                     # friction
    st.floats(-0.01, 0.01), st.floats(-0.01, 0.01), st.floats(-2.0, 2.0))   # xi, eta, phi


@settings(max_examples=25, deadline=None)
@given(st.lists(points, min_size=1, max_size=4), st.floats(5.0, 60.0))
def test_compiled_chain_equals_contact_patch_and_archard_point_by_point(rows, speed):
    params = DamageParameters.field()
    hardness = 280 * 9.81e6
    geometry = np.array([row[:4] for row in rows])
    loads, mu = np.array([row[4] for row in rows]), np.array([row[5] for row in rows])
    creep = np.array([row[6:] for row in rows])
    batch = hertz_patches_wear(geometry, loads, mu, creep, speed, hardness,
                               jendel_table(params, "dry"))
    for n, row in enumerate(rows):
        patch, _ = contact_patch(_geometry_point(*row[:4]), row[4], row[5], *row[6:],
                                 normal="hertz", bound="elliptic")
        wear = archard_wear(patch, speed, hardness, "dry", params)
        np.testing.assert_allclose([batch.a[n], batch.b[n], batch.Fx[n], batch.Fy[n]],
                                   [patch.a, patch.b, patch.Fx, patch.Fy], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(batch.depth_m[n], wear.depth_per_strip_m, rtol=1e-12,
                                   atol=1e-30)
        np.testing.assert_allclose(batch.strip_y_m[n], wear.strip_y_m, rtol=1e-12)
        assert np.isclose(batch.area_mm2[n], wear.area_mm2, rtol=1e-12, atol=0.0)
        loads_per_strip = np.sum(patch.pressure * patch.dx[:, None], axis=1)
        np.testing.assert_allclose(batch.load_share[n], loads_per_strip / loads_per_strip.max(),
                                   rtol=1e-12)
        assert batch.load_share[n].max() == 1.0
