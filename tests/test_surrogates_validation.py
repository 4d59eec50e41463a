"""Metrics, k-fold and held-out validation, learning curves, parity plots."""

import numpy as np
import pandas as pd
import pytest

from surrogates import (PolynomialSurrogate, held_out, learning_curve, learning_curve_plot,
                        metrics, parity_plot, split, validate)
from surrogates.transforms import TargetTransform


def _data(n=240, seed=0, noise=0.0):
    rng = np.random.default_rng(seed)
    X = pd.DataFrame({"a_m": rng.uniform(0, 1, n), "b_m": rng.uniform(0, 1, n)})
    y = pd.DataFrame({"area_mm2": np.exp(6 * X["a_m"] + X["b_m"] ** 2 - 8),
                      "di_per_axle": X["a_m"] - X["b_m"] + noise * rng.standard_normal(n)})
    return X, y


def test_metrics_by_hand():
    truth = np.array([[1.0, -2.0], [2.0, 0.0], [4.0, 3.0], [8.0, 1.0]])
    pred = np.array([[1.0, -1.0], [2.0, 1.0], [4.0, 3.5], [7.0, -1.0]])
    table = metrics(truth, pred, [TargetTransform("log"), TargetTransform("identity")],
                    ["wear_area_mm2", "di_per_axle"])
    row = table.loc["wear_area_mm2"]
    assert row["rmse"] == pytest.approx(0.5) and row["mae"] == pytest.approx(0.25)
    assert row["max_error"] == 1.0 and row["unit"] == "mm2"
    assert row["r2"] == pytest.approx(1 - 1.0 / 28.75)
    assert row["r2_transformed"] == pytest.approx(
        1 - np.log(8 / 7) ** 2 / ((np.log([1, 2, 4, 8]) - np.log([1, 2, 4, 8]).mean()) ** 2).sum())
    assert np.isnan(row["sign_agreement"])                    # never negative
    # di: non-zero truths -2, 3, 1 -> signs agree for -2? no (-1: yes), 3 yes, 1 no
    assert table.loc["di_per_axle", "sign_agreement"] == pytest.approx(2 / 3)
    assert table.loc["di_per_axle", "unit"] == "1/axle"


def test_validate_and_held_out_agree_on_an_exact_fit():
    X, y = _data()
    model = PolynomialSurrogate(degree=2, log_inputs=None)
    table = validate(model, X, y, cv=4)
    assert table.attrs["cv"] == 4 and list(table.index) == ["area_mm2", "di_per_axle"]
    assert table.loc["di_per_axle", "r2"] > 0.9999          # exactly linear
    assert table.loc["area_mm2", "r2_transformed"] > 0.999   # exactly quadratic in log
    assert table.loc["di_per_axle", "sign_agreement"] > 0.99
    train, test = split(len(X), 0.25, seed=3)
    assert len(test) == 60 and not set(train) & set(test)
    fitted = PolynomialSurrogate(log_inputs=None)
    scores = held_out(fitted, X.iloc[train], y.iloc[train], X.iloc[test], y.iloc[test])
    assert scores.attrs == {"n_train": 180, "n_test": 60}
    assert hasattr(fitted, "coef_") and scores.loc["area_mm2", "transform"] == "log"


def test_learning_curve_errors_fall_with_more_data():
    X, y = _data(400, noise=0.05)
    curve = learning_curve(PolynomialSurrogate(degree=3, log_inputs=None), X, y["di_per_axle"],
                           sizes=(0.05, 1.0))
    assert list(curve["n_train"]) == [16, 320]
    assert curve["rmse"].iloc[1] < curve["rmse"].iloc[0]


def test_learning_curve_on_independent_test_rows_by_row_counts_and_its_figure(tmp_path):
    X, y = _data(300, noise=0.05)
    X_test, y_test = _data(120, noise=0.05, seed=9)
    curve = learning_curve(PolynomialSurrogate(degree=3, log_inputs=None), X, y,
                           sizes=(20, 300), test=(X_test, y_test))
    assert sorted(set(curve["n_train"])) == [20, 300]
    assert set(curve["n"]) == {120}                      # every test row, none of X
    by_size = curve.pivot(index="n_train", columns="target", values="r2_transformed")
    assert by_size.loc[300, "di_per_axle"] > by_size.loc[20, "di_per_axle"]
    assert by_size.loc[20, "area_mm2"] == pytest.approx(1.0)   # exact in the cubic
    path = learning_curve_plot(curve, tmp_path / "figure" / "curve.png",
                               goals={"di_per_axle": 0.97})
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match=r"size 301: a share in \(0, 1\] or a number of rows"):
        learning_curve(PolynomialSurrogate(), X, y, sizes=(301,), test=(X_test, y_test))
    with pytest.raises(ValueError, match="size 1.5"):
        learning_curve(PolynomialSurrogate(), X, y, sizes=(1.5,))


def test_parity_plot_writes_a_png(tmp_path):
    X, y = _data(100)
    model = PolynomialSurrogate().fit(X, y)
    path = parity_plot(y, model.predict(X), tmp_path / "parity.png", model.transforms_)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
