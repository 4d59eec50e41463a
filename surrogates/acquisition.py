"""Where to simulate next: the candidate scenarios a surrogate is least sure of.

Adaptive sampling picks, from a pool of candidate scenarios, those whose
simulation would teach the model most, by two criteria:

- **disagreement** (query by committee [1]_): the spread of the ensemble's
  members, averaged over the targets on the scale the model is fitted on
  (each target transformed and standardised), so that no target's units
  outweigh another's.  Members disagree where the training data are thin or
  the answer changes fast.
- **decision**: for each pair of targets ``(a, b)`` whose comparison is a
  decision (the planner's: artificial removal is needed where crack growth
  outruns natural wear), the difference ``D = a - b`` read as normal, mean
  ``d`` and standard deviation ``s = sqrt(s_a^2 + s_b^2)`` from the answers
  and their standard deviations in the targets' units, negative answers
  read as 0 as the planner reads them.  A candidate is *in doubt* where the
  probability of the wrong sign, ``Phi(-|d| / s)`` (the ``U`` criterion of
  AK-MCS [2]_), is above :data:`DECISION_DOUBT`; candidates in doubt are
  ranked by the expected size of the error, ``E[max(0, -sign(d) D)] =
  s phi(d / s) - |d| Phi(-|d| / s)`` (the closed form of [3]_'s expected
  improvement): for removal, the rate [mm/MGT] the decision may miss or
  add.  So a coin toss between two rates of 1e-5 mm/MGT, which no plan
  would notice, ranks below a likelier decision between rates that would
  change a grinding interval.  The largest over the pairs counts.

A share of the batch is chosen by the decision criterion among the
candidates in doubt, the rest by disagreement.  Each criterion picks
greedily, and after every pick the scores of the candidates near it are
multiplied by ``1 - exp(-r^2 / (2 l^2))`` (local penalisation [4]_), ``r``
the distance in the model's encoded inputs (standardised numeric inputs,
one-hot categories) and ``l`` the spacing of the batch in them, so that a
batch spreads over the regions in doubt instead of piling up on one.

References
----------
.. [1] H.S. Seung, M. Opper, H. Sompolinsky, "Query by committee",
   Proceedings of the Fifth Annual Workshop on Computational Learning
   Theory (1992) 287-294, doi:10.1145/130385.130417.
.. [2] B. Echard, N. Gayton, M. Lemaire, "AK-MCS: An active learning
   reliability method combining Kriging and Monte Carlo Simulation",
   Structural Safety 33 (2011) 145-154, doi:10.1016/j.strusafe.2011.01.002.
.. [3] D.R. Jones, M. Schonlau, W.J. Welch, "Efficient global optimization
   of expensive black-box functions", Journal of Global Optimization 13
   (1998) 455-492, doi:10.1023/A:1008306431147.
.. [4] J. Gonzalez, Z. Dai, P. Hennig, N. Lawrence, "Batch Bayesian
   optimization via local penalization", Proceedings of the 19th
   International Conference on Artificial Intelligence and Statistics,
   PMLR 51 (2016) 648-657.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr

#: A candidate's decision is in doubt when the model's probability of having
#: it wrong is above this (``|U|`` below about 3.1).
DECISION_DOUBT = 1e-3
#: Standard deviation of a uniform coordinate over its range, ``1 / sqrt(12)``:
#: the training inputs' scale relative to their range.
_UNIFORM_STD = 12 ** -0.5


@dataclass(frozen=True)
class Selection:
    """The candidates chosen, in the order they were picked.

    Attributes
    ----------
    index : ndarray of int
        Positions in the candidate pool.
    criterion : ndarray of str
        ``"decision"`` or ``"disagreement"`` per pick.
    score : ndarray of float
        The criterion's value at each pick (before the penalisation): the
        decision's expected error (in the decision targets' units), or the
        mean standardised spread.
    """

    index: np.ndarray
    criterion: np.ndarray
    score: np.ndarray

    def summary(self) -> dict:
        """Counts and score ranges per criterion (JSON-able), for provenance records."""
        out = {}
        for name in ("decision", "disagreement"):
            scores = self.score[self.criterion == name]
            out[name] = {"n": int(scores.size),
                         "score_min": float(scores.min()) if scores.size else None,
                         "score_max": float(scores.max()) if scores.size else None}
        return out


def decision_doubt(answers, pairs) -> tuple[np.ndarray, np.ndarray]:
    """Probability that the sign of ``a - b`` is wrong, and the expected error's size.

    Parameters
    ----------
    answers : mapping of str to array
        ``<target>`` and ``<target>_std`` columns (:meth:`predict_frame`'s).
    pairs : list of (str, str)
        Target pairs ``(a, b)`` whose comparison ``a > b`` is a decision.

    Returns
    -------
    probability : ndarray
        ``Phi(-|d| / s)``, in [0, 0.5]; 0 where an answer is NaN.
    expected_error : ndarray
        ``s phi(d / s) - |d| Phi(-|d| / s)``, in the targets' units.
        Each the largest over ``pairs`` (see the module notes).

    Examples
    --------
    An answer on the boundary is a coin toss, whose expected error is
    ``s / sqrt(2 pi)``; one three deviations away is all but sure:

    >>> import numpy as np
    >>> answers = {"a": np.array([1.0, 1.0]), "a_std": np.array([0.3, 0.3]),
    ...            "b": np.array([1.0, 2.27]), "b_std": np.array([0.3, 0.3])}
    >>> probability, error = decision_doubt(answers, [("a", "b")])
    >>> np.round(probability, 3), np.round(error, 4)
    (array([0.5  , 0.001]), array([0.1693, 0.0002]))
    """
    n = len(np.asarray(answers[pairs[0][0]])) if pairs else 0
    probability, expected_error = np.zeros(n), np.zeros(n)
    for a, b in pairs:
        difference = np.abs(np.clip(np.asarray(answers[a], dtype=float), 0.0, None)
                            - np.clip(np.asarray(answers[b], dtype=float), 0.0, None))
        spread = np.hypot(np.asarray(answers[f"{a}_std"], dtype=float),
                          np.asarray(answers[f"{b}_std"], dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            u = difference / spread
            p = np.where(spread > 0, ndtr(-u), np.where(difference == 0, 0.5, 0.0))
            e = np.where(spread > 0, spread * np.exp(-0.5 * u * u) / np.sqrt(2.0 * np.pi)
                         - difference * p, 0.0)
        probability = np.maximum(probability, np.nan_to_num(p, nan=0.0))
        expected_error = np.maximum(expected_error, np.nan_to_num(e, nan=0.0))
    return probability, expected_error


def select_scenarios(model, candidates, n: int, decisions=(), decision_share: float = 0.5
                     ) -> Selection:
    """Choose ``n`` of ``candidates`` to simulate next.

    Parameters
    ----------
    model : fitted surrogate (estimator or prediction-only)
        An ensemble (its spread is the disagreement); a model without
        members' spread (a polynomial's is constant) leaves disagreement to
        the penalisation alone.
    candidates : DataFrame
        Candidate scenarios with the model's input columns, e.g. a plain
        Latin hypercube of the design space.
    n : int
        How many to choose, 1 <= n <= len(candidates).
    decisions : list of (str, str)
        Target pairs ``(a, b)`` whose comparison ``a > b`` is a decision
        (see the module notes); empty: disagreement alone.
    decision_share : float
        Share of the batch chosen by the decision criterion, in [0, 1]
        (fewer when fewer candidates are in doubt; the rest go to
        disagreement).

    Returns
    -------
    Selection

    Raises
    ------
    ValueError
        A bad ``n`` or ``decision_share``, a pair naming a target the model
        does not predict, or candidates the model cannot read (one line).

    Examples
    --------
    >>> selection = select_scenarios(model, candidates, 100,            # doctest: +SKIP
    ...     decisions=[("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT")])
    >>> candidates.iloc[selection.index]                                # doctest: +SKIP
    """
    if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool)
            and 1 <= n <= len(candidates)):
        raise ValueError(f"n must be an integer in [1, {len(candidates)}] (the candidates), "
                         f"got {n!r}")
    if not 0.0 <= decision_share <= 1.0:
        raise ValueError(f"decision_share must be in [0, 1], got {decision_share!r}")
    targets = list(model.target_names_)
    unknown = [name for pair in decisions for name in pair if name not in targets]
    if unknown:
        raise ValueError(f"decision target(s) {', '.join(unknown)} not predicted by the model "
                         f"(it predicts {', '.join(targets)})")
    Z, _, spread = model.predict_fitted_scale(candidates)
    readable = np.isfinite(Z).all(axis=1)
    disagreement = np.where(readable, np.nan_to_num(spread, nan=0.0).mean(axis=1), 0.0)
    doubt, error = decision_doubt(model.predict_frame(candidates), decisions) if decisions \
        else (np.zeros(len(candidates)), np.zeros(len(candidates)))
    in_doubt = readable & (doubt > DECISION_DOUBT)
    numeric = len(model.numeric_inputs_)
    length = (n ** (-1.0 / max(numeric, 1))) / _UNIFORM_STD
    picker = _Picker(np.where(readable[:, None], Z, 0.0), readable, length)
    by_decision = min(int(round(decision_share * n)), int(np.count_nonzero(in_doubt)))
    picker.pick(np.where(in_doubt, error, 0.0), by_decision, "decision")
    picker.pick(disagreement, n - by_decision, "disagreement")
    return picker.selection()


class _Picker:
    """Greedy picks under local penalisation (see the module notes)."""

    def __init__(self, Z: np.ndarray, allowed: np.ndarray, length: float):
        self.Z = Z
        self.penalty = allowed.astype(float)
        self.two_l2 = 2.0 * length * length
        self.index, self.criterion, self.score = [], [], []

    def pick(self, score: np.ndarray, k: int, name: str) -> None:
        for _ in range(k):
            weighted = score * self.penalty
            i = int(np.argmax(weighted))
            if weighted[i] <= 0.0:  # no score left: the candidate farthest from the picks
                i = int(np.argmax(self.penalty))
                if self.penalty[i] == 0.0:
                    raise ValueError("too few candidates the model can read for this batch")
            self.index.append(i)
            self.criterion.append(name)
            self.score.append(float(score[i]))
            d2 = ((self.Z - self.Z[i]) ** 2).sum(axis=1)
            self.penalty *= -np.expm1(-d2 / self.two_l2)
            self.penalty[i] = 0.0

    def selection(self) -> Selection:
        return Selection(np.asarray(self.index, dtype=np.int64),
                         np.asarray(self.criterion, dtype=object),
                         np.asarray(self.score, dtype=float))
