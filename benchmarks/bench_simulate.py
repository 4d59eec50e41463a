"""Benchmark: highfi.simulate per scenario, and its convergence over the default space.

Draws N Latin-hypercube scenarios of ``datasets/default_space.toml`` (the DOE
spec), runs :func:`highfi.simulate` on each on one core, and prints

- the first call's time (compilation, or loading Numba's cache),
- the converged share, with the non-converged scenarios listed,
- the median and 90th-percentile wall time per scenario after compilation and
  its breakdown: contact geometry (table per crown-wear level, cached, then
  interpolated), equilibrium (the curving solver) and damage post-processing;
- the same for a second pass over the same scenarios, with every contact
  table they need built (the steady state of a design of experiments,
  which builds nearly all the tables of its space in its first minutes);

then compares the curving solver's local method, MINPACK's hybrid Powell
method (``scipy.optimize.root(method="hybr")``,
:func:`highfi.curving.solver.hybrid_powell`), with Levenberg-Marquardt
(:func:`highfi.curving.solver.levenberg_marquardt`) on the same compiled
residual and Jacobian, inside the same restarts and continuation
(:func:`highfi.curving.solver.equilibrium`), over a fixed set of scenarios:
every 25th row of ``datasets/reference_lhs_1000.parquet`` and hard cases
(R 150 m freight and heavy haul, straight track), and with
``--solver-samples N`` on N samples of the default space.  It prints each
method's first call (compilation or cache load), converged share, median,
mean and 90th-percentile time per equilibrium and the ratios, measured in
the same run, the same for hybr followed by Levenberg-Marquardt where hybr
fails, and the scenarios where both converge to different equilibria (the
reason :func:`highfi.curving.solve_curving` tries Levenberg-Marquardt first
and the hybrid method only where it fails,
:data:`highfi.curving.solver.LOCAL_SOLVERS`).

Targets: at least 99.5 % converged over 2000 samples; at most 20 ms per
scenario (stretch 5 ms).

Run: ``python benchmarks/bench_simulate.py [--n 2000] [--seed 7]
[--solver-samples 0]`` (``--n 0`` runs the solver comparison alone).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

DATASETS = Path(__file__).resolve().parents[1] / "datasets"
SPEC = DATASETS / "default_space.toml"
REFERENCE = DATASETS / "reference_lhs_1000.parquet"
#: Hard equilibria added to the reference rows of the solver comparison.
HARD_SCENARIOS = (
    dict(vehicle="freight", radius_m=150.0, speed_kmh=40.0, cant_mm=100.0),
    dict(vehicle="freight", radius_m=150.0, speed_kmh=30.0, cant_mm=150.0, friction=0.5,
         kx_MN_per_m=40.0, ky_MN_per_m=10.0),
    dict(vehicle="heavy_haul", radius_m=150.0, speed_kmh=40.0, cant_mm=100.0),
    dict(vehicle="heavy_haul", radius_m=300.0, speed_kmh=60.0, cant_mm=60.0, rail_wear_mm=3.0),
    dict(vehicle="passenger", radius_m=float("inf"), speed_kmh=160.0, cant_mm=0.0),
    dict(vehicle="commuter", radius_m=float("inf"), speed_kmh=120.0, cant_mm=0.0),
)
FIELDS = ("vehicle", "axle_load_kN", "radius_m", "speed_kmh", "kx_MN_per_m", "ky_MN_per_m",
          "cant_mm", "friction", "hardness_HB", "rail_wear_mm", "lubrication")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--solver-samples", type=int, default=0,
                        help="samples of the default space for the solver comparison")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, one used")
    if args.n > 0:
        bench_simulate(args.n, args.seed)
    compare_solvers(args.solver_samples, args.seed)


def bench_simulate(n: int, seed: int) -> None:
    """Time :func:`highfi.simulate` on ``n`` samples of the default space."""
    from highfi import Scenario, simulate
    from highfi.doe import load_space, sample

    frame = sample(load_space(SPEC), n, seed)
    scenarios = [Scenario(**{k: row[k] for k in FIELDS if k in row})
                 for row in frame.to_dict("records")]
    start = time.perf_counter()
    simulate(Scenario(radius_m=600.0, speed_kmh=80.0, cant_mm=60.0))
    print(f"{len(scenarios)} scenarios of {SPEC.name}, seed {seed}")
    print(f"first call (compile or cache load, first contact tables): "
          f"{time.perf_counter() - start:.2f} s")

    wall_ms, stages, failed = _timed_pass(simulate, scenarios)
    share = 1 - len(failed) / len(scenarios)
    print(f"converged: {share * 100:.2f} % ({len(scenarios) - len(failed)} of {len(scenarios)}; "
          f"target >= 99.5 %)")
    for n, s, residual in failed:
        print(f"  not converged #{n}: {s.vehicle}, R {s.radius_m:.0f} m, {s.speed_kmh:.0f} km/h, "
              f"cant {s.cant_mm:.0f} mm, Q {s.axle_load_kN:.0f} kN, kx {s.kx_MN_per_m:.2f}, "
              f"ky {s.ky_MN_per_m:.2f} MN/m, mu {s.friction:.2f}, wear {s.rail_wear_mm:.1f} mm, "
              f"{s.lubrication}: residual {residual:.1e}")
    print(f"wall time per scenario: median {np.median(wall_ms):.1f} ms, 90th percentile "
          f"{np.percentile(wall_ms, 90):.1f} ms, mean {wall_ms.mean():.1f} ms "
          f"(target <= 20 ms, stretch 5 ms)")
    _print_stages(stages)
    # The same scenarios with their contact tables built: a design of
    # experiments' steady state, once the first scenarios have built the tables.
    again_ms, stages, _ = _timed_pass(simulate, scenarios)
    print(f"the same scenarios again, contact tables built: median {np.median(again_ms):.1f} ms, "
          f"90th percentile {np.percentile(again_ms, 90):.1f} ms, mean {again_ms.mean():.1f} ms "
          f"(first pass / second, medians: x{np.median(wall_ms) / np.median(again_ms):.1f})")
    _print_stages(stages)


def _timed_pass(simulate, scenarios):
    """Each scenario simulated once: wall times [ms], per-stage times [ms] and the
    (index, scenario, residual) of those not converged."""
    wall, stages, failed = [], {"geometry": [], "equilibrium": [], "damage": []}, []
    for n, scenario in enumerate(scenarios):
        t0 = time.perf_counter()
        result = simulate(scenario)
        wall.append(time.perf_counter() - t0)
        for stage, ms in result.timing_ms.items():
            stages[stage].append(ms)
        if not result.converged:
            failed.append((n, scenario, result.residual))
    return np.array(wall) * 1e3, stages, failed


def _print_stages(stages) -> None:
    for stage, values in stages.items():
        print(f"  {stage:12s} median {np.median(values):6.2f} ms   mean {np.mean(values):6.2f} ms")


def solver_scenarios():
    """The reference rows (every 25th) and :data:`HARD_SCENARIOS` as Scenarios."""
    from highfi.inputs import INPUT_COLUMNS
    from highfi.scenario import Scenario

    frame = pd.read_parquet(REFERENCE)
    columns = [c for c in INPUT_COLUMNS if c in frame.columns]
    rows = frame[columns].iloc[::25].to_dict("records")
    return [Scenario(**row) for row in rows] + [Scenario(**row) for row in HARD_SCENARIOS]


def compare_solvers(samples: int, seed: int, repeats: int = 3) -> None:
    """Levenberg-Marquardt against hybr in the same restarts and continuation.

    On the fixed scenarios the two run in turn, ``repeats`` times, and each
    keeps its fastest time there, so that both see the same load on the
    machine; on ``samples`` draws of the default space, once each.  Hybr
    followed by Levenberg-Marquardt where hybr fails: its share and times
    follow from the two runs.
    """
    from highfi.assumptions import ModelAssumptions
    from highfi.curving import POINT_FIELDS, contact_work, equilibrium, geometry_table
    from highfi.curving.solver import hybrid_powell, initial_state, levenberg_marquardt
    from highfi.curving_inputs import scenario_curving_parameters
    from highfi.scenario_geometry import scenario_geometry
    from highfi.vehicle import preset

    work = contact_work(20, 20)
    points = np.zeros((2, 2, 2, len(POINT_FIELDS)))
    methods = {"hybr": hybrid_powell, "levenberg-marquardt": levenberg_marquardt}

    def cases(scenarios):
        return [(scenario_curving_parameters(s, ModelAssumptions()),
                 geometry_table(scenario_geometry(s, preset(s.vehicle).wheel_radius_m)))
                for s in scenarios]

    def race(cases, repeats):
        wall = {name: np.full(len(cases), np.inf) for name in methods}
        worst = {name: np.zeros(len(cases)) for name in methods}
        state = {name: np.zeros((len(cases), 6)) for name in methods}
        for n, (P, table) in enumerate(cases):
            for _ in range(repeats):
                for name, local in methods.items():
                    start = time.perf_counter()
                    state[name][n], _, worst[name][n] = equilibrium(
                        initial_state(P), P, table, work, points, local)
                    wall[name][n] = min(wall[name][n], time.perf_counter() - start)
        return wall, worst, state

    fixed = cases(solver_scenarios())
    first = {}
    for name, local in methods.items():
        P, table = fixed[0]
        start = time.perf_counter()
        equilibrium(initial_state(P), P, table, work, points, local)
        first[name] = time.perf_counter() - start
    print("solver comparison, first calls (compile or cache load): "
          + ", ".join(f"{name} {seconds:.2f} s" for name, seconds in first.items()))
    print(f"{len(fixed)} fixed scenarios ({len(HARD_SCENARIOS)} hard), fastest of {repeats} "
          f"runs each, in turn:")
    _report(*race(fixed, repeats))
    if samples > 0:
        from highfi.doe import load_space, sample
        from highfi.scenario import Scenario

        frame = sample(load_space(SPEC), samples, seed)
        drawn = [Scenario(**{k: row[k] for k in FIELDS if k in row})
                 for row in frame.to_dict("records")]
        print(f"{samples} scenarios of {SPEC.name}, seed {seed}, once each:")
        _report(*race(cases(drawn), 1))


def _report(wall: dict, worst: dict, state: dict) -> None:
    """Print each method's converged share and times, the ratios, and where the two
    methods, both converged, reach different equilibria."""
    from highfi.curving import CONVERGED_RESIDUAL

    hybr_ok = worst["hybr"] < CONVERGED_RESIDUAL
    shipped = wall["hybr"] + np.where(hybr_ok, 0.0, wall["levenberg-marquardt"])
    rows = {name: (worst[name] < CONVERGED_RESIDUAL, wall[name]) for name in wall}
    rows["hybr, then levenberg-marquardt"] = (
        hybr_ok | (worst["levenberg-marquardt"] < CONVERGED_RESIDUAL), shipped)
    for name, (converged, seconds) in rows.items():
        ms = seconds * 1e3
        failed = np.flatnonzero(~converged).tolist()
        print(f"  {name:31s} converged {converged.mean() * 100:6.2f} % (failed: "
              f"{failed or 'none'}); median {np.median(ms):6.2f} ms, mean {ms.mean():6.2f} ms, "
              f"90th percentile {np.percentile(ms, 90):6.2f} ms")
    for name in wall:
        print(f"  {name:31s} largest scaled residual: median {np.median(worst[name]):.1e}")
    both = ((worst["hybr"] < CONVERGED_RESIDUAL)
            & (worst["levenberg-marquardt"] < CONVERGED_RESIDUAL))
    # Shifts [m] and yaws [rad] of the two wheelsets: apart by more than 0.01 mm or
    # 0.01 mrad is another equilibrium, not the same one to another tolerance.
    gap = np.abs(state["hybr"] - state["levenberg-marquardt"])[:, [0, 1, 3, 4]]
    other = both & (gap > 1e-5).any(axis=1)
    print(f"  both converged to different equilibria (shift or yaw apart by more than "
          f"0.01 mm or 0.01 mrad): {other.sum()} of {both.sum()} "
          f"({np.flatnonzero(other).tolist() or 'none'})")
    lm = wall["levenberg-marquardt"]
    print(f"  hybr / levenberg-marquardt: ratio of median times "
          f"{np.median(wall['hybr']) / np.median(lm):.2f}, of mean times "
          f"{wall['hybr'].mean() / lm.mean():.2f}, median of per-scenario ratios "
          f"{np.median(wall['hybr'] / lm):.2f}")


if __name__ == "__main__":
    main()
