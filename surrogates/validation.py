"""Validation of surrogates: metrics per target, k-fold and held-out tests,
learning curves (and their figure) and parity plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.model_selection import KFold

from .transforms import make_transform
from .units import unit_of

METRICS = ("r2", "rmse", "mae", "max_error", "r2_transformed", "sign_agreement")


def _table(y, names=None):
    """(array of shape (n, k), target names) of any y."""
    if isinstance(y, pd.DataFrame):
        return y.to_numpy(dtype=float), [str(c) for c in y.columns]
    if isinstance(y, pd.Series):
        return y.to_numpy(dtype=float)[:, None], [str(y.name) if y.name is not None else "y"]
    array = np.asarray(y, dtype=float)
    if array.ndim == 1:
        array = array[:, None]
    if names is None:
        names = ["y"] if array.shape[1] == 1 else [f"y{j}" for j in range(array.shape[1])]
    return array, list(names)


def _r2(truth, pred):
    total = ((truth - truth.mean()) ** 2).sum()
    return float(1.0 - ((truth - pred) ** 2).sum() / total) if total > 0 else float("nan")


def metrics(y_true, y_pred, transforms=None, names=None) -> pd.DataFrame:
    """Accuracy of predictions, one row per target.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n,) or (n, k), or DataFrames
        Values in the target's units.
    transforms : list of TargetTransform, optional
        The targets' transforms, for ``r2_transformed`` (R² of e.g. the log
        of a log target); default: each chosen from ``y_true`` ("auto").
    names : list of str, optional

    Returns
    -------
    DataFrame
        Index: target.  Columns: ``unit``, ``n``, ``r2``, ``rmse``, ``mae``,
        ``max_error`` (the last three in the target's units),
        ``r2_transformed``, ``transform`` and ``sign_agreement``: for a
        signed target (one with negative true values), the fraction of rows
        with a non-zero true value whose prediction has the same sign (NaN
        for a target that is never negative).
    """
    truth, names = _table(y_true, names)
    pred, _ = _table(y_pred)
    if truth.shape != pred.shape:
        raise ValueError(f"y_true has shape {truth.shape} but y_pred has {pred.shape}")
    rows = {}
    for j, name in enumerate(names):
        t, p = truth[:, j], pred[:, j]
        transform = transforms[j] if transforms is not None else make_transform("auto", t, name)
        error = p - t
        signed = bool(np.any(t < 0))
        nonzero = t != 0
        rows[name] = {
            "unit": unit_of(name), "n": int(len(t)), "r2": _r2(t, p),
            "rmse": float(np.sqrt(np.mean(error ** 2))), "mae": float(np.mean(np.abs(error))),
            "max_error": float(np.max(np.abs(error))),
            "r2_transformed": _r2(transform.forward(t), transform.forward(p)),
            "transform": transform.kind,
            "sign_agreement": float(np.mean(np.sign(p[nonzero]) == np.sign(t[nonzero])))
            if signed and nonzero.any() else float("nan"),
        }
    frame = pd.DataFrame.from_dict(rows, orient="index")
    frame.index.name = "target"
    return frame


def _transforms_for(model, y):
    truth, names = _table(y)
    spec = model.get_params().get("transforms", "auto")
    kinds = [spec.get(n, "auto") for n in names] if isinstance(spec, dict) else [spec] * len(names)
    return [make_transform(kind, truth[:, j], names[j]) for j, kind in enumerate(kinds)]


def validate(model, X, y, cv=5, random_state=0) -> pd.DataFrame:
    """k-fold cross-validated metrics of an (unfitted) surrogate.

    Each fold fits a clone of ``model`` on the other folds; the metrics are
    computed over the pooled out-of-fold predictions (see :func:`metrics`),
    with each target's transform chosen from all of ``y``.
    """
    X = X.reset_index(drop=True) if isinstance(X, pd.DataFrame) else np.asarray(X)
    truth, names = _table(y)
    pred = np.empty_like(truth)
    folds = KFold(int(cv), shuffle=True, random_state=random_state)
    for train, test in folds.split(truth):
        fitted = clone(model).fit(_rows(X, train), _rows(y, train))
        pred[test] = fitted.predict(_rows(X, test)).reshape(len(test), -1)
    table = metrics(truth, pred, _transforms_for(model, y), names)
    table.attrs.update(cv=int(cv), n=len(truth))
    return table


def _rows(data, index):
    if isinstance(data, (pd.DataFrame, pd.Series)):
        return data.iloc[index]
    return np.asarray(data)[index]


def held_out(model, X_train, y_train, X_test, y_test) -> pd.DataFrame:
    """Fit ``model`` (in place) on the training rows and score it on the test rows.

    Returns
    -------
    DataFrame
        :func:`metrics` of the test predictions, with the model's own
        transforms; ``attrs`` hold ``n_train`` and ``n_test``.
    """
    model.fit(X_train, y_train)
    truth, names = _table(y_test)
    pred = np.asarray(model.predict(X_test)).reshape(len(truth), -1)
    table = metrics(truth, pred, model.transforms_, names)
    table.attrs.update(n_train=len(X_train), n_test=len(truth))
    return table


def split(n, test_fraction=0.2, seed=0):
    """Seeded random split of ``n`` rows: (train index, test index)."""
    if not 0.0 < test_fraction < 1.0:
        raise ValueError(f"test_fraction must be in (0, 1), got {test_fraction!r}")
    order = np.random.default_rng(seed).permutation(n)
    n_test = max(1, int(round(test_fraction * n)))
    return np.sort(order[n_test:]), np.sort(order[:n_test])


def learning_curve(model, X, y, sizes=(0.1, 0.25, 0.5, 0.75, 1.0), test_fraction=0.2,
                   seed=0, test=None) -> pd.DataFrame:
    """Held-out error against training-set size.

    One seeded split into training and test rows (or, with ``test``, every
    row of ``X`` a training row and ``test`` the test rows); for each size a
    clone of ``model`` is fitted on that many training rows (a prefix of a
    fixed shuffle, so the sets are nested) and scored on the same test rows.

    Parameters
    ----------
    sizes : sequence
        Floats in (0, 1]: shares of the training rows; integers >= 2:
        numbers of rows (at most the training rows).
    test : (X_test, y_test), optional
        Independent test rows, such as scenarios of another seed of the
        design.

    Returns
    -------
    DataFrame
        One row per (size, target): ``n_train``, ``target`` and the
        :func:`metrics` columns.
    """
    if test is None:
        train, test_rows = split(len(X), test_fraction, seed)
        X_test, y_test = _rows(X, test_rows), _rows(y, test_rows)
    else:
        train = np.arange(len(X))
        X_test, y_test = test
    train = np.random.default_rng(seed + 1).permutation(train)
    parts = []
    for size in sizes:
        counted = isinstance(size, (int, np.integer)) and size > 1
        n = int(size) if counted else max(3, int(round(float(size) * len(train))))
        if not 0 < n <= len(train) or (not counted and not 0.0 < float(size) <= 1.0):
            raise ValueError(f"size {size!r}: a share in (0, 1] or a number of rows in "
                             f"[2, {len(train)}]")
        table = held_out(clone(model), _rows(X, train[:n]), _rows(y, train[:n]), X_test, y_test)
        parts.append(table.reset_index().assign(n_train=n))
    frame = pd.concat(parts, ignore_index=True)
    return frame[["n_train"] + [c for c in frame.columns if c != "n_train"]]


def learning_curve_plot(curve: pd.DataFrame, path, goals=None, title=None) -> Path:
    """A learning curve (:func:`learning_curve`'s frame) as a PNG: R² against rows.

    One line per target of the R² on the transformed scale against the
    training rows (log axis); targets whose name starts with ``low_`` go to
    a second panel.  ``goals`` (target -> R²) are drawn as short ticks at
    the right edge.  Uses matplotlib's Agg backend.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    targets = list(dict.fromkeys(curve["target"]))
    panels = [[t for t in targets if not t.startswith("low_")],
              [t for t in targets if t.startswith("low_")]]
    panels = [panel for panel in panels if panel]
    figure, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 4.4),
                                squeeze=False, sharey=True)
    for ax, panel in zip(axes[0], panels):
        for target in panel:
            rows = curve[curve["target"] == target].sort_values("n_train")
            line, = ax.plot(rows["n_train"], rows["r2_transformed"], marker="o", ms=3,
                            label=f"{target} ({rows['transform'].iloc[0]})")
            if goals and target in goals:
                ax.plot([rows["n_train"].max() * 1.15], [goals[target]], marker="_", ms=14,
                        color=line.get_color())
        ax.set_xscale("log")
        ax.set_xlabel("training scenarios")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel("held-out R² (transformed scale)")
    if title:
        figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def parity_plot(y_true, y_pred, path, transforms=None, names=None, title=None) -> Path:
    """Predicted against true values, one panel per target, as a PNG.

    Log targets are drawn on log axes, asinh targets on symmetric-log axes
    (linear within the transform's scale).  Uses matplotlib's Agg backend.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    truth, names = _table(y_true, names)
    pred, _ = _table(y_pred)
    k = truth.shape[1]
    cols = min(k, 3)
    rows = int(np.ceil(k / cols))
    figure, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.0 * rows), squeeze=False)
    for j in range(rows * cols):
        ax = axes[j // cols][j % cols]
        if j >= k:
            ax.axis("off")
            continue
        t, p = truth[:, j], pred[:, j]
        transform = transforms[j] if transforms is not None else make_transform("auto", t)
        ax.scatter(t, p, s=6, alpha=0.6)
        low, high = min(t.min(), p.min()), max(t.max(), p.max())
        ax.plot([low, high], [low, high], color="k", lw=0.8)
        if transform.kind == "log" and p.min() > 0:
            ax.set_xscale("log")
            ax.set_yscale("log")
        elif transform.kind == "asinh":
            ax.set_xscale("symlog", linthresh=transform.scale)
            ax.set_yscale("symlog", linthresh=transform.scale)
        unit = unit_of(names[j])
        ax.set_xlabel(f"simulated [{unit}]")
        ax.set_ylabel(f"surrogate [{unit}]")
        ax.set_title(f"{names[j]}  R² {_r2(t, p):.3f}", fontsize=9)
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
