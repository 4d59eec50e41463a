"""Retraining: parameter recovery from simulator measurements, promotion rules, crash safety,
the lock."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import surrogates
from highfi import simulate_batch
from highfi.damage import DamageParameters
from highfi.inputs import INPUT_COLUMNS
from planner.cli import main
from planner.measurements import ingest, load_measurements
from planner.models import CalibratedModel, load_model
from planner.network import load_network
from planner.retrain.calibration import (Calibration, Observations, base_arrays, curve_rates,
                                         predicted)
from planner.retrain import fit as fit_module
from planner.retrain.fit import fit_calibration
from planner.retrain.job import RetrainOptions, run_retrain, split_curves
from planner.retrain.synthetic import synthetic_measurements
from planner.risk import curve_risk, vehicle_queries
from planner.store import ModelStore, StoreLock

ROOT = Path(__file__).resolve().parents[1]
NETWORK = ROOT / "datasets" / "example_network.csv"
#: Greased sharp curves whose high rails crack, and curves that only wear.
CURVES = ("ore_line-028", "port_freight-012", "metro_ring-002", "south_main-021",
          "metro_ring-021", "ore_line-010")
INPUTS = ["axle_load_kN", "radius_m", "speed_kmh", "kx_MN_per_m", "ky_MN_per_m", "cant_mm",
          "friction", "hardness_HB", "rail_wear_mm", "lubrication"]
TARGETS = [p + n for p in ("", "low_") for n in ("natural_wear_mm_per_MGT", "wear_area_mm2",
                                                 "crack_growth_mm_per_MGT", "di_per_axle",
                                                 "tgamma_N", "fi_surf")]
DEFAULT = DamageParameters()
TRUE = Calibration().with_values({"wear_scale": 1.3,
                                  "fatigue_alpha_ei": 0.7 * DEFAULT.fatigue_alpha_ei,
                                  "wlrm_peak_damage": 1.2 * DEFAULT.wlrm_peak_damage}).parameters


@pytest.fixture(scope="module")
def network():
    return load_network(NETWORK)[0]


@pytest.fixture(scope="module")
def local_surrogate(network, tmp_path_factory):
    """A polynomial surrogate of the simulator (default parameters) near the measured curves."""
    queries = vehicle_queries(network[network.curve_id.isin(CURVES)].reset_index(drop=True))
    rng = np.random.default_rng(0)
    frames = [queries]
    for _ in range(3):
        near = queries.copy()
        near["radius_m"] *= np.exp(rng.normal(0.0, 0.05, len(near)))
        near["speed_kmh"] *= np.exp(rng.normal(0.0, 0.03, len(near)))
        frames.append(near)
    X = pd.concat(frames, ignore_index=True)
    results = simulate_batch(X[[c for c in INPUT_COLUMNS if c in X]])
    # Fitted to the simulations that converged (an offset state or a measured wheel's
    # equilibrium in a sharp curve may not).
    assert results.converged.mean() > 0.9
    results = results[results.converged]
    model = surrogates.PolynomialSurrogate(degree=2).fit(results[INPUTS], results[TARGETS])
    return surrogates.save(model, tmp_path_factory.mktemp("local") / "model")


@pytest.fixture(scope="module")
def true_measurements(network, tmp_path_factory):
    path = tmp_path_factory.mktemp("meas") / "true.csv"
    synthetic_measurements(network, CURVES, TRUE).to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def default_measurements(network, tmp_path_factory):
    path = tmp_path_factory.mktemp("meas") / "default.csv"
    synthetic_measurements(network, CURVES, DEFAULT).to_csv(path, index=False)
    return path


def options(tmp_path, model, **extra):
    return RetrainOptions(network=NETWORK, db=tmp_path / "m.sqlite", store=tmp_path / "store",
                          model=model, **extra)


def test_split_is_deterministic_and_by_curve():
    train, held = split_curves(list(reversed(CURVES)), 0.3)
    assert (train, held) == split_curves(CURVES, 0.3)
    assert len(held) == 2 and not set(train) & set(held) and set(train) | set(held) == set(CURVES)
    with pytest.raises(ValueError, match="at least two curves"):
        split_curves(["a"], 0.3)


def test_retrain_recovers_the_true_parameters_and_promotes(tmp_path, local_surrogate,
                                                           true_measurements, network):
    ingest(true_measurements, tmp_path / "m.sqlite")
    outcome = run_retrain(options(tmp_path, local_surrogate), echo=lambda line: None)
    assert outcome.promoted and outcome.current == "v2"
    values = outcome.record["changes"]
    assert values["wear_scale"]["to"] == pytest.approx(1.3, rel=0.10)
    assert values["fatigue_alpha_ei"]["ratio"] == pytest.approx(0.7, rel=0.10)
    assert values["wlrm_peak_damage"]["ratio"] == pytest.approx(1.2, rel=0.10)
    error = outcome.record["held_out_error"]
    assert error["candidate"] < 0.5 * error["current"]
    store = ModelStore(tmp_path / "store")
    assert store.current() == "v2" and store.versions() == [1, 2]
    assert [r["event"] for r in store.history()] == ["adopted", "promoted"]
    # The planner answers with the calibration: wear scaled by the fitted factor.
    model = load_model(tmp_path / "store" / "default")
    assert isinstance(model, CalibratedModel)
    rows = network[network.curve_id.isin(CURVES)]
    calibrated = curve_risk(rows, model).set_index(["curve_id", "rail"])
    plain = curve_risk(rows, surrogates.load(local_surrogate)).set_index(["curve_id", "rail"])
    ratio = calibrated.natural_wear_mm_per_MGT / plain.natural_wear_mm_per_MGT
    assert np.allclose(ratio, values["wear_scale"]["to"])
    # Old version kept and loadable without calibration changes.
    assert load_model(store.version_path("v1")).calibration == Calibration()


def test_no_promotion_when_the_candidate_does_not_improve(tmp_path, local_surrogate,
                                                          default_measurements, capsys):
    ingest(default_measurements, tmp_path / "m.sqlite")
    code = main(["retrain", "--network", str(NETWORK), "--db", str(tmp_path / "m.sqlite"),
                 "--store", str(tmp_path / "store"), "--model", str(local_surrogate)])
    out = capsys.readouterr().out
    assert code == 0 and "kept v1" in out and "held-out RMS log error" in out
    store = ModelStore(tmp_path / "store")
    assert store.current() == "v1" and store.versions() == [1]
    assert store.history()[-1]["event"] == "kept"


def _command(tmp_path, model):
    return [sys.executable, "-m", "planner.cli", "retrain", "--network", str(NETWORK),
            "--db", str(tmp_path / "m.sqlite"), "--store", str(tmp_path / "store"),
            "--model", str(model)]


def test_a_killed_retrain_leaves_database_and_current_model_intact(tmp_path, local_surrogate,
                                                                   true_measurements):
    # A retrain that promotes a calibrated version (only a promotion writes).
    ingest(true_measurements, tmp_path / "m.sqlite")
    before = load_measurements(tmp_path / "m.sqlite")
    env = {**os.environ, "MAGICWEAR_RETRAIN_PAUSE_AT": "writing",
           "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    process = subprocess.Popen(_command(tmp_path, local_surrogate), env=env, cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in process.stdout:
            if "paused at writing" in line:
                break
        else:
            pytest.fail("retrain ended before its pause point")
        store = ModelStore(tmp_path / "store")
        assert list(store.folder.glob(".tmp-v2-*"))       # the new version was being written
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
        process.stdout.close()
    assert store.current() == "v1" and store.versions() == [1]
    assert isinstance(load_model(store.folder), CalibratedModel)
    pd.testing.assert_frame_equal(load_measurements(tmp_path / "m.sqlite"), before)
    # The lock died with the process; the next run cleans up and promotes.
    outcome = run_retrain(options(tmp_path, local_surrogate), echo=lambda line: None)
    assert outcome.promoted and outcome.current == "v2"
    assert not list(store.folder.glob(".tmp-*"))
    assert any("interrupted run" in line for line in outcome.lines)


def test_a_second_retrain_is_refused_while_one_holds_the_lock(tmp_path, local_surrogate,
                                                              default_measurements, capsys):
    ingest(default_measurements, tmp_path / "m.sqlite")
    with StoreLock(tmp_path / "store"):
        code = main(["retrain", "--network", str(NETWORK), "--db", str(tmp_path / "m.sqlite"),
                     "--store", str(tmp_path / "store"), "--model", str(local_surrogate)])
    err = capsys.readouterr().err.strip()
    assert code == 3 and len(err.splitlines()) == 1
    assert err.startswith("another retrain holds the lock") and f"pid {os.getpid()}" in err
    assert not (tmp_path / "store" / "default").exists()


def test_retrain_without_measurements_fails_in_one_line(tmp_path, capsys):
    code = main(["retrain", "--network", str(NETWORK), "--db", str(tmp_path / "none.sqlite"),
                 "--store", str(tmp_path / "store")])
    err = capsys.readouterr().err
    assert code == 2 and "no measurement database" in err and len(err.strip().splitlines()) == 1


def test_fit_recovers_exact_factors_from_the_best_grid_point(monkeypatch):
    """Wear x1.3, crack growth's alpha x0.7 and the WLRM peak x1.2, recovered exactly
    by the one search from the starting grid's best point.

    The calibrated rates are the surrogate's times the factors, so the fit
    is exact.  The grid's best point has a wear scale of ``log 1`` up to
    rounding (about 4e-16 after ``linspace``): the search from it must move
    the scale (``least_squares``' relative finite-difference step left it
    there, and only a search from another start found the truth).
    """
    monkeypatch.setattr(fit_module, "_LEAST_SQUARES_STARTS", 1)
    default = DamageParameters()
    base = {"row": np.array([0, 1, 2]), "n": 3, "share": np.ones(3),
            "axle_t": np.full(3, 20.0), "hardness_HB": np.full(3, 260.0),
            "wear": np.array([0.02, 0.03, 0.01]), "area": np.array([1e-4, 2e-4, 5e-5]),
            "crack": np.array([0.06, 0.08, 0.03]), "di": np.array([2e-6, 1.5e-6, 3e-6]),
            "tgamma": np.array([60.0, 70.0, 50.0])}
    truth = Calibration().with_values({"wear_scale": 1.3,
                                       "fatigue_alpha_ei": 0.7 * default.fatigue_alpha_ei,
                                       "wlrm_peak_damage": 1.2 * default.wlrm_peak_damage})
    pairs = pd.DataFrame({"curve_id": ["a", "b", "c"], "rail": ["high"] * 3})
    wear = pd.DataFrame({"pair": [0, 1, 2], "kind": ["depth"] * 3, "rate": 0.0, "n": 5})
    crack = pd.DataFrame({"pair": [0, 0, 1, 1, 2, 2], "dM": [15.0, 30.0] * 3, "depth_mm": 0.0})
    obs = Observations(pairs, pd.DataFrame(), wear, crack, [])
    obs.wear["rate"], obs.crack["depth_mm"] = predicted(curve_rates(base, truth), obs)
    assert obs.crack["depth_mm"].min() > 0.0
    names = ("wear_scale", "fatigue_alpha_ei", "wlrm_peak_damage")
    result = fit_calibration(base, obs, Calibration(), names)
    assert result.train_error == pytest.approx(0.0, abs=1e-6)
    for name in names:
        assert result.values[name] == pytest.approx(truth.value(name), rel=1e-5), name


def test_calibration_round_trip_and_identity():
    calibration = Calibration().with_values({"wear_scale": 1.5, "wlrm_threshold_N": 20.0})
    assert Calibration.from_json(calibration.to_json()) == calibration
    assert calibration.wear_scale == pytest.approx(1.5)
    answers = pd.DataFrame({"natural_wear_mm_per_MGT": [2.0], "tgamma_N": [40.0],
                            "di_per_axle": [5e-6], "crack_growth_mm_per_MGT": [0.01]})
    out = Calibration().adjust(pd.DataFrame({"hardness_HB": [260.0]}), answers)
    pd.testing.assert_frame_equal(out, answers)
    with pytest.raises(ValueError, match="cannot calibrate"):
        Calibration().with_values({"jendel_k9": 1.0})


# ---------------------------------------------------------------------- --refit
#: Few curves for the refit tests (one held out), each rail's crack growth with the true
#: parameters clear of its natural wear ((G - W) / (G + W) of 0.24-0.44): near the balance
#: the crack depths measured are small differences, and their log residuals swing with a
#: few per cent of a rate (metro_ring-002's high rail, at 0.06, kept v1 after the refit).
REFIT_CURVES = ("ore_line-028", "port_freight-012", "metro_ring-021", "south_main-021")


def _saved_polynomial(frame, folder):
    """A degree-2 polynomial fitted on ``frame``, its card naming ``frame`` (Parquet) as data."""
    frame.to_parquet(folder / "training.parquet", index=False)
    model = surrogates.PolynomialSurrogate(degree=2).fit(frame[INPUTS], frame[TARGETS])
    return surrogates.save(model, folder / "model",
                           provenance={"path": str(folder / "training.parquet")})


@pytest.fixture(scope="module")
def wide_surrogate(network, tmp_path_factory):
    """A polynomial trained near the refit curves, never at them (radius +-30 %, speed +-15 %)."""
    queries = vehicle_queries(network[network.curve_id.isin(REFIT_CURVES)].reset_index(drop=True))
    rng = np.random.default_rng(0)
    frames = []
    for _ in range(2):
        near = queries.copy()
        near["radius_m"] *= np.exp(rng.uniform(-0.3, 0.3, len(near)))
        near["speed_kmh"] *= np.exp(rng.uniform(-0.15, 0.15, len(near)))
        frames.append(near)
    X = pd.concat(frames, ignore_index=True)
    results = simulate_batch(X[[c for c in INPUT_COLUMNS if c in X]])
    assert results.converged.all()
    return _saved_polynomial(results, tmp_path_factory.mktemp("wide"))


@pytest.fixture(scope="module")
def global_surrogate(tmp_path_factory):
    """A polynomial of 300 rows of the reference design: too coarse near any one curve."""
    frame = surrogates.read_dataset(ROOT / "datasets" / "reference_lhs_1000.parquet").frame
    return _saved_polynomial(frame[frame.converged].iloc[:300], tmp_path_factory.mktemp("global"))


@pytest.fixture(scope="module")
def refit_measurements(network, tmp_path_factory):
    path = tmp_path_factory.mktemp("meas") / "refit.csv"
    synthetic_measurements(network, REFIT_CURVES, TRUE).to_csv(path, index=False)
    return path


def _rate_errors(model, pairs, params):
    """Per rate (W, A, G, D): RMS of model - simulator (with ``params``) over mean |simulator|."""
    queries = vehicle_queries(pairs)
    truth = simulate_batch(queries[[c for c in INPUT_COLUMNS if c in queries]], params)
    sim = curve_rates(base_arrays(queries, pairs, truth), Calibration())
    got = curve_rates(base_arrays(queries, pairs, model.predict_frame(queries)), Calibration())
    return {k: np.sqrt(np.mean((got[k] - sim[k]) ** 2)) / np.mean(np.abs(sim[k])) for k in sim}


def test_refit_simulates_near_the_curves_and_promotes_a_closer_surrogate(
        tmp_path, wide_surrogate, refit_measurements, network, capsys):
    ingest(refit_measurements, tmp_path / "m.sqlite")
    code = main(["retrain", "--network", str(NETWORK), "--db", str(tmp_path / "m.sqlite"),
                 "--store", str(tmp_path / "store"), "--model", str(wide_surrogate),
                 "--refit", "--refit-scenarios", "3", "--workers", "1"])
    out = capsys.readouterr().out
    assert code == 0 and "promoted v2" in out and "refit: simulated 64 scenarios" in out
    store = ModelStore(tmp_path / "store")
    record = store.history()[-1]
    assert record["event"] == "promoted" and store.current() == "v2"
    error = record["held_out_error"]
    assert error["candidate"] < error["current"] - 0.01
    assert error["candidate"] < record["refit"]["calibration_only"]["held_out_error"]
    assert record["refit"]["refitted_surrogate_kept"] is True
    # 16 distinct vehicle queries, each with 3 perturbations; all converge.
    assert record["refit"]["scenarios"] == 64 and record["refit"]["rows_added"] == 64
    assert record["refit"]["dataset_rows"] == 32
    # The version is a plain folder: JSON, .npz and Parquet only; its card records the refit.
    version = store.version_path("v2")
    assert {p.suffix for p in version.rglob("*") if p.is_file()} == {".json", ".npz", ".parquet"}
    assert len(pd.read_parquet(version / "refit_rows.parquet")) == 64
    card = surrogates.load(version / "surrogate").card_
    provenance = card["training"]["provenance"]
    assert card["training"]["rows"] == 32 + 64
    kinds = [(i["name"], i["kind"]) for i in surrogates.load(wide_surrogate).card_["inputs"]]
    assert [(i["name"], i["kind"]) for i in card["inputs"]] == kinds
    assert provenance["magicwear.refit"]["rows_added"] == 64
    assert provenance["path"] == str(Path(wide_surrogate).parent / "training.parquet")
    # Near the measured curves the refitted model follows the simulator (with the
    # calibrated parameters) more closely than the old surrogate under the same calibration.
    calibration = load_model(version).calibration
    pairs = network[network.curve_id.isin(REFIT_CURVES)].reset_index(drop=True)
    before = _rate_errors(CalibratedModel(surrogates.load(wide_surrogate), calibration), pairs,
                          calibration.parameters)
    after = _rate_errors(load_model(version), pairs, calibration.parameters)
    assert all(after[k] < before[k] for k in before), (before, after)
    assert calibration.value("wear_scale") == pytest.approx(1.3, rel=0.05)


def _scramble_refits(monkeypatch):
    """Refits on rows whose targets were shuffled and scaled tenfold: candidates worse by
    construction (shuffled alone, a refit's near-mean answers can beat a coarse current
    surrogate)."""
    from planner.retrain import refit as refit_module

    fit = refit_module.refit_surrogate

    def scrambled(surrogate, rows):
        targets = [o["name"] for o in surrogate.card_["outputs"]]
        order = np.random.default_rng(0).permutation(len(rows))
        rows = rows.copy()
        rows[targets] = 10.0 * rows[targets].to_numpy()[order]
        return fit(surrogate, rows)

    monkeypatch.setattr(refit_module, "refit_surrogate", scrambled)


def test_a_refit_worse_than_the_calibration_alone_is_not_kept(tmp_path, wide_surrogate,
                                                               refit_measurements, monkeypatch):
    _scramble_refits(monkeypatch)
    ingest(refit_measurements, tmp_path / "m.sqlite")
    outcome = run_retrain(options(tmp_path, wide_surrogate, refit=True, refit_scenarios=3,
                                  workers=1), echo=lambda line: None)
    record = outcome.record
    # The calibration through the current surrogate is the candidate, and it is promoted
    # with that surrogate, not the refitted one.
    assert record["refit"]["refitted_surrogate_kept"] is False
    assert record["held_out_error"]["candidate"] == \
        record["refit"]["calibration_only"]["held_out_error"] < \
        record["refit"]["refitted_held_out_error"]
    assert any("not below the calibration alone" in line for line in outcome.lines)
    assert outcome.promoted and outcome.current == "v2"
    store = ModelStore(tmp_path / "store")
    assert not (store.version_path("v2") / "refit_rows.parquet").exists()
    assert surrogates.load(store.version_path("v2") / "surrogate").card_["training"]["rows"] == 32


def test_refit_never_promotes_a_candidate_short_of_the_least_improvement(
        tmp_path, global_surrogate, refit_measurements, monkeypatch):
    """A scrambled refit is not kept, and a candidate whose held-out error does not fall
    by ``min_improvement`` (here more than the current error itself) is not promoted: the
    store, its current version and its files stay as they were."""
    _scramble_refits(monkeypatch)
    ingest(refit_measurements, tmp_path / "m.sqlite")
    outcome = run_retrain(options(tmp_path, global_surrogate, refit=True, refit_scenarios=2,
                                  workers=1, min_improvement=100.0), echo=lambda line: None)
    error = outcome.record["held_out_error"]
    assert error["current"] - error["candidate"] < 100.0
    assert outcome.record["refit"]["refitted_surrogate_kept"] is False
    assert not outcome.promoted and outcome.current == "v1"
    store = ModelStore(tmp_path / "store")
    assert store.current() == "v1" and store.versions() == [1]
    assert not list(store.folder.glob(".tmp-*"))
    assert store.history()[-1]["event"] == "kept"
    assert store.history()[-1]["refit"]["rows_added"] == 48


def test_unadjust_inverts_adjust():
    calibration = Calibration().with_values({"wear_scale": 1.4, "fatigue_alpha_ei": 3e9,
                                             "fatigue_beta_ei": 2.5, "wlrm_peak_damage": 2e-5,
                                             "wlrm_threshold_N": 20.0})
    inputs = pd.DataFrame({"hardness_HB": [260.0, 350.0, 260.0]})
    answers = pd.DataFrame({"natural_wear_mm_per_MGT": [2.0, 0.1, 0.0],
                            "low_wear_area_mm2": [1e-4, 2e-5, 0.0], "tgamma_N": [40.0, 90.0, 5.0],
                            "crack_growth_mm_per_MGT": [0.01, 0.2, 0.0],
                            "di_per_axle": [5e-6, -1e-6, 0.0], "fi_surf": [0.1, -0.2, 0.0]})
    there = calibration.adjust(inputs, answers)
    assert not np.allclose(there["di_per_axle"], answers["di_per_axle"])
    pd.testing.assert_frame_equal(calibration.unadjust(inputs, there), answers)


def test_refit_trains_on_every_dataset_the_card_names(tmp_path):
    from planner.retrain.refit import training_rows

    first, second = tmp_path / "a.parquet", tmp_path / "b.parquet"
    frame = pd.DataFrame({"radius_m": [300.0, 600.0, 900.0], "tgamma_N": [90.0, 50.0, 30.0],
                          "converged": True, "error": ""})
    frame.iloc[:2].to_parquet(first)
    frame.iloc[2:].assign(converged=[True]).to_parquet(second)
    card = {"training": {"provenance": {"path": str(first), "additional_datasets": [
        {"path": str(second)}]}}}
    base, added, paths = training_rows(card, tmp_path, ["radius_m"], ["tgamma_N"])
    assert base["radius_m"].tolist() == [300.0, 600.0, 900.0] and added.empty
    assert paths == [str(first), str(second)]
    # --refit-data replaces them all
    base, _, paths = training_rows(card, tmp_path, ["radius_m"], ["tgamma_N"], refit_data=second)
    assert base["radius_m"].tolist() == [900.0] and paths == [str(second)]
