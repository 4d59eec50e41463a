"""The content of a plan report: eight sections of text, tables and figures.

:func:`report_sections` turns a :class:`planner.report.folder.PlanFolder`
into a list of :class:`Section`, each a title and blocks (:class:`Text`,
:class:`Table` with every cell already formatted, :class:`Plot`); the HTML
and PDF writers only lay them out, so both show the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pandas as pd
from matplotlib.figure import Figure

from planner.plan.simulation import METRICS
from planner.report import DEFAULT_CURVES, DEFAULT_TOP, figures
from planner.report.folder import PlanFolder
from planner.risk import CRACK_LIMIT_MM, RISK_Z
from planner.traffic import parse_traffic

__all__ = ["Text", "Table", "Plot", "Section", "SECTION_TITLES", "REPORT_TITLE",
           "METRIC_LABELS", "traffic_shares", "report_sections"]

REPORT_TITLE = "magicwear grinding plan report"
#: Section headings, in order.
SECTION_TITLES = ("1. Network summary", "2. Risk ranking", "3. Grinding plan",
                  "4. Crack depth and wear with and without grinding",
                  "5. Grinding capacity per month",
                  "6. Comparison with the fixed-cycle baseline",
                  "7. Model card and domain warnings",
                  "8. The plan checked by the simulator")
#: Labels with units of the summary metrics (:data:`planner.plan.simulation.METRICS`).
METRIC_LABELS = {"metal_removed_mm_km": "metal removed [mm km]",
                 "passes": "grinding passes",
                 "max_crack_depth_mm": "deepest crack while in care [mm]",
                 "curves_over_limit": "curve-rails passing the limit",
                 "curves_cracked_at_start": "curve-rails cracked beyond the limit at the start",
                 "initial_max_crack_depth_mm": "deepest crack at the start [mm]",
                 "peak_pass_km_per_month": "peak grinding load [pass-km/month]"}


@dataclass(frozen=True)
class Text:
    """A paragraph."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table of formatted cells.

    Attributes
    ----------
    header : tuple of str
        Column headings, units in brackets.
    rows : tuple of tuple of str
    caption : str
    """

    header: tuple
    rows: tuple
    caption: str


@dataclass
class Plot:
    """A figure and its caption."""

    figure: Figure
    caption: str


@dataclass
class Section:
    """A titled list of :class:`Text`, :class:`Table` and :class:`Plot` blocks."""

    title: str
    blocks: list = field(default_factory=list)


def _cell(value, spec: str = "{}") -> str:
    """A formatted cell; empty for missing numbers."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return spec.format(value)


def _table(frame: pd.DataFrame, columns, caption: str) -> Table:
    """A :class:`Table` of ``frame``'s rows; ``columns`` is ``(name, header, spec)``."""
    rows = tuple(tuple(_cell(row[name], spec) for name, _, spec in columns)
                 for row in frame.to_dict("records"))
    return Table(header=tuple(header for _, header, _ in columns), rows=rows, caption=caption)


def _pairs(rows, caption: str) -> Table:
    return Table(header=("item", "value"), rows=tuple((k, str(v)) for k, v in rows),
                 caption=caption)


def traffic_shares(risk: pd.DataFrame) -> pd.DataFrame:
    """Share of each vehicle preset in the network's gross tonne-km per year.

    Parameters
    ----------
    risk : DataFrame
        ``traffic`` (``preset:share;...``), ``length_m`` [m] and
        ``mgt_per_year`` [MGT/year] of every curve-rail.

    Returns
    -------
    DataFrame
        ``vehicle``, ``share_percent`` [%] (of the sum over curve-rails of
        length [km] x MGT/year x tonnage share) and ``curve_rails`` (carrying
        it), sorted by share, largest first, then vehicle.
    """
    totals, counts = {}, {}
    for traffic, length_m, mgt in zip(risk["traffic"], risk["length_m"], risk["mgt_per_year"]):
        for vehicle, share in parse_traffic(traffic):
            totals[vehicle] = totals.get(vehicle, 0.0) + length_m / 1000.0 * mgt * share
            counts[vehicle] = counts.get(vehicle, 0) + 1
    whole = sum(totals.values())
    mix = pd.DataFrame({"vehicle": list(totals),
                        "share_percent": [100.0 * t / whole if whole > 0 else 0.0
                                          for t in totals.values()],
                        "curve_rails": [counts[v] for v in totals]})
    return mix.sort_values(["share_percent", "vehicle"], ascending=[False, True],
                           kind="stable").reset_index(drop=True)


def _network(folder: PlanFolder) -> Section:
    risk, s = folder.risk, folder.summary
    length = risk["length_m"].to_numpy(float)
    mgt = risk["mgt_per_year"].to_numpy(float)
    curve_km = risk.groupby("curve_id", sort=True)["length_m"].first().sum() / 1000.0
    mean_mgt = float((length * mgt).sum() / length.sum()) if length.sum() > 0 else 0.0
    outside = int((~risk["in_domain"]).sum())
    rows = (("plan start date", s["start_date"]), ("horizon [months]", s["horizon_months"]),
            ("curves", risk["curve_id"].nunique()), ("curve-rails", len(risk)),
            ("curve length [km]", f"{curve_km:.2f}"),
            ("rail length [km]", f"{length.sum() / 1000.0:.2f}"),
            ("traffic [MGT/year]", f"{mgt.min():.1f} to {mgt.max():.1f}, length-weighted mean "
                                   f"{mean_mgt:.1f}" if len(risk) else ""),
            ("curve-rails outside the training domain", f"{outside} of {len(risk)}"),
            ("plan method", s["plan.method"]), ("exact (proven optimal)",
                                                 "yes" if s["plan.exact"] else "no"),
            ("solver status", s["plan.status"]), ("how the plan was made", s["plan.message"]),
            ("preventive crack limit [mm]", f"{float(s['crack_limit_mm']):g}"),
            ("grinding capacity [pass-km/month]", f"{float(s['capacity_km_per_month']):g}"))
    mix = traffic_shares(risk)
    mix_table = _table(mix, (("vehicle", "vehicle preset", "{}"),
                             ("share_percent", "share of gross tonne-km [%]", "{:.1f}"),
                             ("curve_rails", "curve-rails carrying it", "{:d}")),
                       "Traffic mix by vehicle preset")
    return Section(SECTION_TITLES[0], [
        _pairs(rows, "The network and how it was planned"), mix_table,
        Plot(figures.traffic_mix_figure(mix),
             "Share of each vehicle preset in the gross tonne-km per year.")])


_RISK_COLUMNS = (
    ("risk_rank", "rank", "{:d}"), ("curve_id", "curve", "{}"), ("rail", "rail", "{}"),
    ("radius_m", "radius [m]", "{:.0f}"), ("mgt_per_year", "traffic [MGT/y]", "{:.1f}"),
    ("grind", "grinding needed", "{}"), ("to_limit", "years to crack limit", "{}"),
    ("crack_growth", "crack growth ± std [mm/MGT]", "{}"),
    ("natural_wear_mm_per_MGT", "natural wear [mm/MGT]", "{:.3g}"),
    ("artificial_removal_mm_per_MGT", "artificial removal [mm/MGT]", "{:.3g}"),
    ("risk_mm_per_year", "conservative magic wear [mm/y]", "{:.3g}"),
    ("di", "DI [1/MGT]", "{}"), ("severity_in_1y", "severity in 1 y", "{}"),
    ("dominant_vehicle", "dominant vehicle", "{}"), ("driver", "driver", "{}"),
    ("in_domain", "in domain", "{}"))


def _risk(folder: PlanFolder, top: int | None) -> Section:
    risk = folder.risk
    shown = risk if top is None else risk.head(top)
    shown = shown.assign(crack_growth=[
        f"{g:.3g} ± {s:.2g}" for g, s in zip(shown["crack_growth_mm_per_MGT"],
                                            shown["crack_growth_mm_per_MGT_std"])],
        in_domain=shown["in_domain"].map({True: "yes", False: "no"}),
        grind=shown["grinding_needed"].map({True: "yes", False: "no"}),
        to_limit=["never" if math.isinf(years) else f"{years:.3g}"
                  for years in shown["years_to_crack_limit"]],
        di=["wear-dominated" if dominated else f"{di:.3g}"
            for di, dominated in zip(shown["di_per_MGT"], shown["wear_dominated"])])
    text = (f"The first {len(shown)} of {len(risk)} curve-rails in the order to act on them: "
            "those that need artificial removal (natural wear does not keep up with crack "
            f"growth, or the crack is at the {CRACK_LIMIT_MM:g} mm limit already) first, then "
            "by the time until the crack reaches that limit at the net rate, shortest first, "
            f"then by the conservative (95 %) magic wear rate per year, (crack growth + "
            f"{RISK_Z:g} std) x MGT/year, largest first. Artificial removal is the grinding "
            "rate needed beyond natural wear, max(0, crack growth - natural wear); a "
            "wear-dominated damage index is one that natural wear removes faster than the "
            "traffic adds it."
            + ("" if len(shown) == len(risk) else " The full table is risk.csv."))
    return Section(SECTION_TITLES[1], [Text(text),
                                       _table(shown, _RISK_COLUMNS, "Risk ranking")])


_PLAN_COLUMNS = (
    ("curve_id", "curve", "{}"), ("rail", "rail", "{}"), ("date", "date", "{}"),
    ("cumulative_MGT", "cumulative traffic [MGT]", "{:.1f}"),
    ("mgt_since_start", "since plan start [MGT]", "{:.2f}"),
    ("depth_mm", "depth [mm]", "{:.3f}"), ("passes", "passes", "{:d}"),
    ("reason", "reason", "{}"), ("predicted_crack_mm", "crack met [mm]", "{:.3f}"))


def _plan(folder: PlanFolder) -> Section:
    plan, s = folder.plan, folder.summary
    if plan.empty:
        text = "The plan grinds nothing over the horizon: natural wear keeps up everywhere."
    else:
        text = (f"{len(plan)} grinding actions on {plan.groupby(['curve_id', 'rail']).ngroups} "
                f"curve-rails, {int(plan['passes'].sum())} passes, "
                f"{float(s.get('plan.metal_removed_mm_km', 0.0)):.3g} mm km of metal; "
                "cumulative traffic is empty where the network lacks the last grinding.")
    return Section(SECTION_TITLES[2], [Text(text), _table(plan, _PLAN_COLUMNS, "Grinding plan")])


def _curves(folder: PlanFolder, count: int) -> Section:
    limit = float(folder.summary["crack_limit_mm"])
    section = Section(SECTION_TITLES[3], [Text(
        "The magic wear rate: cracks stay shallow when natural wear plus grinding removes rail "
        "at least as fast as cracks grow. For the highest-risk curve-rails, crack depth and "
        "total wear versus traffic with the optimised plan (grinding passes marked), with the "
        "fixed-cycle baseline, and without grinding (natural wear only), at the mean rates.")])
    trajectories = folder.trajectories.groupby(["curve_id", "rail"], sort=False)
    for row in folder.risk.head(count).itertuples(index=False):
        key = (row.curve_id, row.rail)
        if key not in trajectories.groups:
            raise ValueError(f"plan folder {folder.path}: trajectories.csv has no rows for "
                             f"curve {row.curve_id} rail {row.rail}: run magicwear plan again")
        trajectory = trajectories.get_group(key).sort_values("month")
        grinds = folder.plan[(folder.plan.curve_id == row.curve_id)
                             & (folder.plan.rail == row.rail)]
        cycles = folder.baseline[(folder.baseline.curve_id == row.curve_id)
                                 & (folder.baseline.rail == row.rail)]
        title = f"#{row.risk_rank} {row.curve_id} {row.rail} rail, R {row.radius_m:.0f} m"
        caption = (f"{title}, {row.mgt_per_year:.1f} MGT/year: crack growth "
                   f"{row.crack_growth_mm_per_MGT:.3g} mm/MGT, natural wear "
                   f"{row.natural_wear_mm_per_MGT:.3g} mm/MGT, artificial removal needed "
                   f"{row.artificial_removal_mm_per_MGT:.3g} mm/MGT. The plan grinds it "
                   f"{len(grinds)} times ({grinds['depth_mm'].sum():.3g} mm), the baseline "
                   f"{len(cycles)} times ({cycles['depth_mm'].sum():.3g} mm).")
        section.blocks.append(Plot(figures.curve_figure(trajectory, title, limit), caption))
    return section


def _capacity(folder: PlanFolder) -> Section:
    capacity = folder.capacity
    limit = float(folder.summary["capacity_km_per_month"])
    over = int((capacity["baseline_pass_km"] > limit + 1e-9).sum())
    peak = float(capacity["plan_pass_km"].max()) if len(capacity) else 0.0
    text = (f"The plan's busiest month grinds {peak:.3g} pass-km against a capacity of "
            f"{limit:g} pass-km per month; the fixed-cycle baseline, which ignores capacity, "
            f"exceeds it in {over} of {len(capacity)} months. Monthly loads are in capacity.csv.")
    return Section(SECTION_TITLES[4], [Text(text), Plot(
        figures.capacity_figure(capacity),
        "Grinding load per month [pass-km] of the plan and the baseline, and the capacity.")])


def _comparison(folder: PlanFolder) -> Section:
    s = folder.summary
    missing = [f"{side}.{m}" for m in METRICS for side in ("plan", "baseline")
               if f"{side}.{m}" not in s]
    if missing:
        raise ValueError(f"plan folder {folder.path}: summary.json lacks key(s) "
                         f"{', '.join(missing)}: run magicwear plan again")
    rows = tuple((METRIC_LABELS[m], f"{float(s['plan.' + m]):.4g}",
                  f"{float(s['baseline.' + m]):.4g}",
                  f"{float(s['plan.' + m]) - float(s['baseline.' + m]):+.4g}") for m in METRICS)
    table = Table(header=("metric", "optimised plan", "fixed-cycle baseline",
                          "plan - baseline"), rows=rows,
                  caption="Optimised plan against the fixed-cycle baseline")
    return Section(SECTION_TITLES[5], [
        Text("Both plans start from the same state and are simulated at the same mean rates; "
             "the baseline grinds every curve-rail at its radius band's fixed interval."),
        table, Plot(figures.comparison_figure(s), "Summary metrics of both plans.")])


def _model(folder: PlanFolder) -> Section:
    card = folder.model_card
    training = card.get("training") or {}
    provenance = training.get("provenance") or {}
    rows = (("name", card.get("name") or "(not set)"),
            ("version", card.get("version") if card.get("version") is not None else "(not set)"),
            ("kind", f"{card.get('kind', '')} ({card.get('class', '')})"),
            ("created", card.get("created", "")),
            ("format", f"{card.get('format', '')} {card.get('format_version', '')}"),
            ("package version", (card.get("package") or {}).get("version", "")),
            ("training rows", training.get("rows", "")),
            ("training data SHA-256", training.get("sha256", "")),
            ("training data", provenance.get("path", "")))
    metrics = card.get("metrics") or {}
    held_out = metrics.get("held_out") if isinstance(metrics.get("held_out"), dict) else {}
    per_target = held_out.get("targets") or {}
    targets = []
    for output in card.get("outputs") or []:
        m = per_target.get(output.get("name"), {})
        targets.append((output.get("name", ""), output.get("unit", ""),
                        *(_cell(m.get(key), "{:.3g}")
                          for key in ("r2", "r2_transformed", "rmse", "mae"))))
    target_text = (f"Held-out metrics on {held_out.get('n_test')} rows, trained on "
                   f"{held_out.get('n_train')}; rmse and mae in the target's unit."
                   if per_target else "The model card records no held-out metrics.")
    correction = card.get("fidelity_correction")
    domain = ("surrogate's training domain or the fidelity correction's scenarios"
              if correction else "surrogate's training domain")
    outside = folder.risk[~folder.risk["in_domain"]]
    warning_text = (f"{len(outside)} of {len(folder.risk)} curve-rails lie outside the "
                    f"{domain}: their rates are extrapolated; check them with "
                    "magicwear simulate." if len(outside) else
                    f"Every curve-rail lies inside the {domain}.")
    warnings = _table(outside, (("risk_rank", "rank", "{:d}"), ("curve_id", "curve", "{}"),
                                ("rail", "rail", "{}"), ("radius_m", "radius [m]", "{:.0f}"),
                                ("domain_note", "domain note", "{}")), "Domain warnings")
    return Section(SECTION_TITLES[6], [
        _pairs(rows, "Surrogate model card"), Text(target_text),
        Table(header=("target", "unit", "r2", "r2 (transformed)", "rmse", "mae"),
              rows=tuple(targets), caption="Targets"),
        *_fidelity_correction(correction), Text(warning_text), warnings])


def _fidelity_correction(correction: dict | None) -> list:
    """The report's account of a fidelity correction (none without one)."""
    if not correction:
        return []
    held_out = (correction.get("metrics") or {}).get("held_out") or {}
    dynamic = (correction.get("datasets") or {}).get("dynamic") or {}
    text = (f"The rates are scaled towards the time-domain tier's by the fidelity correction "
            f"{correction.get('source', '')} ({', '.join(correction.get('targets', []))}), "
            f"fitted on {held_out.get('fitted', '?')} scenarios run through both tiers "
            f"({dynamic.get('tier', '')}, {dynamic.get('path', '')}) and tested on "
            f"{held_out.get('held_out', '?')} others: R² of the time-domain tier's log values.")
    rows = tuple((name, *(_cell(m.get(key), "{:.3g}") for key in
                          ("r2_log_quasi_static", "r2_log_corrected", "median_ratio")))
                 for name, m in (held_out.get("targets") or {}).items())
    return [Text(text), Table(header=("target", "quasi-static", "corrected",
                                      "median time-domain / quasi-static"),
                              rows=rows, caption="Fidelity correction on held-out scenarios")]


_VERIFY_COLUMNS = (
    ("risk_rank", "rank", "{:d}"), ("curve_id", "curve", "{}"), ("rail", "rail", "{}"),
    ("radius_m", "radius [m]", "{:.0f}"), ("traffic", "traffic", "{}"),
    ("crack_surrogate", "crack growth, surrogate [mm/MGT]", "{}"),
    ("simulator_crack_growth_mm_per_MGT", "simulator", "{:.3g}"),
    ("wear_surrogate", "natural wear, surrogate [mm/MGT]", "{}"),
    ("simulator_natural_wear_mm_per_MGT", "simulator", "{:.3g}"),
    ("removal", "artificial removal, surrogate / simulator [mm/MGT]", "{}"),
    ("grind", "grinding needed, surrogate / simulator", "{}"),
    ("changes", "decision changes", "{}"), ("converged", "simulator converged", "{}"))


def _yes(flag) -> str:
    return "yes" if bool(flag) else "no"


def _verify(folder: PlanFolder) -> Section:
    table, s = folder.verify, folder.summary
    if table is None:
        return Section(SECTION_TITLES[7], [Text(
            "The plan was not checked by the simulator (magicwear plan --verify 0).")])
    shown = table.assign(
        crack_surrogate=[f"{m:.3g} ± {sd:.2g}" for m, sd in zip(
            table["surrogate_crack_growth_mm_per_MGT"],
            table["surrogate_crack_growth_mm_per_MGT_std"])],
        wear_surrogate=[f"{m:.3g} ± {sd:.2g}" for m, sd in zip(
            table["surrogate_natural_wear_mm_per_MGT"],
            table["surrogate_natural_wear_mm_per_MGT_std"])],
        removal=[f"{a:.3g} / {b:.3g}" for a, b in zip(
            table["surrogate_artificial_removal_mm_per_MGT"],
            table["simulator_artificial_removal_mm_per_MGT"])],
        grind=[f"{_yes(a)} / {_yes(b)}" for a, b in zip(table["surrogate_grinding_needed"],
                                                        table["simulator_grinding_needed"])],
        changes=table["decision_changes"].map(_yes),
        converged=table["simulator_converged"].map(_yes))
    n = len(table)
    text = (f"The {n} curve-rails the plan acts on first, simulated again with the "
            f"high-fidelity simulator for every vehicle of their traffic "
            f"({s.get('verify.scenarios', '')} scenarios) and summed over the mix as the "
            f"risk table is. The grinding decision (artificial "
            f"removal needed, or the crack at the limit already) agrees on "
            f"{s.get('verify.decisions_agree', '')} and changes on "
            f"{s.get('verify.decisions_changed', '')}; the simulator's rate lies inside the "
            f"surrogate's 90 % interval (mean ± 1.645 std) on "
            f"{s.get('verify.crack_growth_inside_90', '')} of {n} for crack growth and "
            f"{s.get('verify.natural_wear_inside_90', '')} of {n} for natural wear; "
            f"{s.get('verify.not_converged', '')} simulations did not converge. The table is "
            "verify.csv.")
    return Section(SECTION_TITLES[7], [Text(text), _table(shown, _VERIFY_COLUMNS,
                                                          "The surrogate against the simulator")])


def report_sections(folder: PlanFolder, top: int | None = DEFAULT_TOP,
                    curves: int = DEFAULT_CURVES) -> list[Section]:
    """The eight sections of a plan report (:data:`SECTION_TITLES`).

    Parameters
    ----------
    folder : PlanFolder
        A read plan folder.
    top : int or None
        Risk-table rows shown (None: all).
    curves : int
        Highest-risk curve-rails drawn in section 4.

    Returns
    -------
    list of Section
        Figures: the traffic mix, one per drawn curve-rail, the monthly
        capacity use and the baseline comparison (``3 + min(curves, rows)``).

    Raises
    ------
    ValueError
        ``top`` or ``curves`` below 1, or the folder lacks data a section needs.
    """
    if top is not None and top < 1:
        raise ValueError(f"top must be at least 1, not {top}")
    if curves < 1:
        raise ValueError(f"curves must be at least 1, not {curves}")
    return [_network(folder), _risk(folder, top), _plan(folder), _curves(folder, curves),
            _capacity(folder), _comparison(folder), _model(folder), _verify(folder)]
