"""The multi-fidelity correction as the planner applies it: ``magicwear fidelity``,
its saved folder, :class:`planner.models.CorrectedModel` and ``--fidelity-correction``."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from fastapi.testclient import TestClient

from highfi.doe import load_space
from planner.cli import main
from planner.models import CorrectedModel, SimulatorModel, load_model
from planner.network import network_from_records
from planner.plan.verify import simulator_like, verify_risk
from planner.risk import curve_risk, vehicle_queries
from planner.service import create_app
from surrogates import PolynomialSurrogate, save
from surrogates.fidelity import CORRECTED_TARGETS, FidelityCorrection
from surrogates.fidelity_ratio import FidelityRatio
from surrogates.tiers import paired_tiers, tier_agreement
from tests.conftest import EXAMPLE_NETWORK

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "datasets" / "reference_lhs_1000.parquet"
#: Scenarios of the reference design the synthetic pair is made of.
ROWS = 300


def known_ratio(frame: pd.DataFrame) -> np.ndarray:
    """The time-domain over quasi-static ratio the synthetic pair is built with."""
    return np.exp(-0.8 + 0.2 * np.log(frame["radius_m"].to_numpy() / 1000.0)
                  + np.where(frame["vehicle"] == "freight", 0.3, 0.0))


def write_dataset(frame: pd.DataFrame, record: dict, path) -> None:
    table = pa.Table.from_pandas(frame, preserve_index=False)
    metadata = {b"magicwear.doe": json.dumps(record).encode()}
    pq.write_table(table.replace_schema_metadata(metadata), path)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """A quasi-static dataset (the reference design's first rows) and a "dynamic" one of
    the same design whose results are the quasi-static ones times :func:`known_ratio`."""
    folder = tmp_path_factory.mktemp("tiers")
    source = pq.read_table(REFERENCE)
    record = json.loads(source.schema.metadata[b"magicwear.doe"])
    low = source.to_pandas().head(ROWS).reset_index(drop=True)
    high = low.copy()
    for name in CORRECTED_TARGETS:
        high[name] = low[name] * known_ratio(low)
    high.loc[5, "converged"] = False          # a run that hunted
    write_dataset(low, record, folder / "quasi_static.parquet")
    write_dataset(high, {**record, "tier": "dynamic-curve"}, folder / "dynamic.parquet")
    return folder, record, low


def run_cli(*argv) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        status = main(list(argv))
    return status, out.getvalue()


@pytest.fixture(scope="module")
def correction_folder(pair, tmp_path_factory):
    folder = pair[0]
    out = tmp_path_factory.mktemp("correction") / "fidelity"
    status, text = run_cli("fidelity", "--quasi-static", str(folder / "quasi_static.parquet"),
                           "--dynamic", str(folder / "dynamic.parquet"), "--kind", "polynomial",
                           "--out", str(out))
    assert status == 0, text
    return out, text


def test_paired_tiers_keep_the_scenarios_converged_in_both(pair):
    folder, _, low = pair
    pairs = paired_tiers(folder / "quasi_static.parquet", folder / "dynamic.parquet")
    converged = low.loc[low["converged"], "scenario_id"]
    expected = converged[converged != low.loc[5, "scenario_id"]]
    assert list(pairs.inputs.index) == list(expected)
    assert pairs.scenarios == ROWS and pairs.dynamic_tier == "dynamic-curve"
    assert list(pairs.inputs.columns) == ["axle_load_kN", "radius_m", "speed_kmh", "kx_MN_per_m",
                                          "ky_MN_per_m", "cant_mm", "friction", "hardness_HB",
                                          "rail_wear_mm", "vehicle", "lubrication"]
    ratio = pairs.dynamic["tgamma_N"] / pairs.quasi_static["tgamma_N"]
    np.testing.assert_allclose(ratio, known_ratio(pairs.inputs))


@pytest.mark.parametrize("change, message", [
    (lambda record: {**record, "seed": 99}, "not one design"),
    (lambda record: {k: v for k, v in record.items() if k != "tier"}, "not a time-domain one"),
])
def test_paired_tiers_refuse_datasets_that_do_not_pair(pair, tmp_path, change, message):
    folder, record, low = pair
    write_dataset(low, change({**record, "tier": "dynamic-curve"}), tmp_path / "other.parquet")
    with pytest.raises(ValueError, match=message):
        paired_tiers(folder / "quasi_static.parquet", tmp_path / "other.parquet")
    with pytest.raises(ValueError, match="not the quasi-static one"):
        paired_tiers(folder / "dynamic.parquet", folder / "dynamic.parquet")


def test_tier_agreement_is_exact_for_equal_values_and_reads_a_constant_factor():
    truth = np.array([0.01, 0.05, 0.2, 1.0])
    assert tier_agreement(truth, truth, floor=1e-3) == {"r2_log": 1.0, "median_ratio": 1.0,
                                                        "n": 4}
    halved = tier_agreement(truth, 2.0 * truth, floor=1e-3)
    assert halved["median_ratio"] == pytest.approx(0.5)
    # A constant factor on the log scale costs (log 2)^2 per row against the spread.
    spread = np.var(np.log(truth))
    assert halved["r2_log"] == pytest.approx(1.0 - np.log(2.0) ** 2 / spread)


def test_the_fitted_correction_recovers_the_ratio_and_reports_held_out_figures(
        correction_folder, pair):
    out, text = correction_folder
    paired = int(pair[2]["converged"].sum()) - 1             # one run hunted
    held = round(0.2 * paired)
    assert f"{ROWS} scenarios, {paired} converged in both tiers (dynamic-curve); " \
           f"polynomial ratio fitted on {paired - held}, held out {held}" in text
    card = json.loads((out / "model.json").read_text())
    held_out = card["metrics"]["held_out"]
    assert (held_out["fitted"], held_out["held_out"]) == (paired - held, held)
    for name in CORRECTED_TARGETS:
        entry = held_out["targets"][name]
        # Below the floor both tiers read as the floor (a ratio of 1, not the
        # known one): the damage index and crack growth, zero under 15 N of
        # T-gamma, fit less.
        zero_below_15_N = "di_per_axle" in name or "crack_growth" in name
        assert entry["r2_log_corrected"] > (0.95 if zero_below_15_N else 0.99), name
        assert entry["r2_log_corrected"] > entry["r2_log_quasi_static"], name
    provenance = card["training"]["provenance"]
    assert provenance["dynamic"]["tier"] == "dynamic-curve"
    assert set(provenance["magicwear.fidelity"]["floors"]) == set(CORRECTED_TARGETS)
    correction = FidelityRatio.load(out)
    low = pair[2].head(60)
    low = low[low["converged"] & (low["tgamma_N"] > 2.0 * correction.floors_["tgamma_N"])]
    factor = correction.factor(low)
    # A ridge-regularised quadratic over eleven inputs: a few per cent off (3.3 % in the
    # median, under 16 % at the worst of these rows of the shipped reference design).
    error = np.abs(factor["tgamma_N"].to_numpy() / known_ratio(low) - 1.0)
    assert np.median(error) < 0.04 and error.max() < 0.16


def test_a_saved_correction_answers_as_the_fitted_one(tmp_path):
    rng = np.random.default_rng(7)
    X = pd.DataFrame({"radius_m": rng.uniform(300, 3000, 60),
                      "vehicle": rng.choice(["passenger", "freight"], 60)})
    low = pd.DataFrame({"tgamma_N": rng.uniform(10, 200, 60)})
    high = low.mul(known_ratio(X), axis=0)
    fitted = FidelityCorrection(targets=("tgamma_N",)).fit(X, high, low)
    fitted.save(tmp_path / "c")
    loaded = FidelityRatio.load(tmp_path / "c")
    assert loaded.corrected_ == ("tgamma_N",)
    assert loaded.floors_ == fitted.floors_
    query = X.head(9)
    np.testing.assert_array_equal(loaded.factor(query), fitted.factor(query))


def test_a_neural_ratio_is_saved_with_its_out_of_fold_spread_and_answers_as_fitted(tmp_path):
    rng = np.random.default_rng(11)
    X = pd.DataFrame({"radius_m": rng.uniform(300, 3000, 120),
                      "vehicle": rng.choice(["passenger", "freight"], 120)})
    low = pd.DataFrame({"tgamma_N": rng.uniform(10, 200, 120)})
    high = low.mul(known_ratio(X) * np.exp(rng.normal(0.0, 0.1, 120)), axis=0)
    fitted = FidelityCorrection(targets=("tgamma_N",), kind="neural",
                                network={"hidden": (8,), "ensemble": 2, "epochs": 400,
                                         "patience": 40}).fit(X, high, low)
    # The out-of-fold residual spread of the log ratio: at least the 0.1 of noise added.
    assert 0.08 < fitted.residual_log_std_["tgamma_N"] < 0.3
    fitted.save(tmp_path / "nn")
    loaded = FidelityRatio.load(tmp_path / "nn")
    assert loaded.card_["kind"] == "neural"
    assert loaded.residual_log_std_ == pytest.approx(fitted.residual_log_std_)
    query = X.head(7)
    np.testing.assert_allclose(loaded.factor(query), fitted.factor(query), rtol=1e-5)
    spread = loaded.answers(query)["tgamma_N_log_std"]
    assert np.all(spread == loaded.residual_log_std_["tgamma_N"])
    with pytest.raises(ValueError, match="kind must be one of neural, polynomial"):
        FidelityCorrection(targets=("tgamma_N",), kind="spline").fit(X, high, low)


def test_a_surrogate_that_is_no_correction_is_refused(tmp_path):
    X = pd.DataFrame({"radius_m": np.linspace(300, 3000, 30)})
    y = pd.DataFrame({"tgamma_N": 1e5 / X["radius_m"]})
    save(PolynomialSurrogate(degree=1).fit(X, y), tmp_path / "plain")
    with pytest.raises(ValueError, match="not a fidelity correction"):
        FidelityRatio.load(tmp_path / "plain")
    status, text = run_cli("risk", "--network", str(EXAMPLE_NETWORK), "--top", "3",
                           "--fidelity-correction", str(tmp_path / "plain"))
    assert status == 2 and "not a fidelity correction" in text
    status, text = run_cli("plan", "--network", str(EXAMPLE_NETWORK), "--years", "1",
                           "--out", str(tmp_path / "plan"),
                           "--fidelity-correction", str(tmp_path / "no"))
    assert status == 2 and text.count("\n") == 1
    assert "fidelity correction " in text and "no such directory" in text


class _Constant:
    """A model answering the same mean and spread for every query."""

    card_ = {"kind": "constant"}

    def predict_frame(self, X, strict=False):
        n = len(X)
        return pd.DataFrame({"tgamma_N": np.full(n, 100.0), "tgamma_N_std": np.full(n, 10.0),
                             "fi_surf": np.full(n, 0.3), "fi_surf_std": np.full(n, 0.01),
                             "in_domain": np.ones(n, bool), "domain_note": [""] * n},
                            index=X.index)


def test_the_corrected_model_scales_mean_and_spread_and_flags_queries_outside(
        correction_folder, pair):
    correction = FidelityRatio.load(correction_folder[0])
    queries = pair[2].head(4).copy()
    queries.loc[queries.index[3], "radius_m"] = 1e5          # far outside the design
    corrected = CorrectedModel(_Constant(), correction, source="test")
    out = corrected.predict_frame(queries)
    ratio = correction.answers(queries)
    f, r = ratio["tgamma_N"], ratio["tgamma_N_log_std"]
    np.testing.assert_allclose(out["tgamma_N"], 100.0 * f)
    np.testing.assert_allclose(out["tgamma_N_std"], f * np.sqrt(10.0 ** 2 + (100.0 * r) ** 2))
    assert (out["fi_surf"] == 0.3).all()                     # not corrected
    assert list(out["in_domain"]) == [True, True, True, False]
    assert out["domain_note"].iloc[3].startswith("fidelity correction: ")
    with pytest.raises(ValueError, match="outside the scenarios of the fidelity correction"):
        corrected.predict_frame(queries, strict=True)
    assert corrected.card_["fidelity_correction"]["source"] == "test"
    assert corrected.card_["kind"] == "constant"


def test_the_simulator_check_applies_the_same_correction(correction_folder):
    correction = FidelityRatio.load(correction_folder[0])
    wrapped = simulator_like(CorrectedModel(load_model(), correction))
    assert isinstance(wrapped, CorrectedModel) and wrapped.correction is correction
    assert isinstance(wrapped.model, SimulatorModel)
    # The simulator's in_domain says whether it converged, whatever the correction's domain.
    assert not wrapped.domain_test


def test_risk_and_plan_apply_the_correction(correction_folder, model, network, tmp_path):
    folder = str(correction_folder[0])
    queries = vehicle_queries(network)
    plain = model.predict_frame(queries)
    corrected = load_model(correction=folder).predict_frame(queries)
    factor = FidelityRatio.load(folder).factor(queries)
    for name in ("crack_growth_mm_per_MGT", "low_natural_wear_mm_per_MGT", "di_per_axle"):
        np.testing.assert_allclose(corrected[name], plain[name] * factor[name])
    status, text = run_cli("risk", "--network", str(EXAMPLE_NETWORK), "--json",
                           "--fidelity-correction", folder)
    assert status == 0, text
    records = pd.DataFrame(json.loads(text[:text.rindex("]") + 1]))
    status, text = run_cli("risk", "--network", str(EXAMPLE_NETWORK), "--json")
    base = pd.DataFrame(json.loads(text[:text.rindex("]") + 1]))
    merged = records.merge(base, on=["curve_id", "rail"], suffixes=("", "_plain"))
    # Every ratio of the synthetic pair is below 1 (at most exp(-0.5 + 0.2 ln 5) at R 5000 m).
    growing = merged["crack_growth_mm_per_MGT_plain"] > 0
    assert growing.sum() > 600
    assert (merged["crack_growth_mm_per_MGT"] < merged["crack_growth_mm_per_MGT_plain"])[
        growing].all()
    status, text = run_cli("plan", "--network", str(EXAMPLE_NETWORK), "--years", "2",
                           "--verify", "0", "--fidelity-correction", folder,
                           "--out", str(tmp_path / "plan"), "--report")
    assert status == 0, text
    report = (tmp_path / "plan" / "report.html").read_text()
    assert "Fidelity correction on held-out scenarios" in report
    assert "fidelity correction&#x27;s scenarios" in report or \
        "fidelity correction's scenarios" in report
    card = json.loads((tmp_path / "plan" / "model_card.json").read_text())
    assert card["fidelity_correction"]["source"] == folder
    assert card["fidelity_correction"]["datasets"]["dynamic"]["tier"] == "dynamic-curve"


def test_the_check_of_a_corrected_simulator_agrees_with_itself_outside_the_correction(
        pair, network):
    """A correction fitted on curves under R 700 m, a curve of R 1000 m or more: the
    corrected simulator checked against itself agrees, and reads as converged."""
    pairs = paired_tiers(pair[0] / "quasi_static.parquet", pair[0] / "dynamic.parquet")
    sharp = (pairs.inputs["radius_m"] < 700.0).to_numpy()
    correction = FidelityCorrection().fit(pairs.inputs[sharp], pairs.dynamic[sharp],
                                          pairs.quasi_static[sharp])
    wide = network[network["radius_m"] >= 1000.0]
    small = network[network.curve_id == wide.curve_id.iloc[0]].reset_index(drop=True)
    model = CorrectedModel(SimulatorModel([*CORRECTED_TARGETS, "fi_surf", "low_fi_surf"]),
                           correction)
    answers = model.predict_frame(vehicle_queries(small))
    assert not answers["in_domain"].any()
    risk = curve_risk(small, model)
    table, summary = verify_risk(risk, model, 2)
    np.testing.assert_allclose(table["surrogate_crack_growth_mm_per_MGT"],
                               table["simulator_crack_growth_mm_per_MGT"])
    assert summary["verify.not_converged"] == 0 and summary["verify.decisions_agree"] == 2


def test_the_shipped_correction_was_fitted_on_the_shipped_pair_of_the_default_space():
    """``planner/data/fidelity_correction`` is what ``magicwear fidelity`` makes of
    ``datasets/fidelity_*.parquet`` (README, "The time-domain tier as a DOE simulator")."""
    model = load_model(correction="shipped")
    card = model.card_["fidelity_correction"]
    assert card["source"] == "shipped" and tuple(card["targets"]) == CORRECTED_TARGETS
    datasets = card["datasets"]
    assert datasets["quasi_static"]["path"] == "datasets/fidelity_quasi_static.parquet"
    assert datasets["dynamic"]["path"] == "datasets/fidelity_dynamic_curve.parquet"
    assert datasets["dynamic"]["tier"] == "dynamic-curve"
    pairs = paired_tiers(ROOT / datasets["quasi_static"]["path"],
                         ROOT / datasets["dynamic"]["path"])
    held_out = card["metrics"]["held_out"]
    assert held_out["fitted"] + held_out["held_out"] == len(pairs.inputs)
    assert held_out["scenarios"] == 480
    assert pairs.provenance["dynamic"]["spec_sha256"] == load_space(
        ROOT / "datasets" / "default_space.toml").fingerprint
    # Corrected, the time-domain tier's rates are better predicted on every target.
    for name, entry in held_out["targets"].items():
        assert entry["r2_log_corrected"] > entry["r2_log_quasi_static"], name


def test_the_service_answers_with_the_correction_as_curve_risk_does(network):
    corrected = load_model(correction="shipped")
    record = {"curve_id": "c1", "radius_m": 450.0, "cant_mm": 110.0, "line_speed_kmh": 90.0,
              "rail": "high", "mgt_per_year": 25.0, "rail_grade": "R260",
              "traffic": [{"vehicle": "passenger", "share": 0.4},
                          {"vehicle": "freight", "share": 0.6}],
              "lubrication": "dry", "crack_depth_mm": 0.1, "wear_mm": 1.5}
    with TestClient(create_app(corrected, network)) as client:
        answer = client.post("/risk", json=record).json()
        card = client.get("/model").json()
    row = {**record, "line": "-", "km_start": 0.0, "length_m": 1.0,
           "traffic": "passenger:0.4;freight:0.6"}
    expected = curve_risk(network_from_records([row])[0], corrected).iloc[0]
    for name in ("crack_growth_mm_per_MGT", "crack_growth_mm_per_MGT_std",
                 "natural_wear_mm_per_MGT", "tgamma_N"):
        assert answer[name] == pytest.approx(expected[name], rel=1e-9), name
    assert card["fidelity_correction"]["source"] == "shipped"


def test_a_corrected_model_answers_without_scikit_learn_or_torch():
    """The planner's start-up with ``--fidelity-correction``: the ratio loads as the
    prediction-only polynomial (``surrogates.fidelity_ratio``)."""
    script = ("import sys; from planner.models import load_model; "
              "from planner.network import load_network; from planner.risk import curve_risk; "
              f"curve_risk(load_network({str(EXAMPLE_NETWORK)!r})[0], "
              "load_model(correction='shipped')); "
              "print(sorted(n for n in ('torch', 'optuna', 'matplotlib', 'sklearn') "
              "if n in sys.modules))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"
