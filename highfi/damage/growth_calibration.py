"""The energy-index crack-growth law calibrated to the WLRM damage function's turning points.

The fatigue law (:mod:`highfi.damage.fatigue_growth`) grows a crack's
surface length per axle passage by ``dc/dN = EI^beta / alpha`` with the
energy index ``EI = T-gamma - 15 N``, and the crack deepens by
``dc/dN sin(theta)``; wear truncates it
(:func:`highfi.damage.crack_geometry.net_crack_growth`, the magic wear
rate).  Dirks et al. [1]_ fitted ``alpha`` and ``beta`` to crack
measurements on one Dutch curve; those are not available here.  What is
available, and what Burstow's WLRM damage function [2]_ encodes from the
RCF that British rails showed, is how the net of growth and wear behaves
with T-gamma: net damage rises from 15 N to a peak at 65 N, falls as wear
takes over and is zero at 175 N, where wear removes cracks as fast as
they grow.

The simulator's wear is close to proportional to T-gamma below the severe
regime: the wear depth under a patch's centre is ``kappa T-gamma`` per
passage, with ``kappa`` nearly constant from 15 to 175 N
(``benchmarks/bench_crack_calibration.py`` measures it on the chain).  The
net depth growth per passage ``sin(theta) (T - T0)^beta / alpha - kappa T``
(``T0`` the energy index's threshold) has its maximum at the WLRM's peak
``T_p`` and its zero at the WLRM's balance ``T_z`` when

    beta (T_p - T0)^(beta - 1) T_z = (T_z - T0)^beta       (the peak)
    alpha = sin(theta) (T_z - T0)^beta / (kappa T_z)       (the balance)

:func:`wlrm_consistent_beta` solves the first for ``beta`` (0.528 with the
WLRM's 65 and 175 N and the 15 N threshold) and :func:`wlrm_consistent_alpha`
gives ``alpha`` for a measured ``kappa``.  With these, crack growth
outruns wear where T-gamma lies between the threshold and 175 N, by up to
two thirds (at about 30 N), and wear wins above 175 N, more so where the
wear map's severe region raises ``kappa``: the WLRM's picture, of which
the magnitudes follow the chain's wear.

References
----------
.. [1] B. Dirks, R. Enblom, A. Ekberg, M. Berg, "The development of a crack
   propagation model for railway wheels and rails", Fatigue & Fracture of
   Engineering Materials & Structures 38 (2015) 1478-1491.
.. [2] M.C. Burstow, Whole Life Rail Model reports for RSSB (2003, 2004): the
   RCF damage function of T-gamma, fitted to RCF observed on British rails.

Examples
--------
>>> round(wlrm_consistent_beta(), 3)
0.528
>>> f"{wlrm_consistent_alpha(2.62e-8):.3g}"
'1.09e+06'
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

from highfi.damage.parameters import DamageParameters

__all__ = ["wlrm_consistent_beta", "wlrm_consistent_alpha"]


def _turning_points(params: DamageParameters) -> tuple[float, float]:
    """The WLRM's peak and balance above the energy index's threshold [N]."""
    peak = params.wlrm_peak_N - params.ei_threshold_N
    balance = params.wlrm_zero_N - params.ei_threshold_N
    if not 0.0 < peak < balance:
        raise ValueError("growth calibration: the WLRM's peak must lie between the energy "
                         "index's threshold and the WLRM's zero")
    return peak, balance


def wlrm_consistent_beta(params: DamageParameters | None = None) -> float:
    """The exponent ``beta`` whose growth net of a wear proportional to T-gamma peaks
    where the WLRM damage function does (see the module notes).

    Parameters
    ----------
    params : DamageParameters, optional
        ``wlrm_peak_N``, ``wlrm_zero_N`` and ``ei_threshold_N``; defaults when None.

    Returns
    -------
    float
        ``beta`` in (0, 1) [-].
    """
    p = params or DamageParameters()
    peak, balance = _turning_points(p)
    total = balance + p.ei_threshold_N

    def condition(beta):
        return beta * peak ** (beta - 1.0) * total - balance ** beta

    return float(brentq(condition, 1e-6, 1.0 - 1e-9, xtol=1e-12))


def wlrm_consistent_alpha(wear_per_tgamma_mm_per_N: float, beta: float | None = None,
                          params: DamageParameters | None = None) -> float:
    """The coefficient ``alpha`` [cycle/mm] whose depth growth equals the chain's wear
    at the WLRM's balance (see the module notes).

    Parameters
    ----------
    wear_per_tgamma_mm_per_N : float
        ``kappa``: wear depth under a patch's centre per newton of T-gamma and
        axle passage [mm/N], > 0.
    beta : float, optional
        The exponent; :func:`wlrm_consistent_beta` when None.
    params : DamageParameters, optional
        ``crack_angle_deg``, ``wlrm_zero_N`` and ``ei_threshold_N``; defaults when None.
    """
    if not wear_per_tgamma_mm_per_N > 0.0:
        raise ValueError(f"growth calibration: the wear per T-gamma must be > 0 mm/N, got "
                         f"{wear_per_tgamma_mm_per_N!r}")
    p = params or DamageParameters()
    _, balance = _turning_points(p)
    beta = wlrm_consistent_beta(p) if beta is None else float(beta)
    return (math.sin(math.radians(p.crack_angle_deg)) * balance ** beta
            / (wear_per_tgamma_mm_per_N * p.wlrm_zero_N))
