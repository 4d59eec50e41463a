"""``magicwear scatter-table``: calibrate the quasi-static tier's default contact scatter.

``magicwear scatter-table [--out PATH] [--workers K]`` runs every vehicle
preset through straight track of each irregular track quality class in the
time-domain tier (:func:`highfi.dynamics.scatter_calibration.build_table`)
and writes the standard deviations of the wheelsets' shift to the rails as
JSON to ``PATH`` (default: the shipped ``highfi/data/scatter_table.json``,
which :mod:`highfi.scatter` reads).  Run it whenever the time-domain tier
or the vehicle presets change, before the run-in table and the datasets
are built again.  It prints a line per run and exits with status 2 on bad
input.
"""

from __future__ import annotations

import time


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "scatter-table", help="calibrate the default contact scatter by the time-domain tier",
        description="Run each vehicle preset over 1 km of straight track with QN1, QN2 and "
                    "QN3 irregularities (five seeds each) in the time-domain tier and write "
                    "the standard deviation of the wheelsets' shift to the rails, the "
                    "quasi-static tier's default contact scatter, as JSON.")
    parser.add_argument("--out", default=None,
                        help="file to write (default: highfi/data/scatter_table.json)")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes running at once (default 1)")
    parser.set_defaults(run=run)


def run(args) -> int:
    from highfi.dynamics.scatter_calibration import build_table, write_table
    from highfi.scatter import SCATTER_TABLE_PATH

    start = time.perf_counter()

    def report(vehicle, quality, seed, sigmas):
        print(f"{time.perf_counter() - start:7.1f} s  {vehicle:10s} {quality} seed {seed}: "
              f"{' '.join(f'{s:.2f}' for s in sigmas)} mm", flush=True)

    table = build_table(args.workers, on_run=report)
    path = write_table(table, args.out or SCATTER_TABLE_PATH)
    for vehicle, classes in table["sigma_mm"].items():
        print(f"  {vehicle:10s} " + "  ".join(f"{q} {s:.2f} mm" for q, s in classes.items()))
    print(f"wrote {path} in {time.perf_counter() - start:.0f} s")
    return 0
