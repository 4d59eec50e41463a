"""Fatigue crack growth after initiation (Dirks, Enblom, Ekberg and Berg [1]_).

The surface crack length ``c`` grows per load cycle (axle passage) as

    dc/dN = (S / S_ref)^beta / alpha          [mm per cycle]

with a stress magnitude ``S`` taken from the FASTSIM solution, either

- the stress index ``SI = max(|tau|) - 0.6 k`` (largest cell shear traction
  above 0.6 times the shear yield stress, ``S_ref = 1 MPa``), or
- the energy index ``EI = T-gamma - 15 N`` (``S_ref = 1 N``),

each floored at zero below its threshold.  The literature needed two
site-specific parameters, different for rails and wheels.  The energy
index's defaults, ``alpha = 1.09e6`` cycles/mm and ``beta = 0.528`` (the
law the simulator uses), are calibrated so that growth net of the
simulator's wear has the WLRM damage function's turning points
(:mod:`highfi.damage.growth_calibration`); the stress index's,
``alpha = 4e10``, ``beta = 2``, are starting values for calibration (1e-6 mm
per cycle at SI = 200 MPa).  The crack deepens by ``dc/dN sin(theta)``
(``crack_depth_mm``).

References
----------
.. [1] B. Dirks, R. Enblom, A. Ekberg, M. Berg, "The development of a crack
   propagation model for railway wheels and rails", Fatigue & Fracture of
   Engineering Materials & Structures 38 (2015) 1478-1491.
"""

from __future__ import annotations

import numpy as np

from highfi.damage._checks import as_output, choice, real_array
from highfi.damage.materials import resolve_shear_yield
from highfi.damage.parameters import DamageParameters
from highfi.damage.wear_profile import check_patch

__all__ = ["stress_index_Pa", "energy_index_N", "fatigue_crack_growth_mm"]

#: Index kinds: (DamageParameters alpha field, beta field, reference magnitude).
_KINDS = {"SI": ("fatigue_alpha_si", "fatigue_beta_si", 1e6),
          "EI": ("fatigue_alpha_ei", "fatigue_beta_ei", 1.0)}


def stress_index_Pa(patch, k_Pa=None, *, hardness_HB=None,
                    params: DamageParameters | None = None) -> float:
    """Stress index of a contact patch: largest cell shear traction above ``0.6 k`` [Pa].

    Parameters
    ----------
    patch : highfi.fastsim.FastsimResult
        The FASTSIM solution.
    k_Pa : float, optional
        Shear yield stress [Pa]; estimated from ``hardness_HB`` when None.
    hardness_HB : float, optional
        Brinell hardness, used only when ``k_Pa`` is None.
    params : DamageParameters, optional
        ``si_threshold_factor`` (0.6) and the strength estimate.

    Returns
    -------
    float
        ``max(0, max |(px, py)| - 0.6 k)`` [Pa].

    References
    ----------
    .. [1] B. Dirks, R. Enblom, A. Ekberg, M. Berg, "The development of a crack
       propagation model for railway wheels and rails", Fatigue & Fracture of
       Engineering Materials & Structures 38 (2015) 1478-1491.

    Examples
    --------
    A patch in partial slip, whose largest cell traction is 363 MPa, on R260
    rail (k = 310 MPa, 0.6 k = 186 MPa):

    >>> from highfi.fastsim import fastsim
    >>> patch = fastsim(6e-3, 4e-3, 50e3, 0.3, 2e-3, 0.0, 0.0, nx=20, ny=20)
    >>> round(stress_index_Pa(patch, 310e6) / 1e6)
    177
    """
    f = "stress_index_Pa"
    check_patch(f, patch)
    p = params or DamageParameters()
    k = float(resolve_shear_yield(f, k_Pa, hardness_HB, p))
    tau = float(np.max(np.hypot(patch.px, patch.py)))
    return max(0.0, tau - p.si_threshold_factor * k)


def energy_index_N(tgamma_N, params: DamageParameters | None = None):
    """Energy index: T-gamma above its threshold [N], ``max(0, T-gamma - 15 N)``.

    Parameters
    ----------
    tgamma_N : array_like
        Wear number T-gamma of the contact [N], >= 0.
    params : DamageParameters, optional
        ``ei_threshold_N`` (15 N); defaults when None.

    References
    ----------
    .. [1] B. Dirks, R. Enblom, A. Ekberg, M. Berg, "The development of a crack
       propagation model for railway wheels and rails", Fatigue & Fracture of
       Engineering Materials & Structures 38 (2015) 1478-1491.

    Examples
    --------
    >>> [float(e) for e in energy_index_N([10.0, 100.0])]
    [0.0, 85.0]
    """
    p = params or DamageParameters()
    t = real_array("energy_index_N", "tgamma_N", tgamma_N, 0.0, unit="N")
    return as_output(np.maximum(t - p.ei_threshold_N, 0.0), tgamma_N)


def fatigue_crack_growth_mm(index, kind="SI", params: DamageParameters | None = None):
    """Growth of the surface crack length per cycle [mm].

    Parameters
    ----------
    index : array_like
        The stress index SI [Pa] (``kind="SI"``) or the energy index EI [N]
        (``kind="EI"``), >= 0.
    kind : {"SI", "EI"}
        Which index ``index`` is.
    params : DamageParameters, optional
        ``fatigue_alpha_*`` and ``fatigue_beta_*`` for the index kind.

    Returns
    -------
    float or ndarray
        ``dc/dN = (S / S_ref)^beta / alpha`` [mm per cycle], S_ref = 1 MPa
        for SI and 1 N for EI; zero where the index is zero.

    References
    ----------
    .. [1] B. Dirks, R. Enblom, A. Ekberg, M. Berg, "The development of a crack
       propagation model for railway wheels and rails", Fatigue & Fracture of
       Engineering Materials & Structures 38 (2015) 1478-1491.

    Examples
    --------
    The defaults give 1e-6 mm per cycle at SI = 200 MPa and 9.4e-6 mm at
    EI = 85 N (T-gamma 100 N):

    >>> fatigue_crack_growth_mm(200e6, "SI"), f"{fatigue_crack_growth_mm(85.0, 'EI'):.2g}"
    (1e-06, '9.6e-06')
    """
    f = "fatigue_crack_growth_mm"
    alpha_name, beta_name, ref = _KINDS[choice(f, "kind", kind, _KINDS)]
    p = params or DamageParameters()
    s = real_array(f, "index", index, 0.0, unit="Pa" if kind == "SI" else "N")
    return as_output((s / ref) ** getattr(p, beta_name) / getattr(p, alpha_name), index)
