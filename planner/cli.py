"""The ``magicwear`` command line.

Each sub-command lives in its own module under :mod:`planner.commands` and
provides ``add_parser(subparsers)`` and ``run(args)``.  Bad input (a
``ValueError`` or an ``OSError`` raised while reading or checking it) ends
the program with a one-line message on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys

from planner.commands import (calibrate, contact, doe, dynamics, evolve, fidelity, ingest, plan,
                              predict, report, retrain, risk, run_in_table, scatter_table, serve,
                              simulate, train)

COMMANDS = (contact, simulate, evolve, dynamics, scatter_table, run_in_table, doe, train,
            calibrate, fidelity, predict, risk, plan, report, serve, ingest, retrain)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command."""
    parser = argparse.ArgumentParser(
        prog="magicwear",
        description="Wheel-rail wear and rolling contact fatigue: simulation, "
                    "surrogates and rail grinding plans.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args) or 0
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`)
        return 0
    except (ValueError, OSError) as error:
        message = " ".join(str(error).split())
        print(f"magicwear {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
