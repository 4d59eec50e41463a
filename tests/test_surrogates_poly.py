"""PolynomialSurrogate, target transforms and the training domain."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from surrogates import PolynomialSurrogate, TargetTransform, choose_transform, make_transform
import surrogates._predictor
from surrogates.predictors import features, monomials


def _quadratic_frame(n=300, seed=0):
    rng = np.random.default_rng(seed)
    X = pd.DataFrame({
        "radius_m": rng.uniform(200.0, 1000.0, n),
        "speed_kmh": rng.uniform(30.0, 160.0, n),
        "friction": rng.uniform(0.1, 0.6, n),
        "vehicle": rng.choice(["passenger", "commuter", "freight", "heavy_haul"], n),
    })
    offset = X["vehicle"].map({"passenger": 0.0, "commuter": 1.0, "freight": 3.0,
                               "heavy_haul": -2.0}).to_numpy()
    r, v, f = X["radius_m"] / 1000.0, X["speed_kmh"] / 100.0, X["friction"]
    y = pd.DataFrame({
        "force_N": 2.0 + 3.0 * r - 1.5 * v + 4.0 * r * v + 2.0 * f * f - 3.0 * r * f
        + offset + 0.5 * offset * v,
        "other_mm": 1.0 - r * r + v * f,
    })
    return X, y


def test_recovers_an_exact_quadratic_with_interactions_and_categories():
    X, y = _quadratic_frame()
    model = PolynomialSurrogate(log_inputs=None, transforms="identity").fit(X, y)
    Xt, yt = _quadratic_frame(200, seed=1)
    pred = model.predict(Xt)
    for j, name in enumerate(y.columns):
        ss = ((yt[name] - pred[:, j]) ** 2).sum() / ((yt[name] - yt[name].mean()) ** 2).sum()
        assert 1.0 - ss > 0.999
    assert model.cv_r2_.min() > 0.999
    assert model.categories_["vehicle"] == ["commuter", "freight", "heavy_haul", "passenger"]


def test_without_interactions_misses_the_cross_terms():
    X, y = _quadratic_frame()
    model = PolynomialSurrogate(interactions=False, log_inputs=None,
                                transforms="identity").fit(X, y["other_mm"])
    assert model.cv_r2_[0] < 0.99
    full = PolynomialSurrogate(log_inputs=None, transforms="identity").fit(X, y["other_mm"])
    assert full.cv_r2_[0] > 0.999


def test_monomials_skip_one_hot_powers_and_same_category_products():
    parent, factor, degrees = monomials(2, [3], 2, True)
    # numeric a, b and one-hot c0, c1, c2: degree 1: 5; degree 2: a*(a b c0 c1 c2),
    # b*(b c0 c1 c2): 9; no c*c products
    assert (degrees == 1).sum() == 5
    assert (degrees == 2).sum() == 9
    _, _, deg3 = monomials(2, [], 3, True)
    assert (deg3 == 3).sum() == 4          # a3, a2b, ab2, b3
    _, _, pure = monomials(2, [], 3, False)
    assert len(pure) == 6                  # a, b, a2, b2, a3, b3


def test_features_are_the_products_of_each_terms_factors():
    parent, factor, degrees = monomials(3, [2, 3], 3, True)
    Z = np.random.default_rng(5).normal(size=(40, 8))
    F = features(Z, parent, factor)
    for k in range(len(parent)):
        columns, term = [], k
        while True:   # walk term k back to the constant through its parents
            columns.append(factor[term])
            if parent[term] == 0:
                break
            term = parent[term] - 1
        assert len(columns) == degrees[k]
        np.testing.assert_allclose(F[:, k], np.prod(Z[:, columns], axis=1), rtol=1e-14)


def test_a_batch_in_blocks_answers_as_in_one_piece(monkeypatch):
    X, y = _quadratic_frame()
    model = PolynomialSurrogate(log_inputs=None).fit(X, y)
    queries, _ = _quadratic_frame(100, seed=4)
    mean, std = model.predict(queries, return_std=True)
    monkeypatch.setattr(surrogates._predictor, "PREDICT_BLOCK", 7)
    blocked_mean, blocked_std = model.predict(queries, return_std=True)
    np.testing.assert_array_equal(blocked_mean, mean)
    np.testing.assert_array_equal(blocked_std, std)
    np.testing.assert_array_equal(model.predict(queries), mean)


def test_cubic_degree_recovers_a_cubic():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (400, 2))
    y = X[:, 0] ** 3 - 2 * X[:, 0] * X[:, 1] ** 2 + 0.5
    model = PolynomialSurrogate(degree=3, log_inputs=None, transforms="identity").fit(X, y)
    assert model.cv_r2_[0] > 0.9999
    assert model.predict(X[:5]).shape == (5,)


@pytest.mark.parametrize("kind", ["log", "asinh", "identity"])
def test_transforms_round_trip(kind):
    y = np.array([1e-8, 3e-6, 1e-3, 0.5, 20.0, 7e3])
    transform = make_transform(kind, y)
    np.testing.assert_allclose(transform.inverse(transform.forward(y)), y, rtol=1e-12)
    assert TargetTransform.from_dict(transform.to_dict()) == transform


def test_auto_transform_follows_the_data():
    rng = np.random.default_rng(0)
    decades = 10 ** rng.uniform(-8, -2, 500)               # positive over six decades
    assert choose_transform(decades) == "log"
    mostly_zero = np.where(rng.random(500) < 0.4, 0.0, decades * 1e6)
    assert choose_transform(mostly_zero) == "asinh"
    assert make_transform("auto", mostly_zero).lower == 0.0
    signed = rng.normal(0.0, 1.0, 500)
    assert choose_transform(signed) == "identity"
    with pytest.raises(ValueError, match="log transform for wear_area_mm2 needs positive"):
        make_transform("log", np.array([1.0, 0.0]), "wear_area_mm2")


def test_log_targets_never_predict_negative_and_std_scales_with_the_value():
    rng = np.random.default_rng(1)
    X = rng.uniform(0, 1, (300, 3))
    y = np.exp(12 * X[:, 0] - 14) * (1 + 0.1 * rng.standard_normal(300) ** 2)
    model = PolynomialSurrogate(log_inputs=None).fit(X, y)
    assert model.transforms_[0].kind == "log"
    far = rng.uniform(-3, 4, (500, 3))
    mean, std = model.predict(far, return_std=True)
    assert np.all(mean > 0)
    assert np.all(std >= 0)
    np.testing.assert_allclose(std / mean, std[0] / mean[0])   # homoscedastic in log


def test_auto_log_inputs_pick_the_log_sampled_ones():
    rng = np.random.default_rng(2)
    X = pd.DataFrame({"radius_m": np.exp(rng.uniform(np.log(150), np.log(5000), 400)),
                      "cant_mm": rng.uniform(0.01, 160, 400)})
    model = PolynomialSurrogate().fit(X, 1.0 / X["radius_m"] + X["cant_mm"])
    assert model.log_inputs_ == ["radius_m"]
    with pytest.raises(ValueError, match="radius_m must be > 0"):
        model.predict(pd.DataFrame({"radius_m": [-1.0], "cant_mm": [10.0]}))


def test_units_come_from_the_column_names():
    X, y = _quadratic_frame(60)
    model = PolynomialSurrogate().fit(X, y)
    assert model.units_["radius_m"] == "m"
    assert model.units_["speed_kmh"] == "km/h"
    assert model.units_["friction"] == "-"
    assert model.units_["force_N"] == "N"


def _l_shaped(n=600, seed=0):
    """Points filling an L: the square [0, 1]^2 without its corner [0.5, 1]^2."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 1, (3 * n, 2))
    points = points[~((points[:, 0] > 0.5) & (points[:, 1] > 0.5))][:n]
    X = pd.DataFrame(points, columns=["a_m", "b_m"])
    return X, np.sin(3 * X["a_m"]) + X["b_m"] ** 2


def test_domain_flags_rows_outside_the_box_and_in_the_empty_corner():
    X, y = _l_shaped()
    model = PolynomialSurrogate(log_inputs=None).fit(X, y)
    queries = pd.DataFrame({"a_m": [0.25, 0.75, 0.25, 1.5, 0.9],
                            "b_m": [0.25, 0.25, 0.75, 0.2, 0.9]})
    frame = model.predict_frame(queries)
    assert frame["in_domain"].tolist() == [True, True, True, False, False]
    assert "a_m 1.5 m outside" in frame["domain_note"].iloc[3]
    assert "far from the training data" in frame["domain_note"].iloc[4]
    assert list(frame.columns) == ["y", "y_std", "in_domain", "domain_note"]
    assert (frame["y_std"] > 0).all()
    # the training points themselves are (at the 99th percentile) near the data
    assert model.predict_frame(X)["in_domain"].mean() >= 0.98


def test_strict_mode_raises_one_line_naming_the_column():
    X, y = _l_shaped()
    model = PolynomialSurrogate(log_inputs=None).fit(X, y)
    with pytest.raises(ValueError) as error:
        model.predict_frame(pd.DataFrame({"a_m": [0.2, 0.3], "b_m": [0.2, 2.0]}), strict=True)
    message = str(error.value)
    assert "\n" not in message and "row 1: b_m 2 m outside" in message
    with pytest.raises(ValueError, match="far from the training data"):
        model.predict_frame(pd.DataFrame({"a_m": [0.9], "b_m": [0.9]}), strict=True)
    model.predict_frame(pd.DataFrame({"a_m": [0.2], "b_m": [0.2]}), strict=True)


def test_unseen_category_is_flagged_or_rejected():
    X, y = _quadratic_frame(200)
    model = PolynomialSurrogate().fit(X, y)
    query = X.iloc[:2].copy()
    query["vehicle"] = ["tram", "freight"]
    frame = model.predict_frame(query)
    assert frame["in_domain"].tolist() == [False, True]
    assert "vehicle 'tram' not among the trained values" in frame["domain_note"].iloc[0]
    assert np.isnan(frame["force_N"].iloc[0]) and np.isfinite(frame["force_N"].iloc[1])
    with pytest.raises(ValueError, match="vehicle value 'tram' was not seen"):
        model.predict(query)
    with pytest.raises(ValueError, match="missing input column.*vehicle"):
        model.predict(X.drop(columns="vehicle"))


def test_predict_frame_ignores_extra_columns_and_keeps_the_index():
    X, y = _quadratic_frame(100)
    model = PolynomialSurrogate().fit(X, y)
    query = X.iloc[10:13].assign(scenario_id=[7, 8, 9])[["scenario_id"] + list(X.columns[::-1])]
    frame = model.predict_frame(query)
    assert list(frame.index) == [10, 11, 12]
    np.testing.assert_array_equal(frame[["force_N", "other_mm"]].to_numpy(),
                                  model.predict(X.iloc[10:13]))


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.integers(2, 40),
              elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)))
def test_auto_transform_round_trips_any_finite_target(y):
    transform = make_transform("auto", y)
    back = transform.inverse(transform.forward(y))
    np.testing.assert_allclose(back, y, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(y).max()))
    if transform.kind == "log":
        assert np.all(y > 0)


def test_small_and_large_batches_read_categories_alike():
    X, y = _quadratic_frame()
    model = PolynomialSurrogate(log_inputs=None, transforms="identity").fit(X, y)
    big, _ = _quadratic_frame(500, seed=2)   # above surrogates.domain.FEW_ROWS
    as_objects = big.astype({"vehicle": object})
    whole = model.predict_frame(big)
    pd.testing.assert_frame_equal(model.predict_frame(as_objects), whole)
    pd.testing.assert_frame_equal(model.predict_frame(big.head(5)), whole.head(5))
    for rows in (5, 500):
        holed = as_objects.head(rows).copy()
        holed.loc[2, "vehicle"] = None
        with pytest.raises(ValueError, match="input column vehicle holds missing values"):
            model.predict(holed)


@pytest.mark.parametrize("rows", [1, 500])
def test_a_few_rows_and_many_answer_alike_and_name_a_non_numeric_column(rows):
    """Up to surrogates.domain.FEW_ROWS rows a DataFrame is read in one conversion, beyond
    it a column at a time: the same answers, the same one-line error."""
    X, y = _quadratic_frame()
    model = PolynomialSurrogate().fit(X, y)
    query, _ = _quadratic_frame(rows, seed=3)
    reordered = query.assign(note="extra")[["note"] + list(query.columns[::-1])]
    np.testing.assert_array_equal(model.predict(reordered), model.predict(query))
    one_by_one = np.vstack([model.predict(query.iloc[[i]]) for i in range(min(rows, 5))])
    np.testing.assert_allclose(one_by_one, model.predict(query)[:len(one_by_one)], rtol=1e-12)
    texts = query.astype({"speed_kmh": object})
    texts.loc[0, "speed_kmh"] = "fast"
    with pytest.raises(ValueError, match="^input column speed_kmh must be numeric$"):
        model.predict(texts)
