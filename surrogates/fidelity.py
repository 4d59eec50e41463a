"""A multi-fidelity correction: the quasi-static tier's rates scaled towards the time-domain tier's.

The surrogates learn the quasi-static tier from thousands of scenarios; the
time-domain tier (:mod:`highfi.dynamics`) costs a hundred times more per
scenario, so a few hundred of its runs (``magicwear doe run --tier
dynamic-curve``) can only correct them.  :class:`FidelityCorrection` fits
the logarithm of the ratio of the two tiers' results, per target, with a
small network ensemble of the scenario's inputs
(:class:`surrogates.NeuralSurrogate`, :data:`NEURAL_RATIO`) or a
second-order polynomial response surface (:class:`surrogates.PolynomialSurrogate`,
ridge-regularised with cross-validated penalties), measures each log
ratio's out-of-fold residual spread, and multiplies a quasi-static result
(the simulator's or a surrogate's prediction) by the fitted ratio.

Both tiers' values are floored before the ratio is taken (the 5th
percentile of the positive training values of each target and tier), so
that rates of zero (no crack growth) give finite logarithms.
:meth:`~FidelityCorrection.save` keeps a fitted correction as a surrogate
folder of the ratio model (``magicwear fidelity`` writes one), which
:meth:`surrogates.fidelity_ratio.FidelityRatio.load` reads back without
scikit-learn; both answer as :class:`~surrogates.fidelity_ratio.FidelityRatio`
does (the factor, its spread and the domain test that
``planner.models.CorrectedModel`` applies).

Examples
--------
A ratio that depends on one input is recovered from its samples:

>>> import numpy as np, pandas as pd
>>> rng = np.random.default_rng(0)
>>> X = pd.DataFrame({"radius_m": rng.uniform(300, 3000, 80),
...                   "speed_kmh": rng.uniform(40, 160, 80)})
>>> low = pd.DataFrame({"tgamma_N": rng.uniform(10, 200, 80)})
>>> high = low * np.exp(-0.5 + X[["radius_m"]].to_numpy() / 3000)
>>> correction = FidelityCorrection(targets=("tgamma_N",)).fit(X, high, low)
>>> factor = correction.factor(pd.DataFrame({"radius_m": [1500.0], "speed_kmh": [100.0]}))
>>> bool(abs(float(factor["tgamma_N"].iloc[0]) - np.exp(-0.5 + 1500 / 3000)) < 0.01)
True
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator

from surrogates.fidelity_ratio import KINDS, RATIO_PREFIX, FidelityRatio, floored_log
from surrogates.polynomial import PolynomialSurrogate

__all__ = ["FidelityCorrection", "CORRECTED_TARGETS", "FLOOR_QUANTILE", "NEURAL_RATIO",
           "RESIDUAL_FOLDS"]

#: Targets corrected by default: the rates and per-passage results the planner
#: reads (the damage index with the T-gamma it follows from).
CORRECTED_TARGETS = ("tgamma_N", "di_per_axle", "wear_area_mm2", "natural_wear_mm_per_MGT",
                     "crack_growth_mm_per_MGT", "low_tgamma_N", "low_di_per_axle",
                     "low_wear_area_mm2", "low_natural_wear_mm_per_MGT",
                     "low_crack_growth_mm_per_MGT")
#: Quantile of a target's positive training values that floors it before the logarithm.
FLOOR_QUANTILE = 0.05
#: The neural ratio's recipe (:class:`surrogates.NeuralSurrogate` parameters): small
#: and strongly regularised for a few hundred scenarios.
NEURAL_RATIO = {"hidden": (32, 32), "ensemble": 5, "epochs": 1500, "patience": 100,
                "weight_decay": 1e-2}
#: Folds of the cross-validation that measures a neural ratio's residual spread.
RESIDUAL_FOLDS = 5


class FidelityCorrection(FidelityRatio, BaseEstimator):
    """Fitted ratio of a high-fidelity to a low-fidelity result, per target.

    Parameters
    ----------
    targets : sequence of str
        Result names corrected (:data:`CORRECTED_TARGETS`).
    kind : {"polynomial", "neural"}
        The model of the log ratios: a ridge-regularised polynomial of
        ``degree`` (seconds to fit), or a small network ensemble
        (:data:`NEURAL_RATIO`), which ``magicwear fidelity`` fits by default
        (it predicts the time-domain tier better, README).
    degree : int
        Degree of the polynomial of the log ratio.
    network : dict, optional
        :class:`surrogates.NeuralSurrogate` parameters replacing
        :data:`NEURAL_RATIO`'s.
    seed : int
        Seed of the network's initialisation and of the cross-validation folds.

    Attributes
    ----------
    floors_ : dict
        Target -> the floor of its values [its unit].
    model_ : PolynomialSurrogate or NeuralSurrogate
        The fit of the log ratios (targets ``log_ratio_<name>``).
    residual_log_std_ : dict
        Target -> the out-of-fold residual standard deviation of its log ratio.
    corrected_ : tuple of str
        The corrected targets, in the order of ``model_``'s.
    """

    def __init__(self, targets=CORRECTED_TARGETS, kind="polynomial", degree=2, network=None,
                 seed=0):
        self.targets = targets
        self.kind = kind
        self.degree = degree
        self.network = network
        self.seed = seed

    def _ratio_model(self):
        if self.kind == "polynomial":
            return PolynomialSurrogate(degree=self.degree, transforms="identity")
        from surrogates.neural import NeuralSurrogate

        return NeuralSurrogate(**{**NEURAL_RATIO, **(self.network or {})},
                               transforms="identity", seed=self.seed)

    def _residual_spread(self, X: pd.DataFrame, ratios: pd.DataFrame) -> np.ndarray:
        """Each log ratio's out-of-fold residual standard deviation: the polynomial's
        cross-validated one, or a neural ratio's over :data:`RESIDUAL_FOLDS` folds."""
        if self.kind == "polynomial":
            return np.asarray(self.model_.residual_std_, float)
        folds = np.random.default_rng(self.seed).permutation(len(X)) % RESIDUAL_FOLDS
        residuals = np.empty(ratios.shape)
        for fold in range(RESIDUAL_FOLDS):
            held = folds == fold
            model = self._ratio_model().fit(X[~held], ratios[~held])
            predicted = np.asarray(model.predict(X[held]), float).reshape(int(held.sum()), -1)
            residuals[held] = ratios[held].to_numpy() - predicted
        return np.std(residuals, axis=0, ddof=1)

    def _log_ratio(self, high: pd.DataFrame, low: pd.DataFrame) -> pd.DataFrame:
        return pd.DataFrame({f"{RATIO_PREFIX}{name}": floored_log(high[name], floor)
                             - floored_log(low[name], floor)
                             for name, floor in self.floors_.items()})

    def fit(self, X: pd.DataFrame, y_high: pd.DataFrame, y_low: pd.DataFrame):
        """Fit the log ratios of ``y_high`` over ``y_low`` (same rows as ``X``).

        Parameters
        ----------
        X : DataFrame
            The scenarios' inputs (numeric and categorical columns).
        y_high, y_low : DataFrame
            The two tiers' results, with every target as a column.
        """
        missing = [name for name in self.targets
                   if name not in y_high.columns or name not in y_low.columns]
        if missing:
            raise ValueError(f"FidelityCorrection: results lack {', '.join(missing)}")
        if not len(X) == len(y_high) == len(y_low):
            raise ValueError("FidelityCorrection: X, y_high and y_low need the same rows")
        if self.kind not in KINDS:
            raise ValueError(f"FidelityCorrection: kind must be one of {', '.join(KINDS)}, "
                             f"got {self.kind!r}")
        self.floors_ = {}
        for name in self.targets:
            values = np.concatenate([y_high[name].to_numpy(float), y_low[name].to_numpy(float)])
            positive = values[values > 0.0]
            if positive.size == 0:
                raise ValueError(f"FidelityCorrection: {name} is never positive")
            self.floors_[name] = float(np.quantile(positive, FLOOR_QUANTILE))
        ratios = self._log_ratio(y_high.reset_index(drop=True), y_low.reset_index(drop=True))
        X = X.reset_index(drop=True)
        self.model_ = self._ratio_model().fit(X, ratios)
        self.corrected_ = tuple(self.floors_)
        self.residual_log_std_ = dict(zip(self.corrected_, self._residual_spread(X, ratios)))
        return self

    def save(self, directory, *, metrics: dict | None = None,
             provenance: dict | None = None) -> Path:
        """Write the fitted correction to ``directory`` (absent or empty).

        The folder is a surrogate artifact (:func:`surrogates.save`) of the
        ratio model, whose targets ``log_ratio_<name>`` name what it
        corrects; the floors, the kind and degree and the residual spreads go
        into its card's provenance (``magicwear.fidelity``) beside
        ``provenance``.

        Parameters
        ----------
        directory : path
        metrics : dict, optional
            Held-out figures to record in the card (``metrics``).
        provenance : dict, optional
            Where the two tiers' datasets came from.
        """
        from surrogates.store import save

        record = {"magicwear.fidelity": {"floors": self.floors_, "kind": self.kind,
                                         "degree": self.degree,
                                         "floor_quantile": FLOOR_QUANTILE,
                                         "residual_log_std": self.residual_log_std_}}
        record.update(provenance or {})
        return save(self.model_, directory, metrics=metrics, provenance=record)
