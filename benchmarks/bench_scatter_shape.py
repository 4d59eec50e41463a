"""Benchmark: the contact scatter's shape in curves, quasi-static against the time-domain tier.

For every vehicle preset in curves of R 600, 1100, 1500, 2500 and 4000 m (80 mm of
cant, 70 mm of cant deficiency, speed at most 160 km/h, QN1, one new S1002
on the run-in table's rails) prints:

- the time-domain tier's (:func:`highfi.dynamics.run`, three seeds of 500 m
  of circular curve after its transition, the first 30 m of it left out)
  standard deviation of the leading wheelset's shift to the rails on the
  high rail, its 16th and 84th percentiles about the median and its 5th and
  95th about the mean;
- the straight-track standard deviation of the scatter table (what the
  quasi-static tier applied about the equilibrium before it followed the
  curve);
- the quasi-static tier's seven offset states (``highfi.simulate``'s
  ``node_records``: the offsets mapped onto the curve's rolling-radius
  difference by :mod:`highfi.scatter_shape`, held at the flange limit), the
  leading wheelset's shift from its equilibrium: their standard deviation,
  the second and sixth nodes' (the 16th and 84th percentiles' bins) and
  the first and seventh nodes' (the outer bins, whose means lie at the 5.7th
  and 94.3rd percentiles of a normal distribution) about the nodes' mean;

and the geometric mean and largest ratio between each spread and the
time-domain one.  151 s on one core here (beside a training run), Numba's cache warm.

Run: ``python benchmarks/bench_scatter_shape.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

import highfi
from highfi.dynamics import Track, run
from highfi.vehicle import PRESETS

RADII_M = (600.0, 1100.0, 1500.0, 2500.0, 4000.0)
SEEDS = (1, 2, 3)
CANT_MM = 80.0
CURVE_M = 500.0
# Start of the circular curve left out of the time-domain statistics [m].
SETTLING_M = 30.0


def speed_kmh(radius_m: float) -> float:
    """Speed of 70 mm of cant deficiency at 80 mm of cant, at most 160 km/h."""
    return min(160.0, math.sqrt((CANT_MM + 70.0) * radius_m / 11.8))


def leading_wheelset_rows(vehicle: str, radius_m: float) -> pd.DataFrame:
    """The leading wheelset's output rows (both rails) over the circular curve, every seed
    (:func:`highfi.dynamics.run`'s ``wheels``, the first :data:`SETTLING_M` left out)."""
    rows = []
    for seed in SEEDS:
        result = run(vehicle, Track.curve(radius_m, CANT_MM, curve_m=CURVE_M,
                                          track_quality="QN1", seed=seed),
                     speed_kmh(radius_m), rail_state="run_in", output_step_m=0.5)
        start, end = [s[1:] for s in result.track.sections if s[0] == "curve"][0]
        wheels = result.wheels
        rows.append(wheels[(wheels.wheelset == 1) & (wheels.s_m >= start + SETTLING_M)
                           & (wheels.s_m <= end)])
    return pd.concat(rows, ignore_index=True)


def time_domain_shifts_mm(vehicle: str, radius_m: float) -> np.ndarray:
    """The leading wheelset's shift to the rails over the circular curve, every seed."""
    rows = leading_wheelset_rows(vehicle, radius_m)
    return rows.loc[rows.rail == "high", "shift_to_rail_mm"].to_numpy()


def mapped_shifts_mm(vehicle: str, radius_m: float) -> tuple[np.ndarray, float]:
    """The quasi-static offset states' shifts of the leading wheelset from its
    equilibrium [mm] (one new S1002), and the table's sigma [mm]."""
    scenario = highfi.Scenario(vehicle=vehicle, radius_m=radius_m, cant_mm=CANT_MM,
                               speed_kmh=speed_kmh(radius_m), wheel_population="single",
                               track_quality="QN1")
    result = highfi.simulate(scenario)
    shifts = np.array([node["shift_mm"] for node in result.node_records])
    return shifts - result.values["lateral_shift_mm"], scenario.lateral_sigma_mm


def main() -> None:
    start = time.perf_counter()
    print("| preset | R [m] | time domain: std [mm] | 16th / 84th about the median [mm] | "
          "5th / 95th about the mean [mm] | straight track [mm] | mapped: std [mm] | "
          "2nd / 6th node [mm] | 1st / 7th node about the mean [mm] |")
    print("|---|---|---|---|---|---|---|---|---|")
    mapped_logs, straight_logs = [], []
    for vehicle in PRESETS:
        for radius in RADII_M:
            dynamic = time_domain_shifts_mm(vehicle, radius)
            p5, p16, p50, p84, p95 = np.percentile(dynamic, [5, 16, 50, 84, 95])
            offsets, sigma = mapped_shifts_mm(vehicle, radius)
            spread, reference = float(offsets.std()), float(dynamic.std())
            mapped_logs.append(math.log(spread / reference))
            straight_logs.append(math.log(sigma / reference))
            mean, nodes_mean = float(dynamic.mean()), float(offsets.mean())
            print(f"| {vehicle} | {radius:.0f} | {reference:.2f} | {p16 - p50:+.2f} / "
                  f"{p84 - p50:+.2f} | {p5 - mean:+.2f} / {p95 - mean:+.2f} | {sigma:.2f} | "
                  f"{spread:.2f} | {offsets[1]:+.2f} / {offsets[5]:+.2f} | "
                  f"{offsets[0] - nodes_mean:+.2f} / {offsets[-1] - nodes_mean:+.2f} |")
    for name, logs in (("mapped", mapped_logs), ("straight track", straight_logs)):
        logs = np.array(logs)
        print(f"{name}: spread / time domain's, geometric mean of |log| "
              f"x{math.exp(np.mean(np.abs(logs))):.2f}, "
              f"largest x{math.exp(np.max(np.abs(logs))):.2f}")
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
