"""Benchmark: the scatter's offset states, yaws held or re-steered, against the time domain.

At each offset of the quasi-static tier's contact scatter both wheelsets
are moved laterally; ``ModelAssumptions.scatter_resteers`` says whether
their yaw angles are then solved again (1: the bogie re-steers
quasi-statically at every offset) or kept at the equilibrium's (0, the
default: only the spins are solved).  This prints

1. why: one curve (``--vehicle``, ``--radius``; freight wagon in R2500
   by default, 80 mm of cant, 70 mm of deficiency, QN1, one new S1002 on
   the run-in table's rails), the time-domain tier's leading wheelset
   (:func:`highfi.dynamics.run`, three seeds) binned by its shift to the
   rails: the bins' mean angle of attack and high-rail T-gamma, beside
   the quasi-static offset states' shift, leading yaw and T-gamma in both
   variants;
2. the leading wheelset's T-gamma on both rails, both variants against the
   time-domain tier, for every preset in the curves of
   ``bench_scatter_shape.py`` (R 600, 1100, 1500, 2500 and 4000 m), and the
   geometric mean and largest factor between them;
3. over the shipped paired design (``datasets/fidelity_dynamic_curve.parquet``:
   480 default-space scenarios of seed 21 through the time-domain tier),
   the same scenarios through the quasi-static tier with one new S1002
   (the time domain's wheel) in both variants: per target the median
   factor to the time-domain tier and the standard deviation of the log
   ratio, on the scenarios converged in all three (values below 1e-3 of
   the target's largest left out).

About 4 min on one core with Numba's cache warm.

Run: ``python benchmarks/bench_offset_yaw.py [--vehicle freight] [--radius 2500]``.
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from bench_scatter_shape import CANT_MM, RADII_M, leading_wheelset_rows, speed_kmh

import highfi
from highfi.assumptions import ModelAssumptions
from highfi.inputs import INPUT_COLUMNS
from highfi.vehicle import PRESETS

DESIGN = Path(__file__).resolve().parents[1] / "datasets" / "fidelity_dynamic_curve.parquet"
VARIANTS = {"held": ModelAssumptions(), "re-steered": ModelAssumptions(scatter_resteers=1.0)}
TARGETS = ("tgamma_N", "wear_area_mm2", "natural_wear_mm_per_MGT", "crack_growth_mm_per_MGT",
           "di_per_axle")
BINS = 7
#: The time-domain runs of a curve, made once: parts 1 and 2 both use the freight's R2500.
curve_rows = functools.lru_cache(maxsize=None)(leading_wheelset_rows)


def curve_scenario(vehicle: str, radius_m: float) -> highfi.Scenario:
    """The benchmark's curve with one new S1002, as the time-domain tier runs it."""
    return highfi.Scenario(vehicle=vehicle, radius_m=radius_m, cant_mm=CANT_MM,
                           speed_kmh=speed_kmh(radius_m), wheel_population="single")


def why(vehicle: str, radius_m: float) -> None:
    rows = curve_rows(vehicle, radius_m)
    high = rows[rows.rail == "high"]
    edges = np.quantile(high.shift_to_rail_mm, np.linspace(0.0, 1.0, BINS + 1))
    bins = np.digitize(high.shift_to_rail_mm, edges[1:-1])
    print(f"1. {vehicle} in R{radius_m:.0f} m at {speed_kmh(radius_m):.0f} km/h, QN1, one new "
          f"S1002: the time-domain tier's leading wheelset in {BINS} equally full bins of its "
          "shift to the rails, and the quasi-static offset states")
    print("| time domain: shift [mm] | angle of attack [mrad] | T-gamma [N] |")
    print("|---|---|---|")
    for k in range(BINS):
        chosen = high[bins == k]
        print(f"| {chosen.shift_to_rail_mm.mean():+.2f} | {chosen.angle_of_attack_mrad.mean():.3f}"
              f" | {chosen.tgamma_N.mean():.1f} |")
    print(f"| mean {high.shift_to_rail_mm.mean():+.2f} | {high.angle_of_attack_mrad.mean():.3f} "
          f"| {high.tgamma_N.mean():.1f} |")
    for name, assumptions in VARIANTS.items():
        result = highfi.simulate(curve_scenario(vehicle, radius_m), assumptions=assumptions)
        print(f"quasi-static, yaws {name} (equilibrium shift "
              f"{result.values['lateral_shift_mm']:.2f} mm, yaw "
              f"{result.values['angle_of_attack_mrad']:.3f} mrad; T-gamma "
              f"{result.values['tgamma_N']:.1f} N):")
        print("| offset [mm] | shift [mm] | leading yaw [mrad] | T-gamma [N] |")
        print("|---|---|---|---|")
        for node in result.node_records:
            print(f"| {node['offset_mm']:+.2f} | {node['shift_mm']:+.2f} | "
                  f"{node['angle_of_attack_mrad']:.3f} | {node['tgamma_N']:.1f} |")


def presets_against_time_domain() -> None:
    print("\n2. the leading wheelset's T-gamma [N], quasi-static (one new S1002) against "
          "the time-domain tier (three seeds)")
    print("| preset | R [m] | time domain: high / low | held: high / low | "
          "re-steered: high / low |")
    print("|---|---|---|---|---|")
    logs = {name: [] for name in VARIANTS}
    for vehicle in PRESETS:
        for radius in RADII_M:
            rows = curve_rows(vehicle, radius)
            dynamic = [rows.loc[rows.rail == rail, "tgamma_N"].mean() for rail in ("high", "low")]
            line = f"| {vehicle} | {radius:.0f} | {dynamic[0]:.1f} / {dynamic[1]:.1f} |"
            for name, assumptions in VARIANTS.items():
                values = highfi.simulate(curve_scenario(vehicle, radius),
                                         assumptions=assumptions).values
                quasi = (values["tgamma_N"], values["low_tgamma_N"])
                logs[name] += [math.log(q / d) for q, d in zip(quasi, dynamic)]
                line += f" {quasi[0]:.1f} / {quasi[1]:.1f} |"
            print(line)
    for name, values in logs.items():
        values = np.abs(values)
        print(f"{name}: factor to the time domain, geometric mean x{math.exp(values.mean()):.2f}, "
              f"largest x{math.exp(values.max()):.2f}")


def design_against_time_domain() -> None:
    dynamic = pd.read_parquet(DESIGN)
    frame = dynamic[[c for c in INPUT_COLUMNS if c in dynamic.columns]].copy()
    frame["wheel_population"] = "single"
    quasi = {name: highfi.simulate_batch(frame, assumptions=a) for name, a in VARIANTS.items()}
    ok = dynamic.converged.to_numpy(bool).copy()
    for result in quasi.values():
        ok &= result.converged.to_numpy(bool)
    print(f"\n3. the paired design ({DESIGN.name}, {len(dynamic)} scenarios, {ok.sum()} converged "
          "in the time domain and both variants): quasi-static / time domain")
    print("| target | held: median factor | log sd | re-steered: median factor | log sd |")
    print("|---|---|---|---|---|")
    for rail in ("", "low_"):
        for target in TARGETS:
            name = rail + target
            reference = dynamic[name].to_numpy(float)[ok]
            line = f"| {name} |"
            for result in quasi.values():
                values = result[name].to_numpy(float)[ok]
                floor = 1e-3 * np.nanmax(np.abs(reference))
                keep = (values > floor) & (reference > floor)
                logs = np.log(values[keep] / reference[keep])
                line += f" x{math.exp(np.median(logs)):.2f} | {logs.std():.2f} |"
            print(line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="freight", choices=sorted(PRESETS))
    parser.add_argument("--radius", type=float, default=2500.0)
    args = parser.parse_args()
    start = time.perf_counter()
    why(args.vehicle, args.radius)
    presets_against_time_domain()
    design_against_time_domain()
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
