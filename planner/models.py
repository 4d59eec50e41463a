"""The surrogate the planner asks, and the simulator as a stand-in for it.

:func:`load_model` opens what a ``--model`` path names
(:func:`planner.store.resolve_model`): a surrogate folder written by
``magicwear train`` (``surrogates.save``), a store's model folder
``STORE/<name>`` (its ``current`` version) or a store version
``STORE/<name>/v<N>``; without a path, the default model shipped with the
package, a neural-network ensemble trained on
``datasets/reference_lhs_1000.parquet`` and
``datasets/reference_lhs_20000.parquet`` and tested on
``datasets/reference_lhs_2000.parquet``.  Rebuild it with::

    magicwear train --data datasets/reference_lhs_1000.parquet \\
        datasets/reference_lhs_20000.parquet \\
        --test-data datasets/reference_lhs_2000.parquet --kind nn --seed 0 \\
        --hidden 64 64 64 --epochs 2000 --lr 2e-3 --weight-decay 1e-3 --batch-size 512 \\
        --patience 150 \\
        --targets crack_growth_mm_per_MGT natural_wear_mm_per_MGT di_per_axle fi_surf \\
                  tgamma_N wear_area_mm2 low_crack_growth_mm_per_MGT \\
                  low_natural_wear_mm_per_MGT low_di_per_axle low_fi_surf low_tgamma_N \\
                  low_wear_area_mm2 \\
        --out planner/data/default_model

A store version loads as a :class:`CalibratedModel`: the surrogate's answers
mapped onto the calibrated damage parameters
(:meth:`planner.retrain.calibration.Calibration.adjust`).

:class:`SimulatorModel` answers the same questions with the high-fidelity
simulator (exact within the model chain, no uncertainty, seconds instead of
microseconds), to check the surrogate's ranking against.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from planner.store import resolve_model

__all__ = ["load_model", "SimulatorModel", "CalibratedModel"]


def load_model(path: str | Path | None = None, *, estimator: bool = False):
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

    Returns
    -------
    surrogate or CalibratedModel
        The surrogate itself for a surrogate folder; a :class:`CalibratedModel`
        for a store version, whose ``card_`` names the store model, its
        version and its calibration.

    Raises
    ------
    ValueError
        One line naming the path: see :func:`planner.store.resolve_model`,
        ``surrogates.load`` and ``Calibration.from_json``.

    Examples
    --------
    >>> model = load_model()
    >>> model.card_["kind"]
    'neural'
    """
    import surrogates  # the network stack loads only when a model is asked for

    resolved = resolve_model(path)
    surrogate = surrogates.load(resolved.surrogate, estimator=estimator)
    if resolved.calibration is None:
        return surrogate
    from planner.retrain.calibration import Calibration

    try:
        calibration = Calibration.from_json(resolved.calibration.read_text())
    except ValueError as error:
        raise ValueError(f"{resolved.calibration}: {error}") from None
    return CalibratedModel(surrogate, calibration,
                           resolved.card(surrogate.card_, calibration.to_dict()))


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
