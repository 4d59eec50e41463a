"""``magicwear calibrate``: scale a surrogate's uncertainty to its coverage on new scenarios."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

import surrogates  # its submodules (scikit-learn, torch) load when a command uses them


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "calibrate", help="calibrate a surrogate's 90 %% intervals on scenarios it never saw",
        description="Measure, on simulated scenarios not used to train the model, the share "
                    "of simulator values inside the model's interval (mean +- z std) per "
                    "target, scale each target's standard deviation so that the interval "
                    "holds its level (split-conformal: half of the rows fit the factors, the "
                    "other half check them) and save the calibrated model as a new folder "
                    "with the factors and the coverage in its card.")
    parser.add_argument("--model", type=Path, required=True, metavar="DIR",
                        help="surrogate folder (magicwear train's --out)")
    parser.add_argument("--data", type=Path, nargs="+", required=True, metavar="PARQUET",
                        help="simulated scenarios of the model's inputs and targets, from a "
                             "design the model was not trained on (another seed)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="folder for the calibrated model (must not exist or be empty)")
    parser.add_argument("--level", type=float, default=0.9,
                        help="level of the two-sided interval, in (0, 1) (default 0.9)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the split into calibration and check halves (default 0)")
    parser.set_defaults(run=run)


def run(args) -> int:
    """Calibrate ``--model`` on ``--data`` and save it to ``--out``; print the coverage."""
    model = surrogates.load(args.model, estimator=True)
    card = model.card_
    provenance = (card.get("training") or {}).get("provenance", {})
    trained_on = [surrogates.design_of(record) for record in
                  (provenance, *provenance.get("additional_datasets", []))]
    frames = []
    for path in args.data:
        dataset = surrogates.read_dataset(path)
        if dataset.design is not None and dataset.design in trained_on:
            raise ValueError(f"{path}: the model was trained on this design (same spec and "
                             "seed); calibrate on scenarios it never saw")
        frames.append(dataset.frame)
    frame, dropped = surrogates.valid_rows(pd.concat(frames, ignore_index=True))
    inputs = [*model.numeric_inputs_, *model.categorical_inputs_]
    missing = [name for name in (*inputs, *model.target_names_) if name not in frame.columns]
    if missing:
        raise ValueError(f"{' + '.join(map(str, args.data))} lacks column(s) "
                         f"{', '.join(missing)}")
    source = " + ".join(str(path) for path in args.data)
    report = surrogates.calibrate_intervals(model, frame[inputs], frame[model.target_names_],
                                            level=args.level, seed=args.seed, source=source)
    surrogates.save(model, args.out, metrics=card.get("metrics"), provenance=provenance or None)
    print(f"{source}: {len(frame)} rows ({dropped} dropped), {report['rows_calibration']} "
          f"fit the factors, {report['rows_check']} check them; share inside the "
          f"{100 * args.level:g} % interval:")
    print(f"{'target':34s} {'before':>7s} {'after':>7s} {'factor':>7s}")
    for name, entry in report["targets"].items():
        print(f"{name:34s} {entry['coverage_before']:7.3f} {entry['coverage_after']:7.3f} "
              f"{entry['scale']:7.2f}")
    print(f"wrote {args.out}")
    return 0
