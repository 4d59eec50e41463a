"""Calibrated prediction intervals: surrogates.intervals and ``magicwear calibrate``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import surrogates
from planner.cli import main
from surrogates.intervals import calibrate_intervals, interval_coverage, interval_z

ROOT = Path(__file__).resolve().parents[1]
TRAINED_ON = ROOT / "datasets" / "reference_lhs_1000.parquet"
OTHER_SEED = ROOT / "datasets" / "reference_lhs_2000.parquet"


def _noisy(n, seed):
    """y = 2 x + 1 with unit normal noise: a surface a polynomial fits to its noise."""
    rng = np.random.default_rng(seed)
    X = pd.DataFrame({"x_m": rng.uniform(0.0, 10.0, n)})
    return X, pd.DataFrame({"y_m": 2.0 * X["x_m"] + 1.0 + rng.normal(0.0, 1.0, n)})


def test_normal_quantile_of_the_interval():
    assert interval_z(0.9) == pytest.approx(1.6448536, abs=1e-6)
    assert interval_z(0.5) == pytest.approx(0.6744898, abs=1e-6)
    with pytest.raises(ValueError, match=r"^interval level must lie in \(0, 1\), got 1.5$"):
        interval_z(1.5)


def test_calibration_brings_an_overconfident_interval_to_its_level():
    model = surrogates.PolynomialSurrogate(degree=1, transforms="identity").fit(*_noisy(400, 0))
    X, Y = _noisy(4000, 1)
    honest = interval_coverage(model, X, Y)["y_m"]
    assert honest == pytest.approx(0.9, abs=0.03)  # the residual std of a right model
    model.interval_scale_ = np.array([0.3])          # a spread three times too narrow
    report = calibrate_intervals(model, X, Y, seed=0, source="synthetic")
    entry = report["targets"]["y_m"]
    assert entry["coverage_before"] < 0.5
    assert entry["coverage_after"] == pytest.approx(0.9, abs=0.02)
    assert entry["scale"] == pytest.approx(1.0 / 0.3, rel=0.1)
    assert report["rows_calibration"] == 2000 and report["rows_check"] == 2000
    assert model.interval_calibration_ is report
    # The spread the model answers with is the scaled one.
    _, std = model.predict(X.head(5), return_std=True)
    model.interval_scale_ = np.array([1.0])
    _, plain = model.predict(X.head(5), return_std=True)
    np.testing.assert_allclose(std, plain * 0.3 * entry["scale"])


def test_calibration_survives_save_and_load_and_a_refit_resets_it(tmp_path):
    model = surrogates.PolynomialSurrogate(degree=1, transforms="identity").fit(*_noisy(400, 0))
    calibrate_intervals(model, *_noisy(400, 2))
    surrogates.save(model, tmp_path / "m")
    card = json.loads((tmp_path / "m" / "model.json").read_text())
    assert card["outputs"][0]["interval_scale"] == pytest.approx(float(model.interval_scale_[0]))
    assert card["interval_calibration"]["targets"]["y_m"]["scale"] == pytest.approx(
        float(model.interval_scale_[0]))
    for estimator in (False, True):
        loaded = surrogates.load(tmp_path / "m", estimator=estimator)
        np.testing.assert_array_equal(loaded.interval_scale_, model.interval_scale_)
        X = _noisy(5, 3)[0]
        np.testing.assert_allclose(loaded.predict(X, return_std=True)[1],
                                   model.predict(X, return_std=True)[1])
    assert model.fit(*_noisy(400, 4)).interval_scale_.tolist() == [1.0]
    assert model.interval_calibration_ is None
    card["outputs"][0]["interval_scale"] = -1.0
    (tmp_path / "m" / "model.json").write_text(json.dumps(card))
    with pytest.raises(ValueError, match="interval_scale values must be positive"):
        surrogates.load(tmp_path / "m")


def test_a_card_without_factors_loads_uncalibrated():
    model = surrogates.load(ROOT / "planner" / "data" / "default_model", estimator=False)
    assert model.interval_scale_.tolist() == [1.0] * len(model.target_names_)
    assert model.interval_calibration_ is None


def test_calibrate_command(tmp_path, capsys):
    model = tmp_path / "poly"
    assert main(["train", "--data", str(TRAINED_ON), "--targets", "tgamma_N", "fi_surf",
                 "--kind", "poly", "--out", str(model)]) == 0
    capsys.readouterr()
    assert main(["calibrate", "--model", str(model), "--data", str(TRAINED_ON),
                 "--out", str(tmp_path / "same")]) == 2
    assert "the model was trained on this design" in capsys.readouterr().err
    assert main(["calibrate", "--model", str(model), "--data", str(OTHER_SEED),
                 "--out", str(tmp_path / "calibrated")]) == 0
    out = capsys.readouterr().out
    assert "tgamma_N" in out and "wrote" in out
    card = json.loads((tmp_path / "calibrated" / "model.json").read_text())
    report = card["interval_calibration"]
    assert report["source"] == str(OTHER_SEED) and report["level"] == 0.9
    for name in ("tgamma_N", "fi_surf"):
        assert report["targets"][name]["coverage_after"] == pytest.approx(0.9, abs=0.05)
    original = json.loads((model / "model.json").read_text())
    assert card["training"] == original["training"] and card["metrics"] == original["metrics"]


def test_calibrate_refuses_every_design_the_model_was_trained_on(tmp_path, capsys):
    model = tmp_path / "poly"
    assert main(["train", "--data", str(TRAINED_ON), str(OTHER_SEED), "--targets", "tgamma_N",
                 "--kind", "poly", "--out", str(model)]) == 0
    capsys.readouterr()
    for data in (TRAINED_ON, OTHER_SEED):
        assert main(["calibrate", "--model", str(model), "--data", str(data),
                     "--out", str(tmp_path / "calibrated")]) == 2
        assert "the model was trained on this design" in capsys.readouterr().err

