"""Benchmark: the chain's wear per T-gamma and the crack-growth law calibrated on it.

Simulates passenger, commuter and freight traffic in dry curves of R 300,
400, 600, 800, 1100, 1500 and 2500 m (cant 80 mm, 70 mm of cant deficiency,
speed at most 160 km/h; the defaults otherwise: QN1 scatter, the fleet's
wheels, the run-in table, the field set) and takes every contact patch
of every wheel state and offset (:func:`highfi.scenario_run.patch_records`).
Prints, per band of T-gamma, the median wear depth under the patch's
centre per newton of T-gamma and axle passage (``kappa``), then the
exponent and coefficient of the energy-index growth law that give growth
net of that wear the WLRM damage function's turning points
(:mod:`highfi.damage.growth_calibration`) beside the shipped defaults, and
the net growth against T-gamma that results.

Run: ``python benchmarks/bench_crack_calibration.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from highfi import Scenario
from highfi.damage import (DamageParameters, crack_depth_mm, energy_index_N,
                           fatigue_crack_growth_mm, wlrm_consistent_alpha, wlrm_consistent_beta)
from highfi.scenario_run import patch_records

RADII_M = (300.0, 400.0, 600.0, 800.0, 1100.0, 1500.0, 2500.0)
VEHICLES = ("passenger", "commuter", "freight")
BANDS_N = ((15, 40), (40, 65), (65, 100), (100, 175), (175, 250), (250, 400))
CALIBRATION_BAND_N = (15.0, 200.0)


def recorded_patches() -> list[dict]:
    """Every patch record of the benchmark's scenarios."""
    patches = []
    for vehicle in VEHICLES:
        for radius in RADII_M:
            speed = min(160.0, math.sqrt(150.0 * radius / 11.8))
            patches += patch_records(Scenario(vehicle=vehicle, radius_m=radius, cant_mm=80.0,
                                              speed_kmh=speed, friction=0.4, hardness_HB=280.0,
                                              lubrication="dry"))
    return patches


def main() -> None:
    start = time.perf_counter()
    patches = recorded_patches()
    tgammas = np.array([p["tgamma_N"] for p in patches])
    centre = np.array([p["depth_mm"][np.argmax(p["load_share"])] for p in patches])
    print(f"{len(patches)} patches of {len(VEHICLES) * len(RADII_M)} scenarios in "
          f"{time.perf_counter() - start:.1f} s")
    print(f"{'T-gamma [N]':>12s} {'patches':>8s} {'kappa median':>13s} {'25 %':>10s} "
          f"{'75 %':>10s}   [mm of wear under the centre per N and passage]")
    for low, high in BANDS_N:
        band = (tgammas >= low) & (tgammas < high)
        if band.any():
            ratio = centre[band] / tgammas[band]
            print(f"{low:5d}-{high:<6d} {band.sum():8d} {np.median(ratio):13.3g} "
                  f"{np.percentile(ratio, 25):10.3g} {np.percentile(ratio, 75):10.3g}")
    band = (tgammas >= CALIBRATION_BAND_N[0]) & (tgammas < CALIBRATION_BAND_N[1])
    kappa = float(np.median(centre[band] / tgammas[band]))
    beta = wlrm_consistent_beta()
    alpha = wlrm_consistent_alpha(kappa, beta)
    shipped = DamageParameters()
    print(f"\nkappa over {CALIBRATION_BAND_N[0]:g}-{CALIBRATION_BAND_N[1]:g} N: {kappa:.3g} mm/N")
    print(f"calibrated: beta {beta:.4f}, alpha {alpha:.4g} cycle/mm; shipped: beta "
          f"{shipped.fatigue_beta_ei:g}, alpha {shipped.fatigue_alpha_ei:.4g} cycle/mm "
          f"(x{shipped.fatigue_alpha_ei / alpha:.3f})")
    print("\nshipped law: depth growth and wear (kappa T-gamma) per passage")
    for t in (20.0, 30.0, 65.0, 100.0, 150.0, 175.0, 250.0, 330.0):
        growth = float(crack_depth_mm(fatigue_crack_growth_mm(energy_index_N(t), "EI")))
        print(f"  T-gamma {t:5.0f} N: growth {growth:.3g} mm, wear {kappa * t:.3g} mm, "
              f"growth / wear {growth / (kappa * t):.2f}")


if __name__ == "__main__":
    main()
