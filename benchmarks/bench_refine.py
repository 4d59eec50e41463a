"""Benchmark: adaptive sampling (``magicwear doe refine``) against more Latin hypercube.

At equal numbers of simulated scenarios, two training sets of the default
design space:

- **LHS only**: a Latin hypercube of ``1000 + R`` scenarios (seed
  ``--lhs-seed``, simulated here);
- **LHS + refinement**: the shipped ``datasets/reference_lhs_1000.parquet``
  (seed 1) plus ``R`` scenarios that ``magicwear doe refine`` chose with a
  network trained on those 1000 (where its ensemble disagrees most and
  where its grinding decision is most in doubt; simulated here).

The same network recipe (:data:`RECIPE`) is trained on each, and on the
1000 alone for reference, and every model is tested on the same held-out
scenarios: the converged rows of ``datasets/reference_lhs_2000.parquet``
(seed 2, an independent hypercube that neither set draws from).  Printed:
R² per target on the transformed scale (log worn area and T-gamma, asinh
rates), the grinding decision per rail (artificial removal needed:
crack growth above natural wear, both read as the planner reads them)
agreeing with the simulator, on all held-out rows and on those near the
boundary (the simulator's crack growth within a factor of 10 of its
natural wear), how many of the held-out scenarios that need removal each
model finds and how many it flags that do not (and how many of those
have both simulated rates below 0.001 mm/MGT); then the simulation and
training times.  Each seed (``--seeds``) trains its own networks and
draws its own refinement; the hypercube is one.

Run: ``python benchmarks/bench_refine.py [--refine R] [--workers K] [--work DIR]``
(about 15 minutes on 2 cores with the defaults).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

DATASETS = Path(__file__).resolve().parents[1] / "datasets"
BASE = DATASETS / "reference_lhs_1000.parquet"
TEST = DATASETS / "reference_lhs_2000.parquet"
SPACE = DATASETS / "default_space.toml"
#: The network trained on every set (smaller than the default model's, for time).
RECIPE = dict(hidden=(64, 64), epochs=1000, lr=2e-3, weight_decay=1e-3, batch_size=256,
              patience=100, ensemble=3)
#: Rates [mm/MGT] below which a decision moves less than 0.01 mm in 10 MGT: false
#: alarms where the simulator's crack growth and natural wear are both below it
#: are counted apart.
TINY_RATE = 1e-3
#: The planner's targets, both rails.
TARGETS = [f"{rail}{name}" for rail in ("", "low_") for name in (
    "crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT", "di_per_axle", "fi_surf", "tgamma_N",
    "wear_area_mm2")]


def training_rows(path: Path):
    """Inputs and targets of the converged, error-free rows of a dataset."""
    import surrogates

    dataset = surrogates.read_dataset(path)
    frame, _ = surrogates.valid_rows(dataset.frame)
    return frame[dataset.inputs], frame[TARGETS]


def fit(path: Path, seed: int):
    """The recipe fitted on a dataset, with its fit time [s]."""
    import surrogates

    X, y = training_rows(path)
    model = surrogates.NeuralSurrogate(seed=seed, **RECIPE)
    start = time.perf_counter()
    model.fit(X, y)
    return model, time.perf_counter() - start, len(X)


def scores(model, X_test, y_test) -> dict:
    """R² per target (transformed scale) and the decision per rail against the simulator."""
    import surrogates
    from planner.decisions import removal_needed

    predicted = pd.DataFrame(model.predict(X_test), columns=TARGETS, index=y_test.index)
    r2 = surrogates.metrics(y_test.to_numpy(), predicted.to_numpy(), model.transforms_,
                            TARGETS)["r2_transformed"]
    out = {name: float(r2[name]) for name in TARGETS}
    for rail in ("", "low_"):
        truth = removal_needed(y_test[f"{rail}crack_growth_mm_per_MGT"],
                               y_test[f"{rail}natural_wear_mm_per_MGT"])
        guess = removal_needed(predicted[f"{rail}crack_growth_mm_per_MGT"],
                               predicted[f"{rail}natural_wear_mm_per_MGT"])
        label = "high" if rail == "" else "low"
        crack = np.clip(y_test[f"{rail}crack_growth_mm_per_MGT"].to_numpy(), 0.0, None)
        wear = np.clip(y_test[f"{rail}natural_wear_mm_per_MGT"].to_numpy(), 0.0, None)
        near = (crack > 0.1 * wear) & (crack < 10.0 * wear)
        out[f"{label} decision agrees"] = float(np.mean(truth == guess))
        out[f"{label} agrees near boundary ({int(near.sum())})"] = float(
            np.mean(truth[near] == guess[near]))
        out[f"{label} removal found"] = f"{int(np.sum(truth & guess))} of {int(truth.sum())}"
        out[f"{label} false alarms"] = int(np.sum(guess & ~truth))
        tiny = (crack < TINY_RATE) & (wear < TINY_RATE)
        out[f"{label} false alarms, rates < {TINY_RATE:g}"] = int(np.sum(guess & ~truth & tiny))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--refine", type=int, default=1000, metavar="R",
                        help="scenarios added by refinement (and to the hypercube)")
    parser.add_argument("--lhs-seed", type=int, default=4)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1],
                        help="seeds of the networks and of the candidate pool")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--work", type=Path, default=None,
                        help="folder for the datasets and the choosing model (default: a "
                             "temporary one); datasets already there are reused")
    args = parser.parse_args()

    import surrogates
    from highfi.doe import run
    from planner.refine import refine_dataset

    work = args.work or Path(tempfile.mkdtemp(prefix="bench_refine_"))
    work.mkdir(parents=True, exist_ok=True)
    X_test, y_test = training_rows(TEST)
    n_base = len(training_rows(BASE)[0])
    print(f"machine: {os.cpu_count()} cores, {args.workers} workers; held out: {TEST.name}, "
          f"{len(X_test)} converged rows; base {BASE.name} ({n_base} converged); "
          f"R = {args.refine}; recipe {RECIPE}; work folder {work}", flush=True)

    lhs = work / f"lhs_{1000 + args.refine}_seed{args.lhs_seed}.parquet"
    start = time.perf_counter()
    run(SPACE, 1000 + args.refine, args.lhs_seed, lhs, workers=args.workers, progress=False)
    print(f"simulated: hypercube of {1000 + args.refine} in {time.perf_counter() - start:.0f} s "
          f"(sampling included; 0 s if it was there)", flush=True)
    pd.set_option("display.width", 200)
    for seed in args.seeds:
        chooser, chooser_s, _ = fit(BASE, seed)
        chooser_path = work / f"chooser_seed{seed}"
        if not chooser_path.exists():
            surrogates.save(chooser, chooser_path)
        refined = work / f"lhs_1000_refined_{args.refine}_seed{seed}.parquet"
        start = time.perf_counter()
        if not refined.exists():
            refine_dataset(BASE, chooser_path, args.refine, seed=seed, out=refined,
                           workers=args.workers, progress=False)
        print(f"seed {seed}: refinement {time.perf_counter() - start:.0f} s (choice and "
              f"{args.refine} scenarios; 0 s if it was there)", flush=True)
        results, times = {"LHS 1000 (base)": scores(chooser, X_test, y_test)}, {}
        times["LHS 1000 (base)"] = chooser_s
        for label, path in ((f"LHS {1000 + args.refine}", lhs),
                            (f"LHS 1000 + refine {args.refine}", refined)):
            model, seconds, rows = fit(path, seed)
            label = f"{label} ({rows} rows)"
            results[label], times[label] = scores(model, X_test, y_test), seconds
        print(f"\nseed {seed}: held-out R² (transformed scale) and grinding decisions against "
              f"the simulator:")
        print(pd.DataFrame(results).to_string(float_format=lambda v: f"{v:.3f}"))
        print("fit times: " + "; ".join(f"{k} {v:.0f} s" for k, v in times.items()) + "\n",
              flush=True)


if __name__ == "__main__":
    main()
