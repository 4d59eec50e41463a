"""Benchmark: does a multi-fidelity correction bring the quasi-static tier to the dynamic one?

Runs the same Latin-hypercube scenarios of ``datasets/default_space.toml``
(``--n``, seed ``--seed``) through both tiers with the DOE runner:
the quasi-static tier (``highfi.simulate_batch``: the fleet's wheels, the
class's contact scatter, run-in rails, what the surrogates learn) and the
time-domain tier through each scenario's test track
(``magicwear doe run --tier dynamic-curve``: the circular curve's damage).
The scenarios that converged in both are split: the first ``--train`` fit a
:class:`surrogates.fidelity.FidelityCorrection` (a second-order polynomial
of each target's log ratio), the rest are held out.  For each target it
prints, on the held-out scenarios, the R² of the dynamic tier's log values
(floored as the correction floors them) predicted by the quasi-static
tier's, and by the corrected ones, and the median factor between them.

The datasets are written to ``--folder`` and reused by later runs given the
same folder (a design of experiments resumes what it finds there, whatever
code simulated it, so give a new folder after the simulator changes); by
default they go to a temporary folder, simulated afresh.

Run: ``python benchmarks/bench_fidelity.py [--n 240] [--train 160] [--seed 21]``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from highfi.doe import run as run_doe
from highfi.dynamics.fidelity import curve_batch
from highfi.inputs import DOE_INPUTS
from surrogates.fidelity import CORRECTED_TARGETS, FidelityCorrection

SPEC = Path(__file__).resolve().parents[1] / "datasets" / "default_space.toml"


def r2(truth: np.ndarray, estimate: np.ndarray) -> float:
    return float(1.0 - np.sum((truth - estimate) ** 2) / np.sum((truth - truth.mean()) ** 2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=240)
    parser.add_argument("--train", type=int, default=160)
    parser.add_argument("--seed", type=int, default=21)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--folder", type=Path, default=None,
                        help="folder of the two datasets, reused if they are there "
                             "(default: a temporary folder)")
    args = parser.parse_args()
    if args.folder is None:
        with tempfile.TemporaryDirectory() as folder:
            report(args, Path(folder))
    else:
        args.folder.mkdir(parents=True, exist_ok=True)
        report(args, args.folder)


def report(args, folder: Path) -> None:
    """Simulate (or read) both tiers' datasets in ``folder`` and print the comparison."""
    paths = {}
    for tier, simulate in (("quasi_static", None), ("dynamic_curve", curve_batch)):
        paths[tier] = run_doe(SPEC, args.n, args.seed,
                              folder / f"{tier}_{args.n}_{args.seed}.parquet",
                              workers=args.workers, simulate=simulate, progress=False)
    low, high = (pd.read_parquet(paths[tier]).set_index("scenario_id")
                 for tier in ("quasi_static", "dynamic_curve"))
    both = low.index[low["converged"] & high["converged"]]
    print(f"{args.n} scenarios (seed {args.seed}): {len(both)} converged in both tiers "
          f"({int((~high['converged']).sum())} dynamic runs did not: diverged or hunting)")
    train, test = both[:args.train], both[args.train:]
    inputs = [name for name in low.columns if name in DOE_INPUTS]
    correction = FidelityCorrection().fit(low.loc[train, inputs], high.loc[train],
                                          low.loc[train])
    corrected = correction.predict(low.loc[test, inputs], low.loc[test])
    print(f"fitted on {len(train)}, held out {len(test)}; R² of the dynamic tier's log values "
          f"on the held-out scenarios:")
    print(f"  {'target':30s} {'quasi-static':>13s} {'corrected':>10s} "
          f"{'median dynamic / quasi-static':>30s}")
    for name in CORRECTED_TARGETS:
        floor = correction.floors_[name]
        truth = np.log(np.maximum(high.loc[test, name].to_numpy(float), floor))
        before = np.log(np.maximum(low.loc[test, name].to_numpy(float), floor))
        after = np.log(np.maximum(corrected[name].to_numpy(float), floor))
        print(f"  {name:30s} {r2(truth, before):13.3f} {r2(truth, after):10.3f} "
              f"{float(np.exp(np.median(truth - before))):30.3g}")


if __name__ == "__main__":
    main()
