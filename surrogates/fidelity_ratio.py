"""A fitted multi-fidelity ratio, answered without scikit-learn.

:class:`FidelityRatio` holds what a fitted correction answers with: the
ratio model of the time-domain tier's results over the quasi-static
tier's (targets ``log_ratio_<name>``, :data:`RATIO_PREFIX`; a polynomial
or a network ensemble), the corrected targets, the floors the ratio was
fitted with and each log ratio's out-of-fold residual spread.  It gives the factor, its
spread and the domain test (:meth:`FidelityRatio.answers`), and scales a
quasi-static result (:meth:`FidelityRatio.predict`).
:meth:`FidelityRatio.load` reads a folder written by
:meth:`surrogates.fidelity.FidelityCorrection.save` (``magicwear fidelity``)
with the prediction-only model (``surrogates.load(...,
estimator=False)``), so that a planner applying a correction imports
neither scikit-learn nor torch; :class:`surrogates.fidelity.FidelityCorrection`,
the estimator that fits one, answers the same way.

Examples
--------
>>> from pathlib import Path
>>> ratio = FidelityRatio.load(Path(__file__).parents[1] / "planner" / "data"
...                            / "fidelity_correction")
>>> ratio.corrected_[:2]
('tgamma_N', 'di_per_axle')
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["FidelityRatio", "RATIO_PREFIX", "KINDS", "floored_log"]

#: Prefix of the fitted log ratio's name: target ``log_ratio_<name>`` corrects ``<name>``.
RATIO_PREFIX = "log_ratio_"
#: The ratio models a correction holds (``magicwear fidelity --kind``).
KINDS = ("neural", "polynomial")


def floored_log(values, floor: float) -> np.ndarray:
    """``log(max(values, floor))``: a target's values on the scale its ratio is fitted on."""
    return np.log(np.maximum(np.asarray(values, dtype=float), floor))


class FidelityRatio:
    """The fitted ratio (time-domain over quasi-static tier) of every corrected target.

    Attributes
    ----------
    model_ : fitted surrogate or its prediction-only model
        The fit of the log ratios (targets ``log_ratio_<name>``).
    corrected_ : tuple of str
        The corrected targets, in the order of ``model_``'s.
    floors_ : dict
        Target -> the floor of its values before the logarithm [its unit].
    residual_log_std_ : dict
        Target -> the out-of-fold residual standard deviation of its log ratio.
    card_ : dict
        The ratio model's card (a loaded ratio only).
    """

    def factor(self, X: pd.DataFrame) -> pd.DataFrame:
        """The fitted ratio (high over low fidelity) of every target at ``X``."""
        # Columns in the order of the fit's targets (log_ratio_<name> per target).
        predicted = np.asarray(self.model_.predict(X), float).reshape(len(X), -1)
        return pd.DataFrame({name: np.exp(predicted[:, k])
                             for k, name in enumerate(self.corrected_)}, index=X.index)

    def answers(self, X) -> dict[str, np.ndarray]:
        """The ratio of every target at ``X``, its spread and the domain test.

        Parameters
        ----------
        X : DataFrame or mapping of str to array
            The queries' inputs (others are ignored).

        Returns
        -------
        dict of str to ndarray
            ``<name>`` (the factor) and ``<name>_log_std`` (the out-of-fold
            residual standard deviation of the fitted log ratio, the same for
            every query) for every corrected target; ``in_domain`` (bool: the query
            lies among the scenarios the ratio was fitted on) and
            ``domain_note`` (why not, "" where it does).
        """
        columns = self.model_.predict_columns(X)
        out = {}
        for name in self.corrected_:
            out[name] = np.exp(columns[f"{RATIO_PREFIX}{name}"])
            out[f"{name}_log_std"] = np.full(out[name].shape, self.residual_log_std_[name])
        out["in_domain"] = np.asarray(columns["in_domain"], bool)
        out["domain_note"] = np.asarray(columns["domain_note"], object)
        return out

    def predict(self, X: pd.DataFrame, y_low: pd.DataFrame) -> pd.DataFrame:
        """``y_low``'s targets times the fitted ratio (the other columns unchanged)."""
        corrected = y_low.copy()
        factor = self.factor(X)
        for name in self.corrected_:
            corrected[name] = y_low[name].to_numpy(float) * factor[name].to_numpy()
        return corrected

    @classmethod
    def load(cls, directory) -> FidelityRatio:
        """A ratio written by :meth:`surrogates.fidelity.FidelityCorrection.save`.

        Raises
        ------
        ValueError
            One line, for a folder that is no surrogate artifact or whose
            targets are not log ratios.
        """
        from surrogates.store import load

        model = load(directory, estimator=False)
        names = list(model.target_names_)
        if not names or not all(name.startswith(RATIO_PREFIX) for name in names):
            raise ValueError(f"{directory}: not a fidelity correction (its targets are "
                             f"{', '.join(names)}, not {RATIO_PREFIX}<name>)")
        record = model.card_["training"]["provenance"].get("magicwear.fidelity", {})
        ratio = cls()
        ratio.model_ = model
        ratio.corrected_ = tuple(name.removeprefix(RATIO_PREFIX) for name in names)
        ratio.floors_ = {name: float(value) for name, value in record.get("floors", {}).items()}
        spreads = record.get("residual_log_std", {})
        missing = [name for name in ratio.corrected_ if name not in spreads]
        if missing:
            raise ValueError(f"{directory}: not a fidelity correction of this version (its card "
                             f"holds no residual spread of {', '.join(missing)})")
        ratio.residual_log_std_ = {name: float(spreads[name]) for name in ratio.corrected_}
        ratio.card_ = model.card_
        return ratio
