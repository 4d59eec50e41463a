"""The plan checked by the simulator: the highest-risk curve-rails simulated again.

A plan acts on the surrogate's answers.  :func:`verify_risk` takes the
``n`` curve-rails it acts on first (the risk table's order,
:func:`planner.risk.risk_order`), simulates every vehicle of their traffic
mix again with the high-fidelity simulator (:class:`planner.models.SimulatorModel`;
under a store version's calibration the simulator's answers are rescaled by
it, as the surrogate's are, and under a fidelity correction scaled by the
same factors), sums them over the mix exactly as the risk
table does (:func:`planner.risk.risk_columns`) and sets both answers side
by side: crack growth, natural wear and the artificial removal they call
for, whether the simulator's rate lies inside the surrogate's 90 % interval
(mean +- 1.645 standard deviations) and whether the grinding decision
(artificial removal needed or not) would change.  Under a fidelity
correction the surrogate's interval holds the correction's own spread too
(:class:`planner.models.CorrectedModel`), which the check, applying the same
factors to both, does not test: its coverage then reads high.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from planner.models import CalibratedModel, CorrectedModel, SimulatorModel
from planner.risk import RISK_TARGETS, risk_columns
from planner.traffic import traffic_mix
from surrogates.intervals import DEFAULT_LEVEL, interval_z

__all__ = ["verify_risk", "simulator_like", "INTERVAL_Z", "VERIFY_FILE", "VERIFY_COLUMNS"]

#: Two-sided 90 % normal quantile of the surrogate's interval (1.645).
INTERVAL_Z = interval_z(DEFAULT_LEVEL)
#: The table of the check in a plan folder.
VERIFY_FILE = "verify.csv"
#: Rates compared, per MGT of the curve-rail's traffic mix.
_RATES = ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT", "artificial_removal_mm_per_MGT")
#: Columns of the check's table, in order.
VERIFY_COLUMNS = ("risk_rank", "curve_id", "rail", "radius_m", "traffic",
                  *(f"{side}_{rate}" for rate in _RATES for side in ("surrogate", "simulator")),
                  "surrogate_crack_growth_mm_per_MGT_std", "surrogate_natural_wear_mm_per_MGT_std",
                  "crack_growth_inside_90", "natural_wear_inside_90",
                  "surrogate_grinding_needed", "simulator_grinding_needed", "decision_changes",
                  "simulator_converged")


def simulator_like(model):
    """The simulator behind ``model``'s interface, under its calibration and its
    fidelity correction where it has them."""
    if isinstance(model, CorrectedModel):
        return CorrectedModel(simulator_like(model.model), model.correction, domain_test=False)
    simulator = SimulatorModel([*RISK_TARGETS, *(f"low_{name}" for name in RISK_TARGETS)])
    if isinstance(model, CalibratedModel):
        return CalibratedModel(simulator, model.calibration, model.card_)
    return simulator


def verify_risk(risk: pd.DataFrame, model, n: int) -> tuple[pd.DataFrame, dict]:
    """Simulate the ``n`` highest-ranked curve-rails of a risk table again.

    Parameters
    ----------
    risk : DataFrame
        :func:`planner.risk.curve_risk`'s table under ``model`` (the network's
        columns and the risk columns).
    model : surrogate or CalibratedModel
        The model that answered it: its calibration, if any, applies to the
        simulator too.
    n : int
        Curve-rails to check, >= 1 (fewer when the network has fewer).

    Returns
    -------
    (DataFrame, dict)
        The table (:data:`VERIFY_COLUMNS`, by rank) and the summary counts:
        ``verify.curve_rails``, ``verify.scenarios`` (simulations, one per
        vehicle of each mix), ``verify.decisions_agree``,
        ``verify.decisions_changed``, ``verify.crack_growth_inside_90``,
        ``verify.natural_wear_inside_90`` and ``verify.not_converged``
        (no timing, so that identical runs write identical summaries).

    Raises
    ------
    ValueError
        One line, where ``n`` is not a whole number >= 1.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"verify: the number of curve-rails to check must be a whole number "
                         f">= 1, got {n!r}")
    top = risk.sort_values("risk_rank", kind="stable").head(int(n)).reset_index(drop=True)
    simulated = risk_columns(top, simulator_like(model))
    table = {name: top[name].to_numpy() for name in ("risk_rank", "curve_id", "rail",
                                                    "radius_m", "traffic")}
    for rate in _RATES:
        table[f"surrogate_{rate}"] = top[rate].to_numpy(dtype=float)
        table[f"simulator_{rate}"] = np.asarray(simulated[rate], dtype=float)
    for rate in _RATES[:2]:
        std = top[f"{rate}_std"].to_numpy(dtype=float)
        table[f"surrogate_{rate}_std"] = std
        table[f"{rate.removesuffix('_mm_per_MGT')}_inside_90"] = (
            np.abs(table[f"simulator_{rate}"] - table[f"surrogate_{rate}"]) <= INTERVAL_Z * std)
    table["surrogate_grinding_needed"] = top["grinding_needed"].to_numpy(dtype=bool)
    table["simulator_grinding_needed"] = np.asarray(simulated["grinding_needed"], dtype=bool)
    table["decision_changes"] = (table["surrogate_grinding_needed"]
                                 != table["simulator_grinding_needed"])
    table["simulator_converged"] = np.asarray(simulated["in_domain"], dtype=bool)
    frame = pd.DataFrame(table)[list(VERIFY_COLUMNS)]
    changed = int(frame["decision_changes"].sum())
    summary = {
        "verify.curve_rails": len(frame),
        "verify.scenarios": int(sum(len(mix) for mix in traffic_mix(top))),
        "verify.decisions_agree": len(frame) - changed,
        "verify.decisions_changed": changed,
        "verify.crack_growth_inside_90": int(frame["crack_growth_inside_90"].sum()),
        "verify.natural_wear_inside_90": int(frame["natural_wear_inside_90"].sum()),
        "verify.not_converged": int((~frame["simulator_converged"]).sum()),
    }
    return frame, summary
