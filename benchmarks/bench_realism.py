"""Benchmark: the simulator against the field envelope, its smoothness and the cost of realism.

Prints, for the single-point laboratory chain (ideal track, one new S1002,
Jendel's laboratory map: the shipped default) and for the realism
configuration (QN1 contact scatter, the vehicle preset's wheel population,
``DamageParameters.field()``), measured in the same run on one core:

1. the field envelope (``shared/docs/realism.md``): high- and
   low-rail natural wear [mm/MGT] of passenger, commuter and freight traffic
   at R 300, 600, 1100 and 2500 m (dry R260, cant 80 mm, 70 mm of cant
   deficiency, speed at most 160 km/h), whether crack growth outruns wear,
   and how many of the 24 points lie inside the envelope;
2. smoothness: over a passenger radius sweep in 2 % steps from R 500 to
   R 1500 m, the largest ratio between neighbouring results of worn area,
   T-gamma, damage index, natural wear and crack growth (the aim is at
   most 1.3 where the values are not near zero);
3. time per scenario: the first call (compilation or cache load, contact
   tables), then the median and 90th percentile over the sweep, and the
   ratio of the realism configuration's median to the default chain's.

Run: ``python benchmarks/bench_realism.py [--sweep-points 56]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

#: (radius [m], high-rail band low and high, low-rail limit) [mm/MGT], realism.md's table.
BANDS = ((300, 0.05, 0.5, 0.1), (600, 0.02, 0.2, 0.05), (1100, 0.005, 0.05, 0.03),
         (2500, 0.0, 0.02, 0.02))
VEHICLES = ("passenger", "commuter", "freight")
SMOOTH_COLUMNS = ("wear_area_mm2", "tgamma_N", "di_per_axle", "natural_wear_mm_per_MGT",
                  "crack_growth_mm_per_MGT")
CANT_MM, DEFICIENCY_MM = 80.0, 70.0


def speed_kmh(radius_m: float) -> float:
    """Speed at 70 mm of cant deficiency on 80 mm of cant, at most 160 km/h."""
    return min(160.0, math.sqrt((CANT_MM + DEFICIENCY_MM) * radius_m / 11.8))


def configurations():
    from highfi import DamageParameters
    return {"default chain": ({}, DamageParameters.laboratory()),
            "realism (QN1, fleet, field)": ({"track_quality": "QN1",
                                             "wheel_population": "fleet"},
                                            DamageParameters.field())}


def run(vehicle, radius_m, fields, params):
    from highfi import Scenario, simulate
    scenario = Scenario(vehicle=vehicle, radius_m=float(radius_m), cant_mm=CANT_MM,
                        speed_kmh=speed_kmh(radius_m), friction=0.4, hardness_HB=280.0,
                        lubrication="dry", **fields)
    start = time.perf_counter()
    result = simulate(scenario, params)
    return result, (time.perf_counter() - start) * 1e3


def envelope(name, fields, params) -> None:
    print(f"\n{name}: natural wear against the field envelope [mm/MGT]")
    print(f"{'vehicle':10s} {'R [m]':>6s} {'high':>9s} {'band':>12s} {'low':>9s} {'max':>6s} "
          f"{'crack':>9s}  crack>wear  converged")
    inside = 0
    for vehicle in VEHICLES:
        for radius, lo, hi, low_hi in BANDS:
            r = run(vehicle, radius, fields, params)[0]
            high, low = r.natural_wear_mm_per_MGT, r.low_natural_wear_mm_per_MGT
            inside += (lo <= high <= hi) + (low <= low_hi)
            print(f"{vehicle:10s} {radius:6d} {high:9.3g} {lo:5g}-{hi:<6g} {low:9.3g} "
                  f"{low_hi:6g} {r.crack_growth_mm_per_MGT:9.3g}  "
                  f"{'yes' if r.crack_growth_mm_per_MGT > high else 'no':10s}  {r.converged}")
    print(f"{inside} of {2 * len(VEHICLES) * len(BANDS)} envelope points inside")


def sweep(name, fields, params, points) -> list[float]:
    radii = 500.0 * 1.02 ** np.arange(points)
    rows, times = [], []
    for radius in radii:
        result, ms = run("passenger", radius, fields, params)
        rows.append(result.to_dict())
        times.append(ms)
    print(f"\n{name}: passenger radius sweep R {radii[0]:.0f}-{radii[-1]:.0f} m in 2 % steps")
    for column in SMOOTH_COLUMNS:
        values = np.array([row[column] for row in rows], dtype=float)
        floor = 1e-3 * np.nanmax(np.abs(values))
        a, b = np.abs(values[:-1]), np.abs(values[1:])
        keep = (a > floor) & (b > floor)
        ratio = np.max(np.maximum(a, b)[keep] / np.minimum(a, b)[keep]) if keep.any() \
            else math.nan
        print(f"  {column:28s} largest neighbour ratio x{ratio:.2f}")
    print(f"  time per scenario: median {np.median(times):.0f} ms, "
          f"90th percentile {np.percentile(times, 90):.0f} ms")
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep-points", type=int, default=56,
                        help="radii of the 2 %% sweep from R 500 m (56 reach R 1500 m)")
    args = parser.parse_args()
    start = time.perf_counter()
    for fields, params in configurations().values():
        run("passenger", 600.0, fields, params)
    print(f"first calls (compile or cache load, every contact table): "
          f"{time.perf_counter() - start:.1f} s")
    medians = {}
    for name, (fields, params) in configurations().items():
        envelope(name, fields, params)
        medians[name] = float(np.median(sweep(name, fields, params, args.sweep_points)))
    default, realism = medians.values()
    print(f"\nrealism configuration / default chain, median time per scenario: "
          f"x{realism / default:.1f}")


if __name__ == "__main__":
    main()
