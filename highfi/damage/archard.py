"""Archard wear on FASTSIM's grid with Jendel's dry wear map.

Archard's law [1]_ gives the worn volume per sliding distance as ``k N / H``;
applied locally (Jendel [2]_) a cell of the contact patch with pressure
``p`` wears a depth

    dz = k p ds / H,    ds = v_slip dx / V = |s| dx,

where ``s`` is FASTSIM's local slip (micro-slip velocity over rolling speed
``V``), so ``ds`` is the distance a material point slides while it crosses
the cell of length ``dx``.  Stick cells (``s = 0``) do not wear.  Summing
``dz`` along x gives the wear depth of each lateral strip; the worn area is
the sum of depth times strip width.

Jendel's map [2]_ picks the dimensionless coefficient ``k`` by contact
pressure and slip velocity:

=====================================  ==========  =================
region                                 k (range)   default (middle)
=====================================  ==========  =================
p > 0.8 H                              300-400e-4  k1 = 350e-4
p <= 0.8 H, v_slip <= 0.2 m/s          1-10e-4     k2 = 5.5e-4
p <= 0.8 H, 0.2 < v_slip <= 0.7 m/s    30-40e-4    k3 = 35e-4
p <= 0.8 H, v_slip > 0.7 m/s           1-10e-4     k4 = 5.5e-4
=====================================  ==========  =================

Jendel fitted a constant ``k`` to each region of scattered pin-on-disc
data; the coefficients change over a range of pressure and slip velocity,
not at a sharp line, and a step map makes the worn area jump six- to
sevenfold when a patch's slip velocity crosses 0.2 or 0.7 m/s.  The map here blends
neighbouring regions over a band around each boundary: from ``v / band`` to
``v * band`` in slip velocity (``jendel_velocity_band``, 1.5 by default) and
from ``0.8 H / band`` to ``0.8 H * band`` in pressure
(``jendel_pressure_band``, 1.1), with a smoothstep weight in the logarithm
of the velocity or pressure; ``k`` is linear in that weight between the two
regions' coefficients.  Away from the bands the coefficients are Jendel's;
bands of 1 give his step map.

In the field set (``DamageParameters()``) the severe region applies only
where a slipping cell's frictional work per rolled distance and contact
area, ``mu p |s|``, also exceeds ``severe_work_density_N_per_mm2`` (10.4
N/mm², the mild/severe transition in T-gamma/A of the USFD twin-disc tests
[3]_), blended over the velocity band in its logarithm: below it the cell
keeps the mild ``k2``.  Jendel's velocity boundaries come from pin-on-disc
sliding; a wheel rolling at 40 m/s slips at 0.2 m/s with 0.5 % of
creepage, at a work density of a few N/mm² that rolling-sliding tests
place in their mild regime.  The seizure region likewise needs, besides
``p > 0.8 H`` and ``seizure_slip_m_per_s`` of slip, a work density above
``seizure_work_density_N_per_mm2`` (77.2 N/mm², the same tests'
severe/catastrophic transition), blended the same way: pressure alone put
the narrow Hertz patches of worn wheels on the gauge corner of wide curves
in the seizure region at a few tenths of a percent of creepage.
``DamageParameters.laboratory()`` keeps the map as published (thresholds 0).

Lubrication scales ``k``: ``"dry"`` 1, ``"wet"`` (natural wet rail) 1/4,
``"greased"`` (a greased flange contact) 1/500 by default, a value within the
published 1/10 to 1/800 (``DamageParameters.lubrication_*``; [2]_, [3]_).

References
----------
.. [1] J.F. Archard, "Contact and rubbing of flat surfaces", Journal of
   Applied Physics 24 (1953) 981-988, doi:10.1063/1.1721448.
.. [2] T. Jendel, "Prediction of wheel profile wear: comparisons with field
   measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.
.. [3] F. Braghin, R. Lewis, R.S. Dwyer-Joyce, S. Bruni, "A mathematical
   model to predict railway wheel profile evolution due to wear", Wear 261
   (2006) 1253-1264.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from highfi.damage._checks import as_output, choice, real_array, real_scalar
from highfi.damage.parameters import DamageParameters
from highfi.damage.wear_profile import WearProfile, basis_of, check_patch, profile_from_depth
from highfi.inputs import LUBRICATION_STATES

__all__ = ["LUBRICATION", "lubrication_factor", "jendel_wear_coefficient", "jendel_table",
           "archard_wear"]

#: Lubrication states (:data:`highfi.inputs.LUBRICATION_STATES`) and the
#: ``DamageParameters`` field holding their factor (None: dry, factor 1).
LUBRICATION = {state: None if state == "dry" else f"lubrication_{state}"
               for state in LUBRICATION_STATES}

# Hardness bounds [Pa]: 1e8 to 2e10 covers every steel (100-700 HB ~ 1-7 GPa) and
# rejects a Brinell number passed where Pa are expected.
_H_RANGE = (1e8, 2e10)


def lubrication_factor(lubrication: str = "dry", params: DamageParameters | None = None) -> float:
    """Factor on the dry wear coefficient for a lubrication state [-].

    Parameters
    ----------
    lubrication : {"dry", "wet", "greased"}
        Dry rail (1), natural wet rail (``params.lubrication_wet``, 1/4) or a
        greased flange (``params.lubrication_greased``, 1/500).
    params : DamageParameters, optional
        The factors; defaults when None.

    References
    ----------
    .. [1] T. Jendel, "Prediction of wheel profile wear: comparisons with field
       measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.
    .. [2] F. Braghin, R. Lewis, R.S. Dwyer-Joyce, S. Bruni, "A mathematical
       model to predict railway wheel profile evolution due to wear", Wear 261
       (2006) 1253-1264.

    Examples
    --------
    >>> lubrication_factor("dry"), lubrication_factor("wet"), lubrication_factor("greased")
    (1.0, 0.25, 0.002)
    """
    name = LUBRICATION[choice("lubrication_factor", "lubrication", lubrication, LUBRICATION)]
    return 1.0 if name is None else float(getattr(params or DamageParameters(), name))


def jendel_table(params: DamageParameters, lubrication: str) -> np.ndarray:
    """Jendel's map as the float array the kernels read, lubrication applied."""
    scale = lubrication_factor(lubrication, params) * params.field_wear_factor
    return np.array([params.jendel_k1 * scale, params.jendel_k2 * scale,
                     params.jendel_k3 * scale, params.jendel_k4 * scale,
                     params.jendel_pressure_ratio, params.jendel_v1_m_per_s,
                     params.jendel_v2_m_per_s, math.log(params.jendel_pressure_band),
                     math.log(params.jendel_velocity_band), params.seizure_slip_m_per_s,
                     params.jendel_pressure_band, params.jendel_velocity_band,
                     params.severe_work_density_N_per_mm2 * 1e6,
                     params.seizure_work_density_N_per_mm2 * 1e6])


@njit(cache=True)
def _upper_weight(x, boundary, log_band, band):
    """Weight of the region above ``boundary`` at ``x``: 0 below ``boundary / band``,
    1 above ``boundary * band``, a smoothstep in ``log x`` between (``log_band``
    is ``log(band)``); a step (1 only for ``x > boundary``) when ``log_band``
    is 0.  The logarithm is taken inside the band only."""
    if log_band <= 0.0:
        return 1.0 if x > boundary else 0.0
    if x <= boundary / band:
        return 0.0
    if x >= boundary * band:
        return 1.0
    u = 0.5 * (math.log(x / boundary) / log_band + 1.0)
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return u * u * (3.0 - 2.0 * u)


@njit(cache=True)
def _jendel_k(p, v, q, hardness, table):
    """Jendel's wear coefficient for one cell of pressure ``p`` [Pa], slip
    velocity ``v`` [m/s] and frictional work density ``q`` [Pa], regions
    blended over their boundary bands; ``table`` from ``jendel_table``."""
    # The two velocity bands do not overlap: past the second boundary's band
    # start, the first boundary's weight is 1.
    w = _upper_weight(v, table[6], table[8], table[11])
    if w > 0.0:
        k = (1.0 - w) * table[2] + w * table[3]
    else:
        w = _upper_weight(v, table[5], table[8], table[11])
        k = (1.0 - w) * table[1] + w * table[2]
    if table[12] > 0.0:
        # The severe region's excess over the mild coefficient only where the
        # cell's frictional work density also exceeds its threshold.
        k = table[1] + _upper_weight(q, table[12], table[8], table[11]) * (k - table[1])
    w = _upper_weight(p, table[4] * hardness, table[7], table[10])
    if table[9] > 0.0 and w > 0.0:
        # Seizure only where the slip also exceeds its threshold (the field set).
        w *= _upper_weight(v, table[9], table[8], table[11])
    if table[13] > 0.0 and w > 0.0:
        # ... and the cell's frictional work density exceeds its own.
        w *= _upper_weight(q, table[13], table[8], table[11])
    return (1.0 - w) * k + w * table[0]


@njit(cache=True)
def _jendel_k_many(p, v, q, hardness, table, out):
    """``_jendel_k`` over flat arrays of equal length."""
    for n in range(p.size):
        out[n] = _jendel_k(p[n], v[n], q[n], hardness[n], table)


@njit(cache=True)
def archard_strip_depth(pressure, slip_x, slip_y, dx, speed, mu, hardness, table, depth):
    """Archard wear depth of every strip of a FASTSIM grid.

    Parameters
    ----------
    pressure, slip_x, slip_y : ndarray, shape (ny, nx)
        Cell pressure [Pa] and local slip [-] (zero in stick cells).
    dx : ndarray, shape (ny,)
        Cell length of each strip [m].
    speed : float
        Rolling speed [m/s], for the slip velocity of the wear map.
    mu : float
        Coefficient of friction: a slipping cell's traction is ``mu p``, its
        frictional work per rolled distance and area ``mu p |s|``.
    hardness : float
        Hardness of the wearing body [Pa].
    table : ndarray, shape (13,)
        ``k1..k4`` (lubrication applied), pressure ratio, ``v1``, ``v2`` [m/s],
        the logarithms of the pressure and velocity bands, the seizure slip
        velocity [m/s] (0: none), the two bands, and the work density [Pa]
        above which the severe region applies (0: at any).
    depth : ndarray, shape (ny,)
        Output: wear depth per strip [m].

    References
    ----------
    .. [1] J.F. Archard, "Contact and rubbing of flat surfaces", Journal of
       Applied Physics 24 (1953) 981-988, doi:10.1063/1.1721448.
    .. [2] T. Jendel, "Prediction of wheel profile wear: comparisons with field
       measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.

    Examples
    --------
    One strip of two 1 mm cells at 1 GPa, one sticking and one slipping at
    1 % (0.2 m/s at 20 m/s, ``k = 5.5e-4`` with the blend switched off),
    on 2.55 GPa rail: ``k p s dx / H`` = 2.2 nm:

    >>> import numpy as np
    >>> table = np.array([350e-4, 5.5e-4, 35e-4, 5.5e-4, 0.8, 0.2, 0.7, 0.0, 0.0, 0.0, 1.0, 1.0,
    ...                   0.0])
    >>> depth = np.empty(1)
    >>> archard_strip_depth(np.full((1, 2), 1e9), np.array([[0.0, 0.01]]), np.zeros((1, 2)),
    ...                     np.array([1e-3]), 20.0, 0.3, 2.55e9, table, depth)
    >>> round(float(depth[0]) * 1e9, 2)
    2.16
    """
    ny, nx = pressure.shape
    for j in range(ny):
        total = 0.0
        for i in range(nx):
            sx = slip_x[j, i]
            sy = slip_y[j, i]
            if sx != 0.0 or sy != 0.0:
                s = math.hypot(sx, sy)
                p = pressure[j, i]
                total += (_jendel_k(p, s * speed, mu * p * s, hardness, table) * p * s * dx[j]
                          / hardness)
        depth[j] = total


def jendel_wear_coefficient(p_Pa, v_slip_m_per_s, hardness_Pa, lubrication="dry",
                            params: DamageParameters | None = None, work_density_Pa=None):
    """Jendel's dimensionless Archard wear coefficient ``k``.

    Parameters
    ----------
    p_Pa : array_like
        Contact pressure [Pa], >= 0.
    v_slip_m_per_s : array_like
        Slip (sliding) velocity [m/s], >= 0.
    hardness_Pa : array_like
        Hardness of the wearing body [Pa] (``HB * 9.81e6``), in [1e8, 2e10].
    lubrication : {"dry", "wet", "greased"}
        Scales ``k`` by 1, ``params.lubrication_wet`` or ``params.lubrication_greased``.
    params : DamageParameters, optional
        Map coefficients and boundaries; defaults when None.
    work_density_Pa : array_like, optional
        Frictional work per rolled distance and contact area, ``mu p |s|``
        [Pa = J/m per m^2], >= 0, read where
        ``params.severe_work_density_N_per_mm2`` or
        ``params.seizure_work_density_N_per_mm2`` is set; None: above any
        threshold (pressure and slip velocity alone select the region).

    Returns
    -------
    float or ndarray
        ``k`` [-], broadcast shape of the inputs: ``k1`` where
        ``p > 0.8 H``, else ``k2`` / ``k3`` / ``k4`` for ``v <= 0.2``,
        ``0.2 < v <= 0.7``, ``v > 0.7`` m/s (Jendel [1]_), blended
        between regions within the boundary bands (module notes).

    References
    ----------
    .. [1] T. Jendel, "Prediction of wheel profile wear: comparisons with field
       measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.

    Examples
    --------
    Jendel's published map (the laboratory set): the three velocity regions
    at 1 GPa, and the seizure region at 3 GPa, on R260 rail (H = 2.55 GPa):

    >>> from highfi.damage import DamageParameters
    >>> lab = DamageParameters.laboratory()
    >>> k = jendel_wear_coefficient([1e9, 1e9, 1e9, 3e9], [0.1, 0.4, 2.0, 0.1], 2.55e9,
    ...                             params=lab)
    >>> [f"{float(v):.2g}" for v in k]
    ['0.00055', '0.0035', '0.00055', '0.035']

    On the velocity boundary the neighbouring regions blend half and half:

    >>> f"{jendel_wear_coefficient(1e9, 0.2, 2.55e9, params=lab):.4g}"
    '0.002025'

    The field set (the default) takes a quarter of the map, and at 3 GPa
    and 0.1 m/s of slip the mild region instead of seizure:

    >>> [f"{float(v):.2g}" for v in jendel_wear_coefficient([1e9, 3e9], 0.1, 2.55e9)]
    ['0.00014', '0.00014']

    At 3 GPa and 0.4 m/s of slip it keeps seizure for a cell whose work
    density exceeds 77.2 N/mm^2, and the severe region below it:

    >>> k = jendel_wear_coefficient(3e9, 0.4, 2.55e9, work_density_Pa=[150e6, 20e6])
    >>> [f"{float(v):.2g}" for v in k]
    ['0.0088', '0.00088']
    """
    f = "jendel_wear_coefficient"
    p = real_array(f, "p_Pa", p_Pa, 0.0, unit="Pa")
    v = real_array(f, "v_slip_m_per_s", v_slip_m_per_s, 0.0, unit="m/s")
    h = real_array(f, "hardness_Pa", hardness_Pa, *_H_RANGE, unit="Pa")
    q = (np.inf if work_density_Pa is None
         else real_array(f, "work_density_Pa", work_density_Pa, 0.0, unit="Pa"))
    table = jendel_table(params or DamageParameters(), lubrication)
    p, v, q, h = (np.array(x, dtype=float) for x in np.broadcast_arrays(p, v, q, h))
    out = np.empty(p.shape)
    _jendel_k_many(p.ravel(), v.ravel(), q.ravel(), h.ravel(), table, out.reshape(-1))
    return as_output(out, p_Pa, v_slip_m_per_s, hardness_Pa,
                     0.0 if work_density_Pa is None else work_density_Pa)


def archard_wear(patch, speed_m_per_s, hardness_Pa, lubrication="dry",
                 params: DamageParameters | None = None, body="rail") -> WearProfile:
    """Local Archard wear of one contact patch, strip by strip.

    Parameters
    ----------
    patch : highfi.fastsim.FastsimResult
        The FASTSIM solution: pressure, local slip and grid of the patch.
    speed_m_per_s : float
        Rolling speed [m/s], in (0, 150]; sets the slip velocity
        ``|s| V`` that selects the region of Jendel's map.
    hardness_Pa : float
        Hardness of the wearing body [Pa] (``HB * 9.81e6``), in [1e8, 2e10].
    lubrication : {"dry", "wet", "greased"}
        Lubrication state (see ``lubrication_factor``).
    params : DamageParameters, optional
        Wear-map coefficients; defaults when None.
    body : {"rail", "wheel"}
        Whose wear this is: the rail's per axle passage (default) or the
        wheel's per wheel revolution; pass that body's hardness.

    Returns
    -------
    WearProfile
        ``depth_per_strip_m`` (shape ``(ny,)``) [m], ``strip_y_m`` [m],
        ``area_mm2`` [mm^2] and the ``basis`` of the result.

    Notes
    -----
    A rail section meets the patch once per axle passage: each of its
    material points crosses the patch along one strip, and the strip's depth
    is that point's wear.  The wheel meets the same patch once per
    revolution: its circumference is carried through the patch once, each
    material point crossing it along one strip at the same rolling speed and
    with the same slip.  In steady rolling the cell pressures and slips are
    the same for both bodies, so the wheel's wear depth per revolution is
    given by the same sum, with the wheel's hardness in ``H`` and in the
    ``p > 0.8 H`` test of the map.  ``body`` only labels which of the two the
    result stands for.  Wear per distance run follows from the
    per-revolution value times revolutions per metre, ``1 / (2 pi r)``.

    References
    ----------
    .. [1] J.F. Archard, "Contact and rubbing of flat surfaces", Journal of
       Applied Physics 24 (1953) 981-988, doi:10.1063/1.1721448.
    .. [2] T. Jendel, "Prediction of wheel profile wear: comparisons with field
       measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.

    Examples
    --------
    A 50 kN patch at 0.2 % longitudinal creepage, 20 m/s, on R260 rail
    (260 HB), field-calibrated (the defaults): dry, and on a natural wet rail a
    quarter of it:

    >>> from highfi.fastsim import fastsim
    >>> patch = fastsim(6e-3, 4e-3, 50e3, 0.3, 2e-3, 0.0, 0.0, nx=20, ny=20)
    >>> dry = archard_wear(patch, 20.0, 260 * 9.81e6)
    >>> wet = archard_wear(patch, 20.0, 260 * 9.81e6, lubrication="wet")
    >>> f"{dry.area_mm2:.3g} mm^2", round(wet.area_mm2 / dry.area_mm2, 3), dry.basis
    ('3.76e-06 mm^2', 0.25, 'per rail passage')
    """
    f = "archard_wear"
    check_patch(f, patch)
    basis = basis_of(f, body)
    speed = real_scalar(f, "speed_m_per_s", speed_m_per_s, 0.0, 150.0, lo_open=True,
                        unit="m/s")
    hardness = real_scalar(f, "hardness_Pa", hardness_Pa, *_H_RANGE, unit="Pa")
    table = jendel_table(params or DamageParameters(), lubrication)
    depth = np.empty(patch.pressure.shape[0])
    archard_strip_depth(patch.pressure, patch.slip_x, patch.slip_y, patch.dx, speed, patch.mu,
                        hardness, table, depth)
    return profile_from_depth(depth, patch, basis)
