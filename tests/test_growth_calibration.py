"""The energy-index crack-growth law calibrated to the WLRM damage function's turning points."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from highfi import Scenario, simulate
from highfi.damage import (DamageParameters, crack_depth_mm, energy_index_N,
                           fatigue_crack_growth_mm, wlrm_consistent_alpha, wlrm_consistent_beta)
from highfi.scenario_run import patch_records

DEFAULT = DamageParameters()
# The chain's wear under a patch's centre per newton of T-gamma and passage that the
# default alpha was calibrated with (DamageParameters' source, bench_crack_calibration.py).
KAPPA_MM_PER_N = 2.62e-8


def net_depth_growth_mm(tgamma_N, params=DEFAULT, kappa=KAPPA_MM_PER_N):
    """Crack depth growth per passage less a wear proportional to T-gamma [mm]."""
    growth = crack_depth_mm(fatigue_crack_growth_mm(energy_index_N(tgamma_N, params), "EI",
                                                    params), params=params)
    return growth - kappa * np.asarray(tgamma_N, dtype=float)


def test_net_growth_has_the_wlrm_turning_points():
    # Burstow's WLRM: net damage peaks at 65 N and is zero at 175 N (wear and RCF balance).
    peak = minimize_scalar(lambda t: -net_depth_growth_mm(t), bounds=(16.0, 170.0),
                           method="bounded", options={"xatol": 1e-3}).x
    assert peak == pytest.approx(DEFAULT.wlrm_peak_N, abs=0.5)
    # Zero to 1 % of the wear there (the defaults carry three significant figures).
    wear_at_balance = KAPPA_MM_PER_N * DEFAULT.wlrm_zero_N
    assert net_depth_growth_mm(DEFAULT.wlrm_zero_N) == pytest.approx(0.0,
                                                                     abs=0.01 * wear_at_balance)
    # Growth outruns wear between the threshold and the balance, wear wins above it.
    t = np.array([20.0, 40.0, 100.0, 170.0, 180.0, 250.0, 400.0])
    assert np.all((net_depth_growth_mm(t) > 0) == (t < DEFAULT.wlrm_zero_N))
    assert net_depth_growth_mm(10.0) < 0.0  # below the energy index's threshold: wear only


def test_defaults_are_the_calibrated_values():
    beta = wlrm_consistent_beta()
    assert DEFAULT.fatigue_beta_ei == pytest.approx(beta, abs=5e-4)
    assert DEFAULT.fatigue_alpha_ei == pytest.approx(wlrm_consistent_alpha(KAPPA_MM_PER_N),
                                                     rel=5e-3)


def test_beta_solves_the_peak_condition_for_other_turning_points():
    params = DamageParameters(wlrm_peak_N=80.0, wlrm_zero_N=220.0)
    beta = wlrm_consistent_beta(params)
    alpha = wlrm_consistent_alpha(3e-8, beta, params)
    tuned = DamageParameters(wlrm_peak_N=80.0, wlrm_zero_N=220.0, fatigue_beta_ei=beta,
                             fatigue_alpha_ei=alpha)
    peak = minimize_scalar(lambda t: -net_depth_growth_mm(t, tuned, 3e-8), bounds=(16.0, 215.0),
                           method="bounded", options={"xatol": 1e-3}).x
    assert 0.0 < beta < 1.0 and peak == pytest.approx(80.0, abs=0.5)
    assert net_depth_growth_mm(220.0, tuned, 3e-8) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: wlrm_consistent_alpha(0.0), "the wear per T-gamma must be > 0 mm/N"),
    (lambda: wlrm_consistent_beta(DamageParameters(ei_threshold_N=70.0)),
     "the WLRM's peak must lie between"),
])
def test_bad_calibration_input_is_one_line(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_the_chains_wear_per_tgamma_is_still_the_calibrations():
    """kappa measured again on a few scenarios: the calibration must follow the wear model."""
    patches = []
    for vehicle, radius in (("passenger", 600.0), ("passenger", 1100.0), ("freight", 800.0),
                            ("commuter", 1500.0)):
        speed = min(160.0, math.sqrt(150.0 * radius / 11.8))
        patches += patch_records(Scenario(vehicle=vehicle, radius_m=radius, cant_mm=80.0,
                                          speed_kmh=speed))
    tgammas = np.array([p["tgamma_N"] for p in patches])
    centre = np.array([p["depth_mm"][np.argmax(p["load_share"])] for p in patches])
    band = (tgammas >= 15.0) & (tgammas < 200.0)
    assert band.sum() > 100
    assert np.median(centre[band] / tgammas[band]) == pytest.approx(KAPPA_MM_PER_N, rel=0.25)


def test_patch_records_are_the_patches_the_rails_sum():
    scenario = Scenario(vehicle="freight", radius_m=800.0, cant_mm=80.0, speed_kmh=90.0)
    patches = patch_records(scenario)
    result = simulate(scenario).to_dict()
    # The weighted sums of the records are the rails' expectations per axle passage.
    for rail, prefix in (("high", ""), ("low", "low_")):
        on_rail = [p for p in patches if p["rail"] == rail]
        for field, name in (("wear_area_mm2", "wear_area_mm2"), ("di", "di_per_axle")):
            total = sum(p["weight"] * p[field] for p in on_rail)
            assert total == pytest.approx(result[prefix + name], rel=1e-12)
    with pytest.raises(ValueError, match="run_in_own is not supported"):
        patch_records(Scenario(rail_state="run_in_own"))
