"""FASTSIM: linear theory, saturation, symmetry, grid convergence, NumPy reference."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from highfi.constants import STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS_PA
from highfi.fastsim import (BOUND_CODES, fastsim, fastsim_kernel, flexibilities,
                             kalker_coefficients)
from highfi.fastsim_reference import fastsim_numpy

#: The elastic constants FASTSIM takes by default, which the linear theory must use.
G, NU = STEEL_SHEAR_MODULUS_PA, STEEL_POISSON_RATIO
N = 1e5
MU = 0.3


def exact_parabolic_longitudinal(a, b, load, mu, xi, C11):
    """Continuum FASTSIM force for pure longitudinal creepage, parabolic bound.

    In a strip of length S = 2 a(y) the stick traction grows as s xi / L1 with
    the distance s from the leading edge and meets the bound
    mu p_hat s (S - s) / a^2 at s = S - c, c = xi a^2 / (L1 mu p_hat); the strip
    force is the integral of the stick part plus the bound over the slip part.
    """
    L1 = 8 * a / (3 * G * C11)
    p_hat = 2 * load / (np.pi * a * b)
    c = abs(xi) * a ** 2 / (L1 * mu * p_hat)

    def strip(y):
        S = 2 * a * np.sqrt(1 - (y / b) ** 2)
        if c >= S:
            value = S ** 3 / 6
        else:
            value = (c * (S - c) ** 2 / 2 + S / 2 * (S ** 2 - (S - c) ** 2)
                     - (S ** 3 - (S - c) ** 3) / 3)
        return mu * p_hat / a ** 2 * value

    return -np.sign(xi) * quad(strip, -b, b, limit=200)[0]


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
def test_linear_theory_at_small_creepage(a_over_b):
    b = 5e-3 / np.sqrt(a_over_b)
    a = a_over_b * b
    C11, C22, C23 = kalker_coefficients(a / b, NU)
    fx = fastsim(a, b, N, MU, 1e-6, 0, 0).Fx
    fy = fastsim(a, b, N, MU, 0, 1e-6, 0).Fy
    fy_spin = fastsim(a, b, N, MU, 0, 0, 1e-4).Fy
    assert fx == pytest.approx(-G * a * b * C11 * 1e-6, rel=0.02)
    assert fy == pytest.approx(-G * a * b * C22 * 1e-6, rel=0.02)
    assert fy_spin == pytest.approx(-G * a * b * np.sqrt(a * b) * C23 * 1e-4, rel=0.02)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
@pytest.mark.parametrize("creep", [(0.05, 0, 0), (0, -0.05, 0), (0.03, 0.04, 0), (0, 0, 30.0)])
def test_saturates_at_mu_n(bound, creep):
    r = fastsim(6e-3, 4e-3, N, MU, *creep, bound=bound)
    assert np.hypot(r.Fx, r.Fy) <= MU * N * (1 + 1e-9)
    if creep[2] == 0:  # pure translation slip: every cell at the bound
        assert np.hypot(r.Fx, r.Fy) == pytest.approx(MU * N, rel=5e-3)
        assert r.slip_fraction > 0.95


def test_saturated_force_direction_follows_creepage_over_flexibility():
    # Kalker's FASTSIM scales the all-stick traction onto the bound, so in full
    # slip the force points along (xi / L1, eta / L2), not along (xi, eta).
    a, b = 6e-3, 4e-3
    C11, C22, _ = kalker_coefficients(a / b, NU)
    r = fastsim(a, b, N, MU, 0.03, 0.04, 0)
    assert r.Fx / r.Fy == pytest.approx((0.03 * C11) / (0.04 * C22), rel=0.01)


def test_traction_curve_matches_continuum_solution():
    a, b = 6e-3, 4e-3
    C11 = kalker_coefficients(a / b, NU)[0]
    for xi in (2e-4, 1e-3, 3e-3, 1e-2):
        ref = exact_parabolic_longitudinal(a, b, N, MU, xi, C11)
        assert fastsim(a, b, N, MU, xi, 0, 0, nx=100, ny=100).Fx == pytest.approx(ref, rel=0.01)


def test_grid_convergence():
    a, b = 6e-3, 4e-3
    args = (a, b, N, MU, 1e-3, 1e-3, 0.5)
    fine = fastsim(*args, nx=320, ny=320)
    errors = [abs(fastsim(*args, nx=n, ny=n).Fy - fine.Fy) for n in (10, 20, 40, 80)]
    assert all(later < earlier for earlier, later in zip(errors, errors[1:]))
    assert errors[2] / abs(fine.Fy) < 0.01  # the default grid is within 1 %


def test_pure_rolling_sticks_everywhere():
    r = fastsim(6e-3, 4e-3, N, MU, 0.0, 0.0, 0.0)
    assert r.Fx == 0 and r.Fy == 0 and r.Mz == 0
    assert not r.slipping.any()
    assert np.sum(r.pressure * r.cell_area) == pytest.approx(N, rel=1e-12)


def test_slip_region_grows_from_the_trailing_edge():
    r = fastsim(6e-3, 4e-3, N, MU, 1e-3, 0, 0)
    middle = r.slipping[r.slipping.shape[0] // 2]
    first_slip = np.argmax(middle)
    assert not middle[:first_slip].any() and middle[first_slip:].all()
    assert 0 < r.slip_fraction < 1


def test_slip_velocity_opposes_traction():
    r = fastsim(6e-3, 4e-3, N, MU, 2e-3, -1e-3, 0)
    s = r.slipping
    dot = r.px[s] * r.slip_x[s] + r.py[s] * r.slip_y[s]
    assert np.all(dot < 0)
    assert np.all(r.slip_velocity(20.0)[~s] == 0)


def test_kernel_matches_numpy_reference():
    for bound in ("parabolic", "elliptic"):
        args = (7e-3, 3e-3, 9e4, 0.35, 8e-4, -1.2e-3, 2.0)
        r = fastsim(*args, bound=bound, nx=30, ny=24)
        Fx, Fy, Mz, px, py = fastsim_numpy(*args, bound=bound, nx=30, ny=24)
        np.testing.assert_allclose([r.Fx, r.Fy, r.Mz], [Fx, Fy, Mz], rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(r.px, px, rtol=1e-10, atol=1e-3)
        np.testing.assert_allclose(r.py, py, rtol=1e-10, atol=1e-3)


creepage = st.floats(min_value=-5e-3, max_value=5e-3)
spin = st.floats(min_value=-5.0, max_value=5.0)


@settings(max_examples=40, deadline=None)
@given(xi=creepage, eta=creepage, phi=spin, bound=st.sampled_from(["parabolic", "elliptic"]))
def test_totals_alone_are_the_totals_of_the_fields(xi, eta, phi, bound):
    """The curving equilibrium's march without fields gives the public call's forces."""
    a, b = 7e-3, 3e-3
    L1, L2, L3 = flexibilities(a, b, G, *kalker_coefficients(a / b, NU))
    cells = np.full((7, 20, 20), np.nan)
    dx = np.empty(20)
    totals = fastsim_kernel(a, b, N, MU, xi, eta, phi, L1, L2, L3, BOUND_CODES[bound],
                            cells[0], cells[1], dx, cells[2], cells[3], cells[4], cells[5],
                            cells[6], False)
    full = fastsim(a, b, N, MU, xi, eta, phi, nx=20, ny=20, bound=bound)
    np.testing.assert_allclose(totals, (full.Fx, full.Fy, full.Mz), rtol=1e-12,
                               atol=1e-12 * MU * N)
    assert np.isnan(cells).all()  # no field written
    # The fields' own sums are the totals.
    assert np.sum(full.px * full.cell_area) == pytest.approx(full.Fx, rel=1e-12, abs=1e-9)
    assert np.sum(full.py * full.cell_area) == pytest.approx(full.Fy, rel=1e-12, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(xi=creepage, eta=creepage, phi=spin)
def test_odd_symmetry_in_the_creepages(xi, eta, phi):
    plus = fastsim(6e-3, 4e-3, N, MU, xi, eta, phi, nx=20, ny=20)
    minus = fastsim(6e-3, 4e-3, N, MU, -xi, -eta, -phi, nx=20, ny=20)
    scale = MU * N
    assert minus.Fx == pytest.approx(-plus.Fx, abs=1e-9 * scale)
    assert minus.Fy == pytest.approx(-plus.Fy, abs=1e-9 * scale)
    assert minus.Mz == pytest.approx(-plus.Mz, abs=1e-12 * scale)
    assert np.hypot(plus.Fx, plus.Fy) <= scale * (1 + 1e-9)


@pytest.mark.parametrize("field, value", [
    ("a", 0.0), ("b", -1e-3), ("N", -1.0), ("mu", 0.0), ("mu", 1.5), ("xi", np.nan),
    ("nx", 1), ("bound", "square"),
])
def test_impossible_inputs_give_one_line_errors(field, value):
    kwargs = dict(a=6e-3, b=4e-3, N=N, mu=MU, xi=0.0, eta=0.0, phi=0.0)
    kwargs[field] = value
    with pytest.raises(ValueError) as err:
        fastsim(**kwargs)
    assert field in str(err.value) and "\n" not in str(err.value)


class TestKalkerCoefficients:
    def test_table_values_are_reproduced(self):
        # Kalker Table E.3, nu = 0.25 column
        assert kalker_coefficients(1.0, 0.25) == pytest.approx((4.12, 3.67, 1.47))
        assert kalker_coefficients(0.5, 0.25) == pytest.approx((3.62, 3.01, 0.929))
        assert kalker_coefficients(1 / 0.5, 0.25) == pytest.approx((5.10, 4.90, 2.62))
        assert kalker_coefficients(0.3, 0.0) == pytest.approx((2.68, 2.68, 0.607))

    def test_nu_interpolation_passes_through_the_columns(self):
        for nu, expected in ((0.0, 3.40), (0.25, 4.12), (0.5, 5.20)):
            assert kalker_coefficients(1.0, nu)[0] == pytest.approx(expected)
        mid = kalker_coefficients(1.0, 0.28)[0]
        assert 4.12 < mid < 5.20

    def test_continuous_and_monotonic_across_the_table_edges(self):
        ratio = np.concatenate([np.geomspace(0.01, 0.1, 30), np.geomspace(10, 100, 30)])
        C11, C22, C23 = kalker_coefficients(ratio, 0.28)
        for coeff in (C11, C22, C23):
            assert np.all(np.isfinite(coeff)) and np.all(coeff > 0)
        # Continuity at g = 0.1 on both branches
        for r in (0.1, 10.0):
            below = np.array(kalker_coefficients(r * (1 - 1e-9), 0.28))
            above = np.array(kalker_coefficients(r * (1 + 1e-9), 0.28))
            np.testing.assert_allclose(below, above, rtol=1e-6)
        # Slender in x (a >> b): all coefficients grow as b/a falls
        long = kalker_coefficients(np.array([10.0, 30.0, 100.0]), 0.28)
        assert all(np.all(np.diff(c) > 0) for c in long)
        # Slender in y (a << b): C23 falls like sqrt(a/b), C11 and C22 level off
        short = kalker_coefficients(np.array([0.1, 0.01]), 0.28)
        assert short[2][1] < short[2][0] / 1.5
        assert short[0][1] == pytest.approx(short[0][0], rel=0.05)

    def test_bad_inputs(self):
        with pytest.raises(ValueError, match="a_over_b"):
            kalker_coefficients(-1.0, 0.28)
        with pytest.raises(ValueError, match="nu"):
            kalker_coefficients(1.0, 0.7)
