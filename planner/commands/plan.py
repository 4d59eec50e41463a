"""``magicwear plan``: a grinding plan for a network against the magic wear rate."""

from __future__ import annotations

import json
import time
from datetime import date
from pathlib import Path

from planner.commands.report import add_report_options, write_report
from planner.commands.risk import add_network_arguments, model_of, network_risk

#: Curve-rails ``magicwear plan`` checks with the simulator unless ``--verify`` says otherwise.
VERIFY_DEFAULT = 10


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "plan", help="schedule preventive and corrective grinding for a network",
        description="Risk per curve and rail from the surrogate, a preventive policy per "
                    "curve, and a network schedule under the grinding capacity, solved "
                    "exactly with HiGHS (or a reported greedy fallback), compared with a "
                    "fixed-cycle baseline. Writes plan.csv, risk.csv, summary.json and, for "
                    "magicwear report, baseline.csv, trajectories.csv, capacity.csv and "
                    "model_card.json.")
    add_network_arguments(parser)
    parser.add_argument("--years", type=float, required=True, help="planning horizon [years]")
    parser.add_argument("--capacity", type=float, default=None,
                        help="grinding capacity [pass-km per month] (default 50)")
    parser.add_argument("--metal-budget-mm", type=float, default=None,
                        help="largest total removal per curve and rail over the horizon [mm]")
    parser.add_argument("--start-date", type=date.fromisoformat, default=None,
                        help="first day of the plan, YYYY-MM-DD (default today)")
    parser.add_argument("--out", type=Path, required=True, help="folder to write")
    parser.add_argument("--dated", action="store_true",
                        help="write into OUT/YYYY-MM-DD/, the plan's start date (for cron)")
    parser.add_argument("--verify", type=int, default=None, metavar="N",
                        help="simulate the N highest-risk curve-rails again with the "
                             "simulator (every vehicle of their traffic) and write the "
                             "comparison as verify.csv, in the summary and the report; 0 "
                             f"skips it (default {VERIFY_DEFAULT})")
    parser.add_argument("--report", action="store_true",
                        help="also write report.html into the plan folder (as magicwear "
                             "report does; --pdf implies it)")
    add_report_options(parser)
    parser.set_defaults(run=run)


def write_plan_folder(out: Path, outputs, risk, card: dict, verify=None) -> None:
    """Write everything ``magicwear report`` reads (see :mod:`planner.report.folder`).

    Parameters
    ----------
    out : Path
        Folder (created).
    outputs : planner.plan.outputs.PlanOutputs
    risk : DataFrame
        The ranked risk table.
    card : dict
        The card of the model that answered (its ``card_``: for a store
        version with the store's name, version and calibration), written as
        ``model.json`` is (JSON, one-space indent).
    verify : DataFrame, optional
        The simulator's check of the highest-risk curve-rails
        (:func:`planner.plan.verify.verify_risk`), written as ``verify.csv``;
        a previous one is removed where None.
    """
    from planner.plan.verify import VERIFY_FILE

    out.mkdir(parents=True, exist_ok=True)
    if verify is not None:
        verify.to_csv(out / VERIFY_FILE, index=False)
    elif (out / VERIFY_FILE).exists():
        (out / VERIFY_FILE).unlink()
    outputs.plan_table.to_csv(out / "plan.csv", index=False)
    risk.to_csv(out / "risk.csv", index=False)
    (out / "summary.json").write_text(json.dumps(outputs.summary, indent=2, default=str))
    outputs.baseline_table().to_csv(out / "baseline.csv", index=False)
    outputs.trajectory_table().to_csv(out / "trajectories.csv", index=False)
    outputs.capacity_table().to_csv(out / "capacity.csv", index=False)
    (out / "model_card.json").write_text(json.dumps(card, indent=1) + "\n")


def run(args) -> int:
    """``magicwear plan``: risk under ``--model``, the plan, the plan folder (and its report).

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_parser`.

    Returns
    -------
    int
        Exit status 0 (bad input raises a one-line ``ValueError`` or ``OSError``).
    """
    from planner.plan.outputs import plan_outputs
    from planner.plan.parameters import PlanParameters

    start = args.start_date or date.today()
    options = {"start_date": start, "horizon_years": args.years}
    if args.capacity is not None:
        options["capacity_km_per_month"] = args.capacity
    if args.metal_budget_mm is not None:
        options["metal_budget_mm"] = args.metal_budget_mm
    params = PlanParameters(**options)
    out = args.out / start.isoformat() if args.dated else args.out
    checks = VERIFY_DEFAULT if args.verify is None else args.verify
    if checks < 0:
        raise ValueError(f"--verify must be a whole number >= 0, got {checks}")
    model = model_of(args)
    risk = network_risk(args, model)
    outputs = plan_outputs(risk, params)
    verify = None
    if checks:
        from planner.plan.verify import verify_risk

        started = time.perf_counter()
        verify, counts = verify_risk(risk, model, checks)
        seconds = time.perf_counter() - started
        outputs.summary.update(counts)
    write_plan_folder(out, outputs, risk, model.card_, verify)
    s = outputs.summary
    print(s["plan.message"])
    if verify is not None:
        print(f"checked by the simulator: the {s['verify.curve_rails']} highest-risk "
              f"curve-rails ({s['verify.scenarios']} scenarios, {seconds:.1f} s): "
              f"grinding decision agrees on {s['verify.decisions_agree']}, changes on "
              f"{s['verify.decisions_changed']}; the simulator inside the surrogate's 90 % "
              f"interval on {s['verify.crack_growth_inside_90']} (crack growth) and "
              f"{s['verify.natural_wear_inside_90']} (natural wear); "
              f"{s['verify.not_converged']} not converged")
    for key in ("metal_removed_mm_km", "passes", "max_crack_depth_mm", "curves_over_limit"):
        print(f"  {key:22s} plan {s['plan.' + key]:>10.4g}   fixed-cycle baseline "
              f"{s['baseline.' + key]:>10.4g}")
    print(f"wrote {out / 'plan.csv'}, risk.csv, summary.json, baseline.csv, trajectories.csv, "
          f"capacity.csv{', verify.csv' if verify is not None else ''} and model_card.json")
    if args.report or args.pdf:
        written = write_report(out, out, top=args.top, curves=args.curves, pdf=args.pdf)
        print(f"wrote {', '.join(str(path) for path in written)}")
    return 0
