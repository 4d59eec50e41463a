"""The grinding decision read from a surrogate's targets, and how often a model gets it right.

Artificial removal is needed where crack growth outruns natural wear, both
read as 0 where negative (:func:`removal_needed`; the rule of
:func:`planner.risk.risk_columns` for one vehicle, before the crack-limit
check).  :func:`decision_pairs` finds the (crack growth, natural wear)
targets of each rail among a model's targets; :func:`decision_agreement`
scores a model's decisions against the simulator's on test scenarios.
"""

from __future__ import annotations

import numpy as np

__all__ = ["RAIL_PREFIXES", "decision_pairs", "removal_needed", "decision_agreement"]

#: Target-name prefix of each rail.
RAIL_PREFIXES = {"high": "", "low": "low_"}


def decision_pairs(targets) -> list[tuple[str, str]]:
    """Per rail (high, then low), the (crack growth, natural wear) targets among ``targets``.

    >>> decision_pairs(["tgamma_N", "crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT"])
    [('crack_growth_mm_per_MGT', 'natural_wear_mm_per_MGT')]
    """
    pairs = [(f"{prefix}crack_growth_mm_per_MGT", f"{prefix}natural_wear_mm_per_MGT")
             for prefix in RAIL_PREFIXES.values()]
    return [pair for pair in pairs if pair[0] in targets and pair[1] in targets]


def removal_needed(crack_growth, natural_wear) -> np.ndarray:
    """Whether artificial removal is needed: crack growth above natural wear [mm/MGT].

    >>> removal_needed([0.02, 0.01, -0.001], [0.01, 0.02, -0.002]).tolist()
    [True, False, False]
    """
    return (np.clip(np.asarray(crack_growth, dtype=float), 0.0, None)
            > np.clip(np.asarray(natural_wear, dtype=float), 0.0, None))


def decision_agreement(truth, predicted, pairs) -> dict:
    """The model's grinding decisions against the simulator's, per rail.

    Parameters
    ----------
    truth, predicted : mapping of str to array-like
        The simulator's and the model's values of the pairs' targets.
    pairs : list of (str, str)
        From :func:`decision_pairs`.

    Returns
    -------
    dict
        Per rail (``high``, ``low``, keyed by the crack-growth target's
        prefix): ``n``, ``agree`` (share of rows with the same decision),
        ``removal_needed`` (rows where the simulator needs it), ``found``
        (of those, where the model does too) and ``false_alarms`` (where only
        the model does).

    Examples
    --------
    >>> truth = {"crack_growth_mm_per_MGT": [0.02, 0.0, 0.0],
    ...          "natural_wear_mm_per_MGT": [0.01, 0.1, 0.1]}
    >>> model = {"crack_growth_mm_per_MGT": [0.03, 0.2, 0.0],
    ...          "natural_wear_mm_per_MGT": [0.01, 0.1, 0.1]}
    >>> decision_agreement(truth, model, decision_pairs(list(truth)))["high"]["agree"]
    0.6666666666666666
    """
    rails = {prefix: rail for rail, prefix in RAIL_PREFIXES.items()}
    out = {}
    for crack, wear in pairs:
        rail = rails[crack[:-len("crack_growth_mm_per_MGT")]]
        actual = removal_needed(truth[crack], truth[wear])
        guess = removal_needed(predicted[crack], predicted[wear])
        out[rail] = {"n": int(actual.size), "agree": float(np.mean(actual == guess)),
                     "removal_needed": int(actual.sum()), "found": int(np.sum(actual & guess)),
                     "false_alarms": int(np.sum(guess & ~actual))}
    return out
