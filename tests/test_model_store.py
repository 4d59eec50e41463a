"""The model store: ingest -> retrain -> risk, plan, report and serve with ``--model
STORE/<name>`` or a version, one-line errors for every wrong path, the lock."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fastapi.testclient import TestClient

from planner.cli import main
from planner.models import CalibratedModel, load_model
from planner.network import load_network
from planner.retrain.calibration import Calibration
from planner.risk import curve_risk
from planner.service import create_app
from planner.store import (CALIBRATION, CURRENT, LockHeld, ModelStore, StoreLock,
                           resolve_model, shipped_model)

ROOT = Path(__file__).resolve().parents[1]
NETWORK = ROOT / "datasets" / "example_network.csv"
MEASUREMENTS = ROOT / "datasets" / "example_measurements.csv"
START = "2025-01-01"


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """``MAGICWEAR_HOME`` after ``magicwear ingest`` and ``magicwear retrain`` as the README
    runs them (defaults for the database and the store); the retrain promotes whatever it
    fits (``--min-improvement -100``), so the store holds v1 (the shipped surrogate,
    uncalibrated) and v2 (calibrated), current v2."""
    home = tmp_path_factory.mktemp("home")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("MAGICWEAR_HOME", str(home))
        assert main(["ingest", str(MEASUREMENTS)]) == 0
        assert main(["retrain", "--network", str(NETWORK), "--min-improvement", "-100"]) == 0
    store = ModelStore(home / "models")
    assert store.current() == "v2" and store.versions() == [1, 2]
    return home


@pytest.fixture(scope="module")
def store_model(home):
    return home / "models" / "default"


@pytest.fixture(scope="module")
def small_network(tmp_path_factory):
    """The example network's first 10 curves (20 curve-rails), for quick plans."""
    frame = pd.read_csv(NETWORK, dtype=str, keep_default_na=False)
    frame = frame[frame.curve_id.isin(frame.curve_id.unique()[:10])]
    path = tmp_path_factory.mktemp("network") / "network.csv"
    frame.to_csv(path, index=False)
    return path


def risk_json(capsys, model):
    assert main(["risk", "--network", str(NETWORK), "--model", str(model), "--json"]) == 0
    rows = pd.DataFrame(json.loads(capsys.readouterr().out))
    return rows.set_index(["curve_id", "rail"]).sort_index()


def test_the_store_model_and_its_versions_load_calibrated(store_model):
    current, v1, v2 = (load_model(path) for path in
                       (store_model, store_model / "v1", store_model / "v2"))
    assert all(isinstance(model, CalibratedModel) for model in (current, v1, v2))
    assert v1.calibration == Calibration()
    assert current.calibration == v2.calibration != Calibration()
    assert (current.card_["name"], current.card_["version"], v1.card_["version"]) == (
        "default", 2, 1)
    assert current.card_["calibration"] == v2.calibration.to_dict()
    resolved = resolve_model(store_model)
    assert resolved.surrogate == store_model / "v2" / "surrogate"
    assert resolved.calibration == store_model / "v2" / CALIBRATION


def test_risk_with_the_store_model_and_with_a_version(store_model, model, network, capsys):
    current = risk_json(capsys, store_model)
    v2 = risk_json(capsys, store_model / "v2")
    v1 = risk_json(capsys, store_model / "v1")
    pd.testing.assert_frame_equal(current.drop(columns="risk_rank"),
                                  v2.drop(columns="risk_rank"))
    # v1 is the shipped surrogate with the identity calibration (the JSON has 10 decimals).
    shipped = curve_risk(network, model).set_index(["curve_id", "rail"]).sort_index()
    np.testing.assert_allclose(v1.natural_wear_mm_per_MGT, shipped.natural_wear_mm_per_MGT,
                               rtol=1e-9, atol=1e-10)
    # v2 is a fitted calibration, not the identity, and scales every natural wear
    # rate by its wear scale (which the fit through the surrogate may leave at 1).
    calibration = load_model(store_model).calibration
    assert calibration.value("fatigue_alpha_ei") != pytest.approx(
        load_model(store_model / "v1").calibration.value("fatigue_alpha_ei"))
    np.testing.assert_allclose(v2.natural_wear_mm_per_MGT,
                               calibration.wear_scale * v1.natural_wear_mm_per_MGT,
                               rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("version", [None, "v1"])
def test_plan_and_report_with_the_store_model_or_a_version(store_model, small_network, version,
                                                           tmp_path, capsys):
    model = store_model if version is None else store_model / version
    out = tmp_path / "plan"
    assert main(["plan", "--network", str(small_network), "--years", "2", "--start-date", START,
                 "--out", str(out), "--model", str(model)]) == 0
    card = json.loads((out / "model_card.json").read_text())
    expected = load_model(model)
    assert card == expected.card_
    assert (card["name"], card["version"]) == ("default", 1 if version else 2)
    risk = pd.read_csv(out / "risk.csv").set_index(["curve_id", "rail"]).sort_index()
    direct = curve_risk(load_network(small_network)[0], expected)
    direct = direct.set_index(["curve_id", "rail"]).sort_index()
    np.testing.assert_allclose(risk.natural_wear_mm_per_MGT, direct.natural_wear_mm_per_MGT,
                               rtol=1e-12)
    if version is None:  # the report (a few seconds) once
        assert main(["report", "--plan", str(out), "--out", str(out), "--curves", "1"]) == 0
        text = (out / "report.html").read_text(encoding="utf-8")
        assert re.search(r"<td>name</td>\s*<td>default</td>", text)
        assert re.search(r"<td>version</td>\s*<td>2</td>", text)
    capsys.readouterr()


@pytest.mark.parametrize("version", [None, "v1"])
def test_the_service_on_the_store_model_or_a_version(store_model, network, version):
    model = load_model(store_model if version is None else store_model / version)
    with TestClient(create_app(model, network)) as client:
        health = client.get("/health").json()
        assert (health["model_name"], health["model_version"]) == ("default",
                                                                   1 if version else 2)
        assert client.get("/model").json() == model.card_
        curve_id = network.curve_id.iloc[0]
        answer = client.get(f"/curves/{curve_id}").json()
    expected = curve_risk(network, model).set_index(["curve_id", "rail"])
    for row in answer:
        assert row["natural_wear_mm_per_MGT"] == pytest.approx(
            expected.loc[(curve_id, row["rail"]), "natural_wear_mm_per_MGT"], rel=1e-12)


def _store_copy(tmp_path, home):
    """A copy of the retrained store (so that a test may break it)."""
    root = tmp_path / "models"
    shutil.copytree(home / "models", root, ignore=shutil.ignore_patterns(".lock*"))
    return root


def _break(root, how):
    folder = root / "default"
    if how == "no current":
        (folder / CURRENT).unlink()
    elif how == "bad pointer":
        (folder / CURRENT).write_text("v7\n")
    elif how == "incomplete":
        (folder / "v2" / CALIBRATION).unlink()


@pytest.mark.parametrize("how, given, message", [
    ("", "missing", "{root}/missing: no such model folder"),
    ("", "", "{root}: a model store, not a model; give one of its models, e.g. {root}/default"),
    ("", "default/v9", "{root}/default: no version 'v9'; versions: v1, v2"),
    ("no current", "default", "{root}/default: no current version (no 'current' file)"),
    ("bad pointer", "default", "{root}/default/current: points to 'v7', which is not a version"),
    ("incomplete", "default/v2", "{root}/default/v2: not a complete store version (no "
                                 "calibration.json)"),
])
@pytest.mark.parametrize("command", ["risk", "serve"])
def test_a_wrong_model_path_is_one_line_naming_it(home, tmp_path, capsys, how, given, message,
                                                  command):
    root = _store_copy(tmp_path, home)
    _break(root, how)
    model = str(root / given) if given else str(root)
    argv = (["risk", "--network", str(NETWORK)] if command == "risk"
            else ["serve", "--port", "0"]) + ["--model", model]
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1
    assert message.format(root=root) in error


def test_a_surrogate_folder_and_nothing_resolve_uncalibrated(tmp_path):
    assert resolve_model(None).surrogate == shipped_model()
    folder = shutil.copytree(shipped_model(), tmp_path / "mine")
    resolved = resolve_model(folder)
    assert (resolved.surrogate, resolved.calibration, resolved.version) == (folder, None, None)
    assert not isinstance(load_model(folder), CalibratedModel)


def test_the_lock_is_exclusive_names_its_holder_and_is_released(tmp_path):
    with StoreLock(tmp_path):
        with pytest.raises(LockHeld, match=f"holds the lock .*pid {os.getpid()} since"):
            with StoreLock(tmp_path):
                pass
    assert not (tmp_path / ".lock.holder").exists()
    with StoreLock(tmp_path):
        pass


def test_loading_a_model_imports_neither_the_retrain_job_nor_filelock():
    code = ("import sys; from planner.models import load_model; load_model(); "
            "print(sorted(m for m in sys.modules if m.startswith(('planner.retrain.job', "
            "'planner.retrain.refit', 'filelock', 'sklearn', 'torch'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout
    assert out.strip() == "[]"

