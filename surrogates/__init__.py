"""surrogates: fast meta-models of the high-fidelity simulator's outputs.

Generic over any table of inputs and outputs: column names and units come
from the dataset's metadata, never from :mod:`highfi`.

Models (scikit-learn estimators: ``fit``, ``predict``, ``get_params``)

* :class:`PolynomialSurrogate` -- ridge-regularised polynomial response
  surface; uncertainty from the cross-validated residual spread.
* :class:`NeuralSurrogate` -- ensemble of MLPs trained with PyTorch, with
  early stopping; uncertainty from the ensemble's spread; predictions by a
  NumPy forward pass.

Every model transforms each target (``log``, ``asinh`` or ``identity``,
chosen from the data with ``"auto"``), records its training domain and
answers :meth:`predict_frame` with predictions, ``<target>_std`` columns and
an ``in_domain`` flag per row.

Validation: :func:`validate` (k-fold), :func:`held_out`, :func:`metrics`
(R², RMSE, MAE, max error in the target's units, R² on the transformed
scale, sign agreement of signed targets), :func:`learning_curve`,
:func:`learning_curve_plot`, :func:`parity_plot`.

Tuning: :func:`tune` (Optuna TPE sampler, median pruner, optional shared RDB
storage) over the degree and penalty of the polynomial and the width,
depth, learning rate and weight decay of the networks.

Adaptive sampling: :func:`select_scenarios` (the candidates where an
ensemble disagrees most or is least sure of a decision, spread by local
penalisation), :mod:`surrogates.acquisition`.

Model artifacts: :func:`save` / :func:`load` (a folder: JSON model card
plus ``.npz`` arrays, never unpickled; ``load(..., estimator=False)`` gives
the prediction-only model of :mod:`surrogates.predictors`, without
scikit-learn or torch).
"""

from importlib import import_module

#: Public name -> the submodule that defines it.  Submodules load on first
#: use, so loading a model and predicting never imports torch, Optuna or
#: matplotlib (training, tuning and plots import them when called).
_EXPORTS = {
    "Selection": "acquisition", "select_scenarios": "acquisition",
    "Dataset": "data", "design_of": "data", "read_dataset": "data", "valid_rows": "data",
    "Domain": "domain",
    "NeuralSurrogate": "neural",
    "PolynomialSurrogate": "polynomial",
    "load": "store", "save": "store",
    "TargetTransform": "transforms", "choose_transform": "transforms",
    "make_transform": "transforms",
    "Tuned": "tuning", "tune": "tuning",
    "unit_of": "units",
    "calibrate_intervals": "intervals", "interval_coverage": "intervals",
    "held_out": "validation", "learning_curve": "validation",
    "learning_curve_plot": "validation", "metrics": "validation",
    "parity_plot": "validation", "split": "validation", "validate": "validation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'surrogates' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
