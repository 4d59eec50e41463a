"""Benchmark: does a multi-fidelity correction bring the quasi-static tier to the dynamic one?

Runs the same Latin-hypercube scenarios of ``datasets/default_space.toml``
(``--n``, seed ``--seed``) through both tiers with the DOE runner:
the quasi-static tier (``highfi.simulate_batch``: the fleet's wheels, the
class's contact scatter, run-in rails, what the surrogates learn) and the
time-domain tier through each scenario's test track
(``magicwear doe run --tier dynamic-curve``: the circular curve's damage).
Then ``magicwear fidelity`` pairs them, fits a
:class:`surrogates.fidelity.FidelityCorrection` (by default a small network
ensemble of each target's log ratio; ``--kind polynomial`` a quadratic) on
the scenarios converged in both but the
design's last ``--held-out`` share, and prints for each target, on those
held-out scenarios, the R² of the dynamic tier's log values (floored as
the correction floors them) predicted by the quasi-static tier's, and by
the corrected ones, and the median factor between them.

Last, the first ``--reseed`` paired scenarios run through the time-domain
tier again on other irregularities (their seed offset by
:data:`RESEED_OFFSET`): the standard deviation of a run's log value from
one irregularity sample to another, beside the correction's residual
spread of the log ratio, shows how much of that spread the single run per
scenario explains (the rest is the correction's misfit, which
``--fidelity-correction`` carries into each answer's standard deviation).

The datasets are written to ``--folder`` and reused by later runs given the
same folder (a design of experiments resumes what it finds there, whatever
code simulated it, so give a new folder after the simulator changes); by
default they go to a temporary folder, simulated afresh.

Run: ``python benchmarks/bench_fidelity.py [--n 480] [--held-out 0.2] [--seed 21]
[--reseed 100]``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from highfi.doe import run as run_doe
from highfi.dynamics.fidelity import curve_batch
from planner.cli import main as magicwear
from surrogates.fidelity_ratio import KINDS, FidelityRatio, floored_log
from surrogates.tiers import paired_tiers

SPEC = Path(__file__).resolve().parents[1] / "datasets" / "default_space.toml"
#: Added to a scenario's id to seed its second irregularity sample.
RESEED_OFFSET = 100_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=480)
    parser.add_argument("--held-out", type=float, default=0.2,
                        help="share of the paired scenarios held out (default 0.2)")
    parser.add_argument("--seed", type=int, default=21)
    parser.add_argument("--kind", choices=KINDS, default="neural",
                        help="model of the log ratios (default neural)")
    parser.add_argument("--reseed", type=int, default=100,
                        help="paired scenarios run again on other irregularities (default 100)")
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
    with tempfile.TemporaryDirectory() as out:
        status = magicwear(["fidelity", "--quasi-static", str(paths["quasi_static"]),
                            "--dynamic", str(paths["dynamic_curve"]),
                            "--held-out", str(args.held_out), "--kind", args.kind,
                            "--out", str(Path(out) / "correction")])
        if status:
            raise SystemExit(status)
        correction = FidelityRatio.load(Path(out) / "correction")
    if args.reseed:
        run_to_run(args, paired_tiers(paths["quasi_static"], paths["dynamic_curve"]), correction)


def run_to_run(args, pairs, correction) -> None:
    """Print each target's log-value scatter between two irregularity samples."""
    frame = pairs.inputs.head(args.reseed).reset_index()
    frame["scenario_id"] += RESEED_OFFSET
    parts = [frame.iloc[k::args.workers] for k in range(args.workers)]
    with ProcessPoolExecutor(args.workers) as pool:
        again = pd.concat(list(pool.map(curve_batch, parts)))
    again["scenario_id"] -= RESEED_OFFSET
    again = again[again["converged"]].set_index("scenario_id")
    first = pairs.dynamic.loc[again.index]
    print(f"{len(again)} of {len(frame)} scenarios run again on other irregularities "
          "(converged); standard deviation of the log values:")
    print(f"  {'target':30s} {'one run to another':>19s} {'correction residual':>20s}")
    for name in correction.corrected_:
        floor = correction.floors_[name]
        difference = floored_log(first[name], floor) - floored_log(again[name], floor)
        print(f"  {name:30s} {np.std(difference, ddof=1) / np.sqrt(2.0):19.2f} "
              f"{correction.residual_log_std_[name]:20.2f}")


if __name__ == "__main__":
    main()
