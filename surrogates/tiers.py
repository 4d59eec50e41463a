"""Two simulator tiers' datasets of one design, paired scenario by scenario.

``magicwear doe run`` simulates a design (a spec and a seed) with the
quasi-static tier or, with ``--tier dynamic-curve``, through the time-domain
tier; both datasets then hold the same scenarios under the same ids.
:func:`paired_tiers` reads the two, checks that they are one design and two
tiers, and keeps the scenarios that converged in both, in the design's
order; :func:`tier_agreement` measures how well one tier's values (or
corrected ones) predict the other's: the R² of the floored logarithms and
the median ratio, the figures of ``magicwear fidelity`` and
``benchmarks/bench_fidelity.py``.

Examples
--------
>>> import numpy as np
>>> truth = np.array([1.0, 2.0, 4.0, 8.0])
>>> tier_agreement(truth, truth / 2, floor=0.1)["median_ratio"]
2.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from surrogates.data import read_dataset
from surrogates.fidelity_ratio import floored_log

__all__ = ["PairedTiers", "paired_tiers", "tier_agreement", "QUASI_STATIC_TIER"]

#: The tier a DOE record without a ``tier`` entry was simulated with.
QUASI_STATIC_TIER = "quasi-static"


@dataclass
class PairedTiers:
    """The scenarios both tiers simulated and converged on.

    Attributes
    ----------
    inputs : DataFrame
        The scenarios' inputs (the datasets' input columns), by scenario id.
    quasi_static, dynamic : DataFrame
        Each tier's results for the same rows.
    scenarios : int
        Scenarios of the design.
    dynamic_tier : str
        The other tier's name (``dynamic-curve`` or ``dynamic-transition``).
    provenance : dict
        ``quasi_static`` and ``dynamic``: each dataset's path, DOE spec
        fingerprint, seed, size and tier.
    """

    inputs: pd.DataFrame
    quasi_static: pd.DataFrame
    dynamic: pd.DataFrame
    scenarios: int
    dynamic_tier: str
    provenance: dict


def _tier(dataset) -> str:
    record = dataset.provenance.get("magicwear.doe")
    if not isinstance(record, dict):
        raise ValueError(f"{dataset.path}: no magicwear.doe metadata (not written by "
                         "magicwear doe run)")
    return str(record.get("tier", QUASI_STATIC_TIER))


def _record(dataset, tier: str) -> dict:
    record = dataset.provenance["magicwear.doe"]
    return {"path": dataset.path, "spec_sha256": record.get("spec_sha256"),
            "seed": record.get("seed"), "n": record.get("n"), "tier": tier}


def paired_tiers(quasi_static, dynamic) -> PairedTiers:
    """Read a quasi-static and a time-domain dataset of one design, paired.

    Parameters
    ----------
    quasi_static, dynamic : path
        Datasets of ``magicwear doe run`` with the same spec and seed, the
        second with ``--tier dynamic-curve`` or ``dynamic-transition``.

    Raises
    ------
    ValueError
        One line: a file without DOE metadata, the tiers the wrong way round,
        two designs, or no scenario converged in both.
    """
    low, high = read_dataset(quasi_static), read_dataset(dynamic)
    low_tier, high_tier = _tier(low), _tier(high)
    if low_tier != QUASI_STATIC_TIER:
        raise ValueError(f"{low.path}: simulated by the {low_tier} tier, not the quasi-static one")
    if not high_tier.startswith("dynamic"):
        raise ValueError(f"{high.path}: simulated by the {high_tier} tier, not a time-domain one")
    if low.design is None or low.design != high.design:
        raise ValueError(f"{low.path} and {high.path} are not one design (spec and seed differ)")
    a = low.frame.set_index("scenario_id")
    b = high.frame.set_index("scenario_id")
    both = a.index[a["converged"].to_numpy(bool)]
    both = both[both.isin(b.index[b["converged"].to_numpy(bool)])]
    if both.empty:
        raise ValueError(f"{low.path} and {high.path}: no scenario converged in both tiers")
    inputs = [name for name in low.inputs if name in a.columns]
    return PairedTiers(inputs=a.loc[both, inputs], quasi_static=a.loc[both],
                       dynamic=b.loc[both], scenarios=len(a), dynamic_tier=high_tier,
                       provenance={"quasi_static": _record(low, low_tier),
                                   "dynamic": _record(high, high_tier)})


def tier_agreement(truth, estimate, floor: float) -> dict:
    """How well ``estimate`` predicts ``truth``: R² of the floored logs and the median ratio.

    Parameters
    ----------
    truth, estimate : array-like
        One target's values of the two (the dynamic tier's, and the
        quasi-static tier's or a corrected one), same rows.
    floor : float
        Both are floored at it before the logarithm (the correction's
        floor of the target, in its unit).

    Returns
    -------
    dict
        ``r2_log`` (1 is exact; negative is worse than the truth's mean),
        ``median_ratio`` (truth over estimate) and ``n``.
    """
    truth, estimate = floored_log(truth, floor), floored_log(estimate, floor)
    spread = np.sum((truth - truth.mean()) ** 2)
    r2 = 1.0 - np.sum((truth - estimate) ** 2) / spread if spread > 0 else float("nan")
    return {"r2_log": float(r2), "median_ratio": float(np.exp(np.median(truth - estimate))),
            "n": int(truth.size)}
