"""Hertz theory of the elliptic contact patch between wheel and rail.

The patch semi-axes and the peak pressure follow from the relative
curvatures ``A`` (rolling direction x) and ``B`` (lateral direction y),
the normal load and the combined elastic modulus, by the exact solution with
complete elliptic integrals (Hertz [1]_; Johnson [2]_, section 4.2):

- eccentricity: with ``rho = max(A, B) / min(A, B)`` find ``m = e**2`` in [0, 1) with
  ``(E(m) / (1 - m) - K(m)) / (K(m) - E(m)) = rho``;
- long semi-axis (along the direction of the smaller curvature):
  ``a_long**3 = 3 N (K(m) - E(m)) / (2 pi E* m min(A, B))``,
  ``a_short = a_long sqrt(1 - m)``;
- peak pressure ``p0 = 3 N / (2 pi a b)``.

``1 / E* = (1 - nu1**2) / E1 + (1 - nu2**2) / E2``.  Wheel and rail are taken
as the same steel (``E = 210 GPa``, ``nu = 0.28``).

All inputs and outputs are SI: curvatures in 1/m, load in N, moduli and
pressures in Pa, lengths in m.

References
----------
.. [1] H. Hertz, "Ueber die Berührung fester elastischer Körper", Journal für
   die reine und angewandte Mathematik 92 (1882) 156-171,
   doi:10.1515/crll.1882.92.156.
.. [2] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
   doi:10.1017/CBO9781139171731.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.special import ellipe, ellipk

from highfi.constants import STEEL_POISSON_RATIO, STEEL_YOUNGS_MODULUS_PA

__all__ = ["HertzContact", "hertz_ellipse", "combined_modulus", "eccentricity_squared",
           "relative_curvatures", "relative_curvatures_scalar", "MIN_RELATIVE_CURVATURE",
           "hertz_kernel", "HERTZ_TABLE", "HERTZ_TABLE_STEP"]

# Below this value of m = e**2 the Hertz ratio is evaluated by its series in m,
# because K - E and E/(1-m) - K both vanish like m and their quotient loses digits.
_SMALL_M = 1e-6


@dataclass(frozen=True)
class HertzContact:
    """The Hertzian contact ellipse.

    Attributes
    ----------
    a : ndarray
        Semi-axis along the rolling direction x [m].
    b : ndarray
        Semi-axis along the lateral direction y [m].
    p0 : ndarray
        Peak contact pressure [Pa].
    m : ndarray
        Squared eccentricity ``1 - (short/long)**2`` [-].
    """

    a: np.ndarray
    b: np.ndarray
    p0: np.ndarray
    m: np.ndarray

    @property
    def area(self) -> np.ndarray:
        """Patch area ``pi a b`` [m^2]."""
        return np.pi * self.a * self.b

    @property
    def mean_pressure(self) -> np.ndarray:
        """Mean pressure ``N / (pi a b) = 2 p0 / 3`` [Pa]."""
        return 2.0 * self.p0 / 3.0


def combined_modulus(E1: float = STEEL_YOUNGS_MODULUS_PA, nu1: float = STEEL_POISSON_RATIO,
                     E2: float | None = None, nu2: float | None = None) -> float:
    """Combined modulus ``E*`` of two elastic bodies [Pa].

    ``1 / E* = (1 - nu1**2) / E1 + (1 - nu2**2) / E2`` (Johnson [1]_,
    section 4.2); the second body defaults to the first one's material.

    References
    ----------
    .. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731.

    Examples
    --------
    Wheel and rail steel, E = 210 GPa and nu = 0.28:

    >>> round(combined_modulus() / 1e9, 1)
    113.9
    """
    E2 = E1 if E2 is None else E2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1.0 - nu1 ** 2) / E1 + (1.0 - nu2 ** 2) / E2)


def _curvature_ratio(m: np.ndarray) -> np.ndarray:
    """``(E/(1-m) - K) / (K - E)`` as a function of m; equals 1 at m = 0."""
    K = ellipk(m)
    E = ellipe(m)
    exact = (E / (1.0 - m) - K) / np.where(K - E > 0, K - E, 1.0)
    # Series about m = 0: ratio = 1 + 3 m / 4 + O(m^2)
    return np.where(m < _SMALL_M, 1.0 + 0.75 * m, exact)


def eccentricity_squared(rho: np.ndarray) -> np.ndarray:
    """Solve the Hertz eccentricity equation for ``m = e**2``.

    Parameters
    ----------
    rho : array_like
        Curvature ratio ``max(A, B) / min(A, B) >= 1``.

    Returns
    -------
    ndarray
        ``m`` in [0, 1), found by bisection on ``log(1 - m)`` (the ratio grows
        monotonically with m), to full double precision.

    References
    ----------
    .. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731, section 4.2 (eccentricity of the Hertz
       ellipse from the ratio of the relative curvatures).

    Examples
    --------
    Equal curvatures give a circle (m = 0); a curvature ratio of 2 an ellipse
    with axis ratio ``sqrt(1 - m)``:

    >>> import numpy as np
    >>> m = eccentricity_squared(np.array([1.0, 2.0]))
    >>> [round(float(v), 4) for v in m], round(float(np.sqrt(1.0 - m[1])), 3)
    ([0.0, 0.6023], 0.631)
    """
    rho = np.asarray(rho, dtype=float)
    # Bisection in t = -log(1 - m): t in [0, 60] covers rho up to ~1e25.
    lo = np.zeros_like(rho)
    hi = np.full_like(rho, 60.0)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        too_round = _curvature_ratio(-np.expm1(-mid)) < rho
        lo = np.where(too_round, mid, lo)
        hi = np.where(too_round, hi, mid)
    return -np.expm1(-0.5 * (lo + hi))


def hertz_ellipse(A, B, N, E: float = STEEL_YOUNGS_MODULUS_PA,
                  nu: float = STEEL_POISSON_RATIO) -> HertzContact:
    """Semi-axes and peak pressure of the Hertz contact ellipse.

    Parameters
    ----------
    A, B : array_like
        Relative curvatures along x (rolling) and y (lateral) [1/m], both > 0.
    N : array_like
        Normal load [N], > 0.
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of both bodies (same steel).

    Returns
    -------
    HertzContact
        ``a`` (along x), ``b`` (along y) [m], ``p0`` [Pa]; arrays broadcast
        from the inputs.

    Raises
    ------
    ValueError
        If a curvature or the load is not positive and finite; a conformal
        contact (A or B <= 0) must be clamped by the caller, who knows why.

    References
    ----------
    .. [1] H. Hertz, "Ueber die Berührung fester elastischer Körper", Journal für
       die reine und angewandte Mathematik 92 (1882) 156-171,
       doi:10.1515/crll.1882.92.156.
    .. [2] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731, section 4.2.

    Examples
    --------
    The case A = 0.8464 1/m, B = 2.406 1/m, N = 82 kN, G = 82 GPa
    (E = 2 G (1 + nu)), nu = 0.28 has a = 8.0 mm, b = 4.0 mm, p0 = 1223 MPa:

    >>> c = hertz_ellipse(0.8464, 2.406, 82e3, E=2 * 82e9 * 1.28, nu=0.28)
    >>> round(float(c.a) * 1e3, 2), round(float(c.b) * 1e3, 2), round(float(c.p0) / 1e6)
    (8.0, 4.0, 1223)

    Equal curvatures give a circle, ``a^3 = 3 N R / (4 E*)`` with
    ``1 / R = A + B`` (Johnson [2]_, section 4.2):

    >>> c = hertz_ellipse(1.0, 1.0, 10e3)
    >>> round(float(c.a) * 1e3, 3), round(float((3 * 10e3 * 0.5 / (4 * combined_modulus()))
    ...                                         ** (1 / 3)) * 1e3, 3)
    (3.205, 3.205)
    """
    A, B, N = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (A, B, N)))
    for name, value in (("A", A), ("B", B), ("N", N)):
        if not np.all(np.isfinite(value)) or np.any(value <= 0):
            bad = value[~(np.isfinite(value) & (value > 0))].flat[0]
            raise ValueError(f"hertz_ellipse: {name} must be positive and finite, got {bad}")
    if not (E > 0 and -1.0 < nu < 0.5):
        raise ValueError(f"hertz_ellipse: need E > 0 and -1 < nu < 0.5, got E={E}, nu={nu}")
    e_star = combined_modulus(E, nu)
    small = np.minimum(A, B)
    m = eccentricity_squared(np.maximum(A, B) / small)
    K = ellipk(m)
    Em = ellipe(m)
    # (K - E)/m -> pi/4 as m -> 0 (circular contact): use the series there.
    k_minus_e_over_m = np.where(m < _SMALL_M, np.pi / 4.0 * (1.0 + 0.375 * m),
                                (K - Em) / np.where(m > 0, m, 1.0))
    a_long = (3.0 * N * k_minus_e_over_m / (2.0 * np.pi * e_star * small)) ** (1.0 / 3.0)
    a_short = a_long * np.sqrt(1.0 - m)
    # The long axis lies along the direction of the smaller curvature.
    a = np.where(A <= B, a_long, a_short)
    b = np.where(A <= B, a_short, a_long)
    p0 = 3.0 * N / (2.0 * np.pi * a * b)
    return HertzContact(a=a, b=b, p0=p0, m=m)


#: Smallest relative curvature kept [1/m]: a conformal contact (A or B <= 0
#: from the profiles) is clamped to it, a relative radius of 10 m.
MIN_RELATIVE_CURVATURE = 0.1


def relative_curvatures(contact_angle_rad, rolling_radius_m, curvature_wheel_per_m,
                        curvature_rail_per_m, min_curvature=MIN_RELATIVE_CURVATURE):
    """Relative curvatures ``A`` (rolling direction) and ``B`` (lateral) of a contact.

    ``A = cos(delta) / (2 r)`` (the wheel's curvature in the contact plane; the
    rail's longitudinal curvature is negligible) and
    ``B = (k_wheel + k_rail) / 2`` with the profile curvatures convex positive.

    Parameters
    ----------
    contact_angle_rad, rolling_radius_m, curvature_wheel_per_m, curvature_rail_per_m : array_like
        Contact angle [rad], rolling radius [m], profile curvatures [1/m].
    min_curvature : float
        Clamp for conformal contacts [1/m].

    Returns
    -------
    (A, B, conformal) : tuple of ndarray
        Curvatures [1/m], clamped to ``min_curvature``, and a flag that is
        True where a curvature had to be clamped.

    References
    ----------
    .. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731, section 4.1 (relative curvatures of two
       non-conforming surfaces whose principal axes coincide).

    Examples
    --------
    A 0.46 m wheel with a straight tread on a 300 mm rail crown; a hollow
    (concave) tread of the same radius makes the contact conformal:

    >>> A, B, conformal = relative_curvatures(0.0, 0.46, 0.0, 1 / 0.3)
    >>> round(float(A), 3), round(float(B), 3), bool(conformal)
    (1.087, 1.667, False)
    >>> A, B, conformal = relative_curvatures(0.0, 0.46, -1 / 0.3, 1 / 0.3)
    >>> round(float(B), 3), bool(conformal)
    (0.1, True)
    """
    A = 0.5 * np.cos(contact_angle_rad) / np.asarray(rolling_radius_m, dtype=float)
    B = 0.5 * (np.asarray(curvature_wheel_per_m, dtype=float)
               + np.asarray(curvature_rail_per_m, dtype=float))
    conformal = (A < min_curvature) | (B < min_curvature)
    return np.maximum(A, min_curvature), np.maximum(B, min_curvature), conformal


@njit(cache=True)
def relative_curvatures_scalar(contact_angle_rad, rolling_radius_m, curvature_wheel_per_m,
                               curvature_rail_per_m):
    """:func:`relative_curvatures` of one contact (compiled): ``(A, B)`` [1/m], clamped."""
    A = max(0.5 * math.cos(contact_angle_rad) / rolling_radius_m, MIN_RELATIVE_CURVATURE)
    B = max(0.5 * (curvature_wheel_per_m + curvature_rail_per_m), MIN_RELATIVE_CURVATURE)
    return A, B


# --- Compiled Hertz for the curving solver ---------------------------------
#
# The solver evaluates Hertz thousands of times per scenario; solving the
# eccentricity equation each time would dominate.  The eccentricity and the
# two elliptic-integral combinations it needs are tabulated once, at import,
# on a fine grid of log(rho), rho = max(A, B) / min(A, B) in [1, 1e4], with
# the exact functions above; linear interpolation in log(rho) is accurate to
# about 1e-6 relative.

_TABLE_LOG_RHO_MAX = math.log(1e4)
_TABLE_POINTS = 4001


def _hertz_table() -> np.ndarray:
    log_rho = np.linspace(0.0, _TABLE_LOG_RHO_MAX, _TABLE_POINTS)
    m = eccentricity_squared(np.exp(log_rho))
    K = ellipk(m)
    E = ellipe(m)
    k_minus_e_over_m = np.where(m < _SMALL_M, np.pi / 4.0 * (1.0 + 0.375 * m),
                                (K - E) / np.where(m > 0, m, 1.0))
    return np.ascontiguousarray(np.stack([m, k_minus_e_over_m, K]))


#: Rows: m, (K - E)/m and K at ``log(rho) = i * HERTZ_TABLE_STEP``.
HERTZ_TABLE = _hertz_table()
HERTZ_TABLE_STEP = _TABLE_LOG_RHO_MAX / (_TABLE_POINTS - 1)


@njit(cache=True)
def hertz_kernel(A, B, N, e_star, table, log_step):
    """Hertz ellipse from the tabulated eccentricity (compiled, scalar).

    Parameters
    ----------
    A, B : float
        Relative curvatures along x and y [1/m], > 0.
    N : float
        Normal load [N], > 0.
    e_star : float
        Combined modulus [Pa].
    table, log_step : ndarray, float
        :data:`HERTZ_TABLE` and :data:`HERTZ_TABLE_STEP`.

    Returns
    -------
    (a, b, p0, approach) : tuple of float
        Semi-axes along x and y [m], peak pressure [Pa] and the normal
        approach of the two bodies, ``3 N K(m) / (2 pi E* a_long)`` [m].

    References
    ----------
    .. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731, section 4.2 (semi-axes, peak pressure
       and approach of the Hertz ellipse).

    Examples
    --------
    The tabulated solution agrees with :func:`hertz_ellipse`:

    >>> a, b, p0, approach = hertz_kernel(0.8464, 2.406, 82e3, combined_modulus(),
    ...                                   HERTZ_TABLE, HERTZ_TABLE_STEP)
    >>> round(a * 1e3, 3), round(b * 1e3, 3), round(p0 / 1e6), round(approach * 1e6, 1)
    (7.999, 4.0, 1224, 92.6)
    """
    small = min(A, B)
    pos = math.log(max(A, B) / small) / log_step
    n = table.shape[1]
    if pos >= n - 1:
        pos = n - 1.000001
    i = int(pos)
    t = pos - i
    m = (1.0 - t) * table[0, i] + t * table[0, i + 1]
    kd = (1.0 - t) * table[1, i] + t * table[1, i + 1]
    K = (1.0 - t) * table[2, i] + t * table[2, i + 1]
    a_long = (3.0 * N * kd / (2.0 * math.pi * e_star * small)) ** (1.0 / 3.0)
    a_short = a_long * math.sqrt(1.0 - m)
    if A <= B:
        a, b = a_long, a_short
    else:
        a, b = a_short, a_long
    p0 = 3.0 * N / (2.0 * math.pi * a * b)
    approach = 3.0 * N * K / (2.0 * math.pi * e_star * a_long)
    return a, b, p0, approach
