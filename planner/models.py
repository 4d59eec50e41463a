"""The surrogate the planner asks, and the simulator as a stand-in for it.

:func:`load_model` opens what a ``--model`` path names
(:func:`planner.store.resolve_model`): a surrogate folder written by
``magicwear train`` (``surrogates.save``), a store's model folder
``STORE/<name>`` (its ``current`` version) or a store version
``STORE/<name>/v<N>``; without a path, the default model shipped with the
package, a neural-network ensemble trained on
``datasets/reference_lhs_1000.parquet``,
``datasets/reference_lhs_20000.parquet`` and
``datasets/reference_lhs_20000_seed4.parquet`` and tested on
``datasets/reference_lhs_2000.parquet``.  Rebuild it with::

    magicwear train --data datasets/reference_lhs_1000.parquet \\
        datasets/reference_lhs_20000.parquet datasets/reference_lhs_20000_seed4.parquet \\
        --test-data datasets/reference_lhs_2000.parquet --kind nn --seed 0 \\
        --hidden 64 64 64 --epochs 4000 --lr 2e-3 --weight-decay 1e-3 --batch-size 512 \\
        --patience 150 \\
        --targets crack_growth_mm_per_MGT natural_wear_mm_per_MGT di_per_axle fi_surf \\
                  tgamma_N wear_area_mm2 low_crack_growth_mm_per_MGT \\
                  low_natural_wear_mm_per_MGT low_di_per_axle low_fi_surf low_tgamma_N \\
                  low_wear_area_mm2 \\
        --transforms crack_growth_mm_per_MGT=asinh low_crack_growth_mm_per_MGT=asinh \\
        --out planner/data/default_model

A store version loads as a :class:`CalibratedModel`: the surrogate's answers
mapped onto the calibrated damage parameters
(:meth:`planner.retrain.calibration.Calibration.adjust`).  With a fidelity
correction (``magicwear fidelity``, ``--fidelity-correction``) the model
loads as a :class:`CorrectedModel`: its rates scaled towards the
time-domain tier's (:class:`surrogates.fidelity_ratio.FidelityRatio`, fitted by
:class:`surrogates.fidelity.FidelityCorrection`).

:class:`SimulatorModel` answers the same questions with the high-fidelity
simulator (exact within the model chain, no uncertainty, seconds instead of
microseconds), to check the surrogate's ranking against.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from planner.store import resolve_model

__all__ = ["load_model", "SimulatorModel", "CalibratedModel", "CorrectedModel",
           "SHIPPED_CORRECTION", "SHIPPED_CORRECTION_NAME"]

#: The fidelity correction shipped with the package, fitted by ``magicwear
#: fidelity`` on ``datasets/fidelity_quasi_static.parquet`` and
#: ``datasets/fidelity_dynamic_curve.parquet`` (480 scenarios of the default
#: space, seed 21, through both tiers).
SHIPPED_CORRECTION = Path(__file__).resolve().parent / "data" / "fidelity_correction"
#: The ``--fidelity-correction`` value that names :data:`SHIPPED_CORRECTION`.
SHIPPED_CORRECTION_NAME = "shipped"


def load_model(path: str | Path | None = None, *, estimator: bool = False,
               correction: str | Path | None = None):
    """The model a ``--model`` path names (:func:`planner.store.resolve_model`).

    Parameters
    ----------
    path : path or None
        A surrogate folder, a store's model folder ``STORE/<name>``, a store
        version ``STORE/<name>/v<N>``, or None for the shipped default model.
    estimator : bool, default False
        False: the prediction-only surrogate, which loads without
        scikit-learn (``surrogates.load(..., estimator=False)``); True: the
        refittable estimator.
    correction : path, ``"shipped"`` or None
        A fidelity correction folder (``magicwear fidelity``), or
        ``"shipped"`` for :data:`SHIPPED_CORRECTION`: the answers are
        scaled by it (:class:`CorrectedModel`).

    Returns
    -------
    surrogate, CalibratedModel or CorrectedModel
        The surrogate itself for a surrogate folder; a :class:`CalibratedModel`
        for a store version, whose ``card_`` names the store model, its
        version and its calibration; either wrapped in a
        :class:`CorrectedModel` with a correction.

    Raises
    ------
    ValueError
        One line naming the path: see :func:`planner.store.resolve_model`,
        ``surrogates.load``, ``Calibration.from_json`` and
        ``FidelityRatio.load``.

    Examples
    --------
    >>> model = load_model()
    >>> model.card_["kind"]
    'neural'
    """
    import surrogates  # the network stack loads only when a model is asked for

    resolved = resolve_model(path)
    model = surrogates.load(resolved.surrogate, estimator=estimator)
    if resolved.calibration is not None:
        from planner.retrain.calibration import Calibration

        try:
            calibration = Calibration.from_json(resolved.calibration.read_text())
        except ValueError as error:
            raise ValueError(f"{resolved.calibration}: {error}") from None
        model = CalibratedModel(model, calibration,
                                resolved.card(model.card_, calibration.to_dict()))
    if correction is None:
        return model
    from surrogates.fidelity_ratio import FidelityRatio

    folder = SHIPPED_CORRECTION if str(correction) == SHIPPED_CORRECTION_NAME else correction
    try:
        loaded = FidelityRatio.load(folder)
    except ValueError as error:
        raise ValueError(f"fidelity correction {error}") from None
    return CorrectedModel(model, loaded, source=str(correction))


class CalibratedModel:
    """A surrogate whose answers follow calibrated damage parameters.

    Parameters
    ----------
    surrogate : fitted surrogate
        Answers ``predict_frame`` for the damage parameters it was trained with.
    calibration : planner.retrain.calibration.Calibration
        Those parameters and the calibrated ones.
    card : dict, optional
        The model card to answer with (default: the surrogate's);
        :func:`load_model` gives a store version's
        (:meth:`planner.store.ResolvedModel.card`).
    """

    def __init__(self, surrogate, calibration, card: dict | None = None):
        self.surrogate = surrogate
        self.calibration = calibration
        self.card_ = surrogate.card_ if card is None else card

    def predict_frame(self, X: pd.DataFrame, strict: bool = False) -> pd.DataFrame:
        """The surrogate's ``predict_frame`` with wear, crack growth and DI rescaled."""
        return self.calibration.adjust(X, self.surrogate.predict_frame(X, strict=strict))


class CorrectedModel:
    """A model whose answers are scaled by a multi-fidelity correction.

    Each corrected target's mean ``y`` becomes ``y f``, with ``f`` the
    correction's fitted ratio of the time-domain to the quasi-static tier at
    the query (:meth:`surrogates.fidelity_ratio.FidelityRatio.answers`); its
    standard deviation ``s`` becomes ``f sqrt(s^2 + y^2 r^2)``, with ``r`` the
    ratio's residual spread on the log scale (the delta method, the two
    errors taken as independent).  The other targets pass unchanged.  A query
    outside the scenarios the ratio was fitted on is flagged as out of the
    domain (``in_domain`` false, with the reason), as the surrogate's own
    domain test flags its queries.

    Parameters
    ----------
    model : surrogate, CalibratedModel or SimulatorModel
        Answers ``predict_frame``.
    correction : surrogates.fidelity_ratio.FidelityRatio
        Loaded (:meth:`~surrogates.fidelity_ratio.FidelityRatio.load`) or a
        fitted :class:`surrogates.fidelity.FidelityCorrection`.
    source : str, optional
        Where the correction came from, for the card.
    domain_test : bool, default True
        Flag the queries outside the correction's scenarios; False leaves
        ``in_domain`` the model's own (the simulator's: converged).
    """

    def __init__(self, model, correction, source: str = "", domain_test: bool = True):
        self.model = model
        self.correction = correction
        self.domain_test = domain_test
        card = dict(getattr(model, "card_", {}) or {})
        correction_card = getattr(correction, "card_", {}) or {}
        training = correction_card.get("training", {}).get("provenance", {})
        card["fidelity_correction"] = {
            "source": source, "targets": list(correction.corrected_),
            "datasets": {tier: training.get(tier) for tier in ("quasi_static", "dynamic")},
            "metrics": correction_card.get("metrics", {})}
        self.card_ = card

    def predict_columns(self, X, strict: bool = False) -> dict[str, np.ndarray]:
        """The model's answers with the corrected targets scaled, as arrays.

        Parameters
        ----------
        X : DataFrame or mapping of str to array
            The queries (the model's and the correction's inputs).
        strict : bool, default False
            Raise instead of flagging a query outside either domain.

        Returns
        -------
        dict of str to ndarray
            The columns of the model's ``predict_frame`` (``<target>``,
            ``<target>_std``, ``in_domain``, ``domain_note``).
        """
        columns = getattr(self.model, "predict_columns", None)
        if columns is not None:
            out = dict(columns(X, strict=strict))
        else:
            frame = self.model.predict_frame(
                X if isinstance(X, pd.DataFrame) else pd.DataFrame(X), strict=strict)
            out = {name: frame[name].to_numpy() for name in frame.columns}
        ratio = self.correction.answers(X)
        for name in self.correction.corrected_:
            if name not in out:
                continue
            factor, spread = ratio[name], ratio[f"{name}_log_std"]
            mean = np.asarray(out[name], dtype=float)
            std = np.asarray(out[f"{name}_std"], dtype=float)
            out[name] = mean * factor
            out[f"{name}_std"] = factor * np.sqrt(std ** 2 + (mean * spread) ** 2)
        n = len(out["in_domain"])
        outside = ~ratio["in_domain"] if self.domain_test else np.zeros(n, bool)
        if strict and outside.any():
            raise ValueError(f"{int(outside.sum())} of {n} queries lie outside the "
                             "scenarios of the fidelity correction")
        if outside.any():
            notes = np.asarray(out["domain_note"], dtype=object).copy()
            for row in np.flatnonzero(outside):
                reason = f"fidelity correction: {ratio['domain_note'][row]}"
                notes[row] = f"{notes[row]}; {reason}" if notes[row] else reason
            out["domain_note"] = notes
            out["in_domain"] = np.asarray(out["in_domain"], dtype=bool) & ~outside
        return out

    def predict_frame(self, X: pd.DataFrame, strict: bool = False) -> pd.DataFrame:
        """:meth:`predict_columns` as a table on the queries' index."""
        return pd.DataFrame(self.predict_columns(X, strict=strict), index=X.index)


class SimulatorModel:
    """The high-fidelity simulator behind the surrogate interface ``predict_frame``.

    Parameters
    ----------
    targets : sequence of str
        Result columns of :func:`highfi.simulate_batch` to answer.
    """

    def __init__(self, targets):
        self.targets = tuple(targets)

    def predict_frame(self, X: pd.DataFrame, strict: bool = False) -> pd.DataFrame:
        """Simulate every row; zero standard deviation, ``in_domain`` where converged."""
        from highfi import simulate_batch

        results = simulate_batch(X)
        out = pd.DataFrame(index=X.index)
        for name in self.targets:
            out[name] = results[name].to_numpy(dtype=float)
            out[f"{name}_std"] = 0.0
        converged = results["converged"].to_numpy(dtype=bool)
        out["in_domain"] = converged
        out["domain_note"] = np.where(converged, "", "simulation did not converge")
        if strict and not converged.all():
            raise ValueError(f"{int((~converged).sum())} scenario(s) did not converge")
        return out
