"""The plan checked by the simulator: ``magicwear plan --verify N`` and planner.plan.verify."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from planner.cli import main
from planner.models import CalibratedModel, SimulatorModel
from planner.network import load_network
from planner.plan.verify import VERIFY_COLUMNS, VERIFY_FILE, simulator_like, verify_risk
from planner.risk import CRACK_LIMIT_MM, RISK_TARGETS, curve_risk
from tests.conftest import EXAMPLE_NETWORK

TARGETS = [*RISK_TARGETS, *(f"low_{name}" for name in RISK_TARGETS)]


@pytest.fixture(scope="module")
def small_network():
    """Eight curves (16 curve-rails) of the example network."""
    network = load_network(EXAMPLE_NETWORK)[0]
    return network[network.curve_id.isin(network.curve_id.unique()[:8])].reset_index(drop=True)


class _Scaled:
    """The simulator with its natural wear scaled: a surrogate that is wrong on purpose."""

    def __init__(self, factor):
        self.simulator, self.factor = SimulatorModel(TARGETS), factor

    def predict_frame(self, X, strict=False):
        out = self.simulator.predict_frame(X, strict)
        for name in ("natural_wear_mm_per_MGT", "low_natural_wear_mm_per_MGT"):
            out[name] = out[name] * self.factor
        return out


def test_the_simulator_checked_against_itself_agrees_everywhere(small_network):
    model = SimulatorModel(TARGETS)
    risk = curve_risk(small_network, model)
    table, summary = verify_risk(risk, model, 5)
    assert list(table.columns) == list(VERIFY_COLUMNS)
    assert list(table["risk_rank"]) == [1, 2, 3, 4, 5]
    for rate in ("crack_growth", "natural_wear", "artificial_removal"):
        np.testing.assert_array_equal(table[f"surrogate_{rate}_mm_per_MGT"],
                                      table[f"simulator_{rate}_mm_per_MGT"])
    assert table["crack_growth_inside_90"].all() and table["natural_wear_inside_90"].all()
    assert not table["decision_changes"].any()
    assert summary["verify.curve_rails"] == 5 and summary["verify.decisions_agree"] == 5
    # One simulation per vehicle of each curve-rail's traffic mix.
    mixes = risk.sort_values("risk_rank").head(5)["traffic"].str.count(":")
    assert summary["verify.scenarios"] == int(mixes.sum())


def test_a_surrogate_that_misses_the_wear_changes_the_decisions_it_should(small_network):
    wrong = _Scaled(10.0)
    risk = curve_risk(small_network, wrong)
    table, summary = verify_risk(risk, wrong, len(risk))
    top = risk.sort_values("risk_rank").reset_index(drop=True)
    # Ten times the natural wear keeps up with cracks that outrun the simulator's wear.
    # Cracks already at the limit need grinding either way.
    at_limit = top["crack_depth_mm"] >= CRACK_LIMIT_MM
    simulator_grinds = (table["simulator_artificial_removal_mm_per_MGT"] > 0) | at_limit
    surrogate_grinds = (table["surrogate_artificial_removal_mm_per_MGT"] > 0) | at_limit
    np.testing.assert_array_equal(table["decision_changes"], simulator_grinds != surrogate_grinds)
    assert table["decision_changes"].sum() >= 4
    assert summary["verify.decisions_changed"] == int(table["decision_changes"].sum())
    worn = table["simulator_natural_wear_mm_per_MGT"] > 0
    assert not table["natural_wear_inside_90"][worn].any()


def test_a_calibrated_model_is_checked_under_its_calibration(small_network):
    from planner.retrain.calibration import Calibration

    calibration = Calibration().with_values({"wear_scale": 0.5})
    model = CalibratedModel(SimulatorModel(TARGETS), calibration, {"name": "x"})
    simulator = simulator_like(model)
    assert isinstance(simulator, CalibratedModel)
    assert simulator.calibration is calibration and simulator.card_ == {"name": "x"}
    assert isinstance(simulator_like(object()), SimulatorModel)
    # The simulator under the same calibration answers what the calibrated model does;
    # without it the wear would be twice as large.
    table, _ = verify_risk(curve_risk(small_network, model), model, 4)
    np.testing.assert_allclose(table["simulator_natural_wear_mm_per_MGT"],
                               table["surrogate_natural_wear_mm_per_MGT"])
    plain, _ = verify_risk(curve_risk(small_network, SimulatorModel(TARGETS)),
                           SimulatorModel(TARGETS), len(small_network))
    wear = dict(zip(zip(plain.curve_id, plain.rail), plain.simulator_natural_wear_mm_per_MGT))
    for row in table.itertuples():
        assert row.simulator_natural_wear_mm_per_MGT == pytest.approx(
            0.5 * wear[(row.curve_id, row.rail)], rel=1e-9)


@pytest.mark.parametrize("n", [0, -3, True, 2.5])
def test_bad_count_is_one_line(n, small_network):
    with pytest.raises(ValueError, match="^verify: the number of curve-rails to check must be "
                                         "a whole number >= 1, got "):
        verify_risk(pd.DataFrame(), SimulatorModel(TARGETS), n)


def test_plan_verifies_by_default_and_not_with_zero(tmp_path, small_network, capsys):
    network = tmp_path / "network.csv"
    small_network.to_csv(network, index=False)
    args = ["plan", "--network", str(network), "--years", "1", "--start-date", "2025-01-01"]
    assert main([*args, "--out", str(tmp_path / "checked"), "--verify", "3", "--report"]) == 0
    assert "checked by the simulator: the 3 highest-risk curve-rails" in capsys.readouterr().out
    table = pd.read_csv(tmp_path / "checked" / VERIFY_FILE)
    assert list(table.columns) == list(VERIFY_COLUMNS) and len(table) == 3
    summary = json.loads((tmp_path / "checked" / "summary.json").read_text())
    assert summary["verify.curve_rails"] == 3
    report = (tmp_path / "checked" / "report.html").read_text()
    assert "The surrogate against the simulator" in report
    # --verify 0 skips the check, and a plan written over a checked folder drops its table.
    assert main([*args, "--out", str(tmp_path / "checked"), "--verify", "0", "--report"]) == 0
    assert not (tmp_path / "checked" / VERIFY_FILE).exists()
    assert "not checked by the simulator" in (tmp_path / "checked" / "report.html").read_text()
    assert main([*args, "--out", str(tmp_path / "bad"), "--verify", "-1"]) == 2
    assert "--verify must be a whole number >= 0, got -1" in capsys.readouterr().err
