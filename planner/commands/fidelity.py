"""``magicwear fidelity``: fit the multi-fidelity correction on a design run through both tiers."""

from __future__ import annotations

from pathlib import Path

from surrogates.fidelity_ratio import KINDS

#: Share of the paired scenarios held out of the fit by default.
HELD_OUT_SHARE = 0.2


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "fidelity", help="fit the correction of the quasi-static tier towards the time-domain one",
        description="Pair a design's quasi-static dataset with the same design run through the "
                    "time-domain tier (magicwear doe run --tier dynamic-curve), fit the ratio "
                    "of the two tiers' results per target (surrogates.FidelityCorrection: a "
                    "network ensemble or a quadratic of its logarithm) on the scenarios "
                    "converged in both, report it on held-out ones and save it.  risk, plan, "
                    "serve and predict apply it with --fidelity-correction.")
    parser.add_argument("--quasi-static", type=Path, required=True, metavar="PARQUET",
                        help="the design simulated by the quasi-static tier (magicwear doe run)")
    parser.add_argument("--dynamic", type=Path, required=True, metavar="PARQUET",
                        help="the same design (spec and seed) run with --tier dynamic-curve")
    parser.add_argument("--held-out", type=float, default=HELD_OUT_SHARE, metavar="SHARE",
                        help="share of the paired scenarios (the design's last ones) held out "
                             f"of the fit to test it, in [0, 0.5] (default {HELD_OUT_SHARE})")
    parser.add_argument("--kind", choices=KINDS, default="neural",
                        help="model of the log ratios: a small network ensemble (default) or "
                             "a ridge-regularised quadratic")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the network and of the residual's folds (default 0)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="folder for the correction (must not exist or be empty)")
    parser.set_defaults(run=run)


def run(args) -> int:
    """Fit, test and save the correction; print the held-out figures per target."""
    from surrogates.fidelity import CORRECTED_TARGETS, FidelityCorrection
    from surrogates.tiers import paired_tiers, tier_agreement

    if not 0.0 <= args.held_out <= 0.5:
        raise ValueError(f"--held-out must lie in [0, 0.5], got {args.held_out}")
    pairs = paired_tiers(args.quasi_static, args.dynamic)
    n = len(pairs.inputs)
    tested = int(round(args.held_out * n))
    fitted = n - tested
    if fitted < 2 * len(pairs.inputs.columns):
        raise ValueError(f"only {fitted} paired scenarios to fit the correction on "
                         f"({n} converged in both tiers); simulate a larger design")
    rows = slice(0, fitted)
    correction = FidelityCorrection(targets=CORRECTED_TARGETS, kind=args.kind,
                                    seed=args.seed).fit(
        pairs.inputs.iloc[rows], pairs.dynamic.iloc[rows], pairs.quasi_static.iloc[rows])
    print(f"{pairs.scenarios} scenarios, {n} converged in both tiers ({pairs.dynamic_tier}); "
          f"{args.kind} ratio fitted on {fitted}, held out {tested}")
    metrics = {"fitted": fitted, "held_out": tested, "scenarios": pairs.scenarios,
               "targets": {}}
    if tested:
        test = slice(fitted, n)
        quasi_static = pairs.quasi_static.iloc[test]
        corrected = correction.predict(pairs.inputs.iloc[test], quasi_static)
        print("R² of the time-domain tier's log values on the held-out scenarios:")
        print(f"  {'target':30s} {'quasi-static':>13s} {'corrected':>10s} "
              f"{'median dynamic / quasi-static':>30s} {'residual log std':>17s}")
        for name in correction.corrected_:
            floor = correction.floors_[name]
            truth = pairs.dynamic.iloc[test][name]
            before = tier_agreement(truth, quasi_static[name], floor)
            after = tier_agreement(truth, corrected[name], floor)
            metrics["targets"][name] = {"r2_log_quasi_static": before["r2_log"],
                                        "r2_log_corrected": after["r2_log"],
                                        "median_ratio": before["median_ratio"]}
            print(f"  {name:30s} {before['r2_log']:13.3f} {after['r2_log']:10.3f} "
                  f"{before['median_ratio']:30.3g} {correction.residual_log_std_[name]:17.2f}")
    correction.save(args.out, metrics={"held_out": metrics}, provenance=pairs.provenance)
    print(f"wrote {args.out}")
    return 0
