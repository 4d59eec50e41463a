"""``magicwear run-in-table``: build the run-in table the default rail state reads.

``magicwear run-in-table [--out PATH] [--workers K]`` runs every vehicle
preset's reference traffic in at every radius of
:data:`highfi.run_in_build.REFERENCE_RADII_M`
(:func:`highfi.run_in_build.build_table`) and writes the table as JSON to
``PATH`` (default: the shipped ``highfi/data/run_in_table.json``).  Run it
whenever the simulator's physics or defaults change, before the datasets
are simulated again.  It prints a line per entry, marking the entries of
which a step did not converge, those whose run-in ended on its depth before
the table's traffic and those that stopped short of both (the table records
how each ended), and exits with status 2 on bad input.
"""

from __future__ import annotations

import time


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "run-in-table", help="build the run-in table of the default rail state",
        description="Run each vehicle preset's reference traffic (80 mm cant, 70 mm cant "
                    "deficiency within the preset's speed cap) in on the new rails at every "
                    "radius of the table, and write the run-in wear depths across the high "
                    "and the low rail as JSON.")
    parser.add_argument("--out", default=None,
                        help="file to write (default: highfi/data/run_in_table.json)")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes running entries at once (default 1)")
    parser.set_defaults(run=run)


def run(args) -> int:
    from highfi.run_in_build import TABLE_MAX_STEPS, build_table, write_table
    from highfi.evolution import MAX_WEAR_PER_STEP_MM
    from highfi.run_in import RUN_IN_DEPTH_MM
    from highfi.run_in_table import TABLE_MGT, TABLE_PATH

    start = time.perf_counter()
    endings = {"traffic": "",
               "depth": f"  run in to {RUN_IN_DEPTH_MM:g} mm at {{:.3g}} MGT",
               "steps": f"  STOPPED at {{:.3g}} MGT (out of its {TABLE_MAX_STEPS} steps)",
               "grooving": f"  STOPPED at {{:.3g}} MGT (a step would wear more than "
                           f"{MAX_WEAR_PER_STEP_MM:g} mm)"}

    def report(vehicle, radius_m, converged, mgt_reached, ended):
        status = ("" if converged else "  NOT CONVERGED") + endings[ended].format(mgt_reached)
        print(f"{time.perf_counter() - start:7.1f} s  {vehicle:10s} R {radius_m:g} m{status}",
              flush=True)

    table = build_table(args.workers, on_entry=report)
    path = write_table(table, args.out or TABLE_PATH)
    entries = table["vehicles"].values()
    unconverged = sum(not converged for entry in entries for converged in entry["converged"])
    counts = {ending: sum(entry["ended"].count(ending) for entry in entries)
              for ending in ("depth", "steps", "grooving")}
    print(f"wrote {path} ({len(table['vehicles'])} vehicles, "
          f"{len(table['vehicles']['passenger']['converged'])} radii) in "
          f"{time.perf_counter() - start:.0f} s; {unconverged} entries with a step that did "
          f"not converge, {counts['depth']} run in to {RUN_IN_DEPTH_MM:g} mm before "
          f"{TABLE_MGT:g} MGT, {counts['steps'] + counts['grooving']} stopped short "
          f"({counts['grooving']} by grooving)")
    return 0
