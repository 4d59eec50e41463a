"""Benchmark: the surrogates' learning curve, held-out R² per target against training rows.

Nested training sets drawn from the converged rows of
``datasets/reference_lhs_20000.parquet`` (seed 3 of the default design
space) at :data:`SIZES` rows; every model is tested on all converged rows
of ``datasets/reference_lhs_2000.parquet`` (seed 2, an independent
hypercube).  The network recipe is :data:`RECIPE` (the one of
``benchmarks/bench_refine.py``), the targets the planner's twelve.
Printed: R² on the transformed scale (log or asinh, as the model chose)
per target and size, and the fit time per size; written: the figure
(``--figure``, default ``docs/figures/learning_curve.png``) with the
issue's accuracy goals as ticks at the right edge, so a user sees how many
scenarios a design space needs.

Run: ``python benchmarks/bench_learning_curve.py [--sizes ...] [--figure PNG]``
(about 15 minutes on 2 cores with the defaults).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pandas as pd

from bench_refine import RECIPE, TARGETS, training_rows

ROOT = Path(__file__).resolve().parents[1]
TRAIN = ROOT / "datasets" / "reference_lhs_20000.parquet"
TEST = ROOT / "datasets" / "reference_lhs_2000.parquet"
FIGURE = ROOT / "docs" / "figures" / "learning_curve.png"
SIZES = (250, 500, 1000, 2000, 4000, 8000, 16000)
#: Crack growth is zero where T-gamma stays below the energy index's threshold:
#: the test set holds zeros that a small training subset may not, and a log
#: transform chosen on it could not score them; asinh at every size, as the
#: default model is trained (``--transforms``).
TRANSFORMS = {"crack_growth_mm_per_MGT": "asinh", "low_crack_growth_mm_per_MGT": "asinh"}
#: Held-out R² the default model is to reach (transformed scale).
GOALS = {**{f"{rail}{name}": 0.98 for rail in ("", "low_")
            for name in ("wear_area_mm2", "tgamma_N")},
         **{f"{rail}{name}": 0.97 for rail in ("", "low_")
            for name in ("di_per_axle", "crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT")}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--figure", type=Path, default=FIGURE)
    args = parser.parse_args()

    import surrogates

    X, y = training_rows(TRAIN)
    X_test, y_test = training_rows(TEST)
    print(f"machine: {os.cpu_count()} cores; training rows from {TRAIN.name} ({len(X)} "
          f"converged), held out {TEST.name} ({len(X_test)} converged); recipe {RECIPE}",
          flush=True)
    parts = []
    for size in args.sizes:
        start = time.perf_counter()
        model = surrogates.NeuralSurrogate(seed=args.seed, transforms=TRANSFORMS, **RECIPE)
        part = surrogates.learning_curve(model, X, y, sizes=(size,), seed=args.seed,
                                         test=(X_test, y_test))
        parts.append(part)
        print(f"  {size:6d} rows: fitted and tested in {time.perf_counter() - start:.0f} s",
              flush=True)
    curve = pd.concat(parts, ignore_index=True)
    table = curve.pivot(index="target", columns="n_train", values="r2_transformed")
    pd.set_option("display.width", 200)
    print("\nheld-out R² (transformed scale) per training rows:")
    print(table.loc[TARGETS].to_string(float_format=lambda v: f"{v:.3f}"))
    path = surrogates.learning_curve_plot(
        curve, args.figure, goals=GOALS,
        title=f"Learning curve: {RECIPE['ensemble']} x {RECIPE['hidden']} network ensembles, "
              f"tested on {len(X_test)} scenarios of another seed (ticks: goals)")
    print(f"\nfigure: {path}")


if __name__ == "__main__":
    main()
