"""``magicwear risk``: rank a network's curves by rolling contact fatigue risk."""

from __future__ import annotations

import json

from planner.commands.table import format_table

_TABLE = (
    ("risk_rank", "rank", "{:d}"), ("curve_id", "curve", "{}"), ("rail", "rail", "{}"),
    ("radius_m", "R_m", "{:.0f}"), ("mgt_per_year", "MGT/y", "{:.1f}"),
    ("grind", "grind", "{}"), ("years_to_crack_limit", "years_to_limit", "{:.3g}"),
    ("crack_growth_mm_per_MGT", "crack_mm/MGT", "{:.3g}"),
    ("crack_growth_mm_per_MGT_std", "+-", "{:.2g}"),
    ("natural_wear_mm_per_MGT", "wear_mm/MGT", "{:.3g}"),
    ("artificial_removal_mm_per_MGT", "grind_mm/MGT", "{:.3g}"),
    ("di", "DI/MGT", "{}"), ("MGT_to_initiation", "MGT_init", "{:.3g}"),
    ("fi_surf", "FI_surf", "{:.2f}"), ("risk_mm_per_year", "risk_mm/y", "{:.3g}"),
    ("severity_in_1y", "severity_1y", "{}"), ("dominant_vehicle", "vehicle", "{}"),
    ("in_domain", "in_domain", "{}"), ("driver", "driver", "{}"),
)
#: Columns of ``--json`` besides the table's own.
_JSON = ("risk_rank", "curve_id", "rail", "radius_m", "mgt_per_year", "grinding_needed",
         "years_to_crack_limit", "crack_growth_mm_per_MGT", "crack_growth_mm_per_MGT_std",
         "natural_wear_mm_per_MGT", "artificial_removal_mm_per_MGT", "di_per_MGT",
         "di_net_per_MGT", "wear_dominated", "MGT_to_initiation", "fi_surf", "risk_mm_per_year",
         "severity_in_1y", "dominant_vehicle", "in_domain", "driver", "crack_depth_mm",
         "domain_note")


def display_columns(risk):
    """The risk table with the text a planner reads: ``grind`` (``yes`` where
    artificial removal is needed) and ``di`` (the damage index per MGT, or
    ``wear-dominated`` where natural wear removes the damage)."""
    return risk.assign(
        grind=risk["grinding_needed"].map({True: "yes", False: "no"}),
        di=[("wear-dominated" if dominated else f"{di:.3g}")
            for di, dominated in zip(risk["di_per_MGT"], risk["wear_dominated"])])


def add_model_argument(parser) -> None:
    """``--model``, as :func:`planner.store.resolve_model` reads it, and
    ``--fidelity-correction`` (risk, plan, serve, predict)."""
    parser.add_argument("--model", default=None,
                        help="surrogate folder (magicwear train), a store's model STORE/<name> "
                             "(its current version) or a store version STORE/<name>/v<N> "
                             "(default: the shipped model)")
    parser.add_argument("--fidelity-correction", default=None, metavar="DIR",
                        help="scale the model's T-gamma, damage index, worn area, natural wear "
                             "and crack growth towards the time-domain tier's: a folder of "
                             "magicwear fidelity, or 'shipped' for the package's (default: "
                             "none, the quasi-static tier's rates)")


def model_of(args):
    """The model that ``--model`` and ``--fidelity-correction`` name (``load_model``)."""
    from planner.models import load_model

    return load_model(args.model, correction=args.fidelity_correction)


def add_network_arguments(parser) -> None:
    """Options shared by the commands that read a network: ``--network``, ``--model``,
    ``--skip-bad-rows``."""
    parser.add_argument("--network", required=True, help="network table (CSV, Parquet or JSON)")
    add_model_argument(parser)
    parser.add_argument("--skip-bad-rows", action="store_true",
                        help="drop invalid rows (reported with a count) instead of "
                             "rejecting the file")


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "risk", help="rank a network's curves and rails by rolling contact fatigue risk",
        description="Crack growth, natural wear, the magic wear rate and the damage index per "
                    "curve and rail for its traffic mix, from the surrogate model, in the "
                    "order to act on them: artificial removal needed first, then the time "
                    "until the crack limit (shortest first), then the conservative (95 %) "
                    "magic wear rate per year.")
    add_network_arguments(parser)
    parser.add_argument("--top", type=int, default=None, help="print only the N highest risks")
    parser.add_argument("--json", action="store_true", help="print JSON records")
    parser.set_defaults(run=run)


def network_risk(args, model):
    """The risk table of ``args.network`` under ``model``; prints the bad-row report.

    Parameters
    ----------
    args : argparse.Namespace
        With ``network`` and ``skip_bad_rows`` (:func:`add_network_arguments`).
    model : surrogate
        As :func:`planner.risk.curve_risk` (:func:`planner.models.load_model`).

    Returns
    -------
    DataFrame
        :func:`planner.risk.curve_risk`'s ranked table.
    """
    from planner.network import load_network
    from planner.risk import curve_risk

    network, report = load_network(args.network,
                                   on_error="skip" if args.skip_bad_rows else "reject")
    if report.rows_skipped:
        print(f"{report.rows_skipped} invalid row(s) skipped; first: "
              f"{'; '.join(str(issue) for issue in report.issues[:3])}")
    return curve_risk(network, model)


def run(args) -> int:
    """``magicwear risk``: the ranked risk table under ``--model``, as a table or JSON.

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_parser`.

    Returns
    -------
    int
        Exit status 0 (bad input raises a one-line ``ValueError`` or ``OSError``).
    """
    risk = network_risk(args, model_of(args))
    shown = risk if args.top is None else risk.head(args.top)
    if args.json:
        records = json.loads(shown[list(_JSON)].to_json(orient="records"))
        print(json.dumps(records, indent=1))
        return 0
    print(format_table(display_columns(shown).to_dict("records"), _TABLE, align="left"))
    outside = int((~risk.in_domain.astype(bool)).sum())
    if outside:
        scenarios = ("the surrogate's training scenarios or the fidelity correction's"
                     if args.fidelity_correction else "the surrogate's training domain")
        print(f"{outside} of {len(risk)} curve-rails lie outside {scenarios} (in_domain "
              "false; --json gives each one's domain_note): check them with `magicwear simulate`.")
    return 0
