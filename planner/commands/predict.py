"""``magicwear predict``: evaluate a saved surrogate on a table of scenarios."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from planner.commands.risk import add_model_argument, model_of


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "predict", help="evaluate a saved surrogate on the scenarios of a CSV file",
        description="Predict every target of a saved model (from `magicwear train`, or a "
                    "calibrated model of the store) for each row of a CSV file, with the "
                    "standard deviation of each prediction "
                    "(<target>_std) and whether the row lies in the model's training domain "
                    "(in_domain, and domain_note saying why not).")
    add_model_argument(parser)
    parser.add_argument("--input", type=Path, required=True,
                        help="CSV file with a column per model input (others are kept as they are)")
    parser.add_argument("--out", type=Path, default=None,
                        help="CSV file to write (default: standard output)")
    parser.add_argument("--strict", action="store_true",
                        help="fail when any row is outside the training domain")
    parser.set_defaults(run=run)


def run(args) -> int:
    """``magicwear predict``: the predictions of ``--model`` for every row of ``--input``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_parser`.

    Returns
    -------
    int
        Exit status 0 (bad input raises a one-line ``ValueError`` or ``OSError``).
    """
    model = model_of(args)
    try:
        queries = pd.read_csv(args.input)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise ValueError(f"{args.input}: not a readable CSV file ({error})") from None
    result = model.predict_frame(queries, strict=args.strict)
    replaced = [c for c in queries.columns if c in result.columns]
    if replaced:
        print(f"note: input column(s) {', '.join(map(str, replaced))} replaced by the predictions",
              file=sys.stderr)
    table = pd.concat([queries.drop(columns=replaced), result], axis=1)
    outside = int((~result["in_domain"]).sum())
    summary = (f"{len(table)} rows predicted by {args.model or 'the shipped model'}; "
               f"{outside} outside the training domain")
    if args.out is None:
        table.to_csv(sys.stdout, index=False)
        print(summary, file=sys.stderr)
    else:
        table.to_csv(args.out, index=False)
        print(f"{summary}; written to {args.out}")
    return 0
