"""Risk per curve from the shipped surrogate: aggregation, ranking, the simulator check, CLI."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.stats import spearmanr

from highfi.inputs import INPUTS
from planner.cli import main
from planner.models import SimulatorModel
from planner.network import network_from_records
from planner.risk import (CRACK_LIMIT_MM, RAIL_FRICTION, SPEED_CAP_KMH, curve_risk,
                          vehicle_queries)

EXAMPLE = Path(__file__).resolve().parents[1] / "datasets" / "example_network.csv"


def curve(**fields):
    base = {"curve_id": "c1", "line": "test", "km_start": 1.0, "length_m": 300.0,
            "radius_m": 600.0, "cant_mm": 80.0, "line_speed_kmh": 90.0, "rail_grade": "R260",
            "lubrication": "dry", "rail": "high", "mgt_per_year": 20.0,
            "traffic": "passenger:1.0"}
    return {**base, **fields}


def test_risk_table_is_complete_and_ranked(network, model):
    risk = curve_risk(network, model)
    assert len(risk) == len(network)
    assert list(risk.risk_rank) == list(range(1, len(risk) + 1))
    # artificial removal needed first, then the time to the crack limit, then the
    # conservative magic wear rate
    needed = risk.grinding_needed.to_numpy(bool)
    assert np.all(np.diff(needed.astype(int)) <= 0)
    keys = list(zip(~needed, risk.years_to_crack_limit, -risk.risk_mm_per_year))
    assert keys == sorted(keys)
    assert needed[0] and risk.years_to_crack_limit.iloc[0] == risk.years_to_crack_limit.min()
    assert (needed == ((risk.artificial_removal_mm_per_MGT > 0)
                       | (risk.crack_depth_mm >= CRACK_LIMIT_MM))).all()
    finite = np.isfinite(risk.years_to_crack_limit)
    assert (finite == needed).all()
    growing = needed & (risk.crack_depth_mm < CRACK_LIMIT_MM)
    assert np.allclose(risk.years_to_crack_limit[growing],
                       (CRACK_LIMIT_MM - risk.crack_depth_mm[growing])
                       / (risk.artificial_removal_mm_per_MGT * risk.mgt_per_year)[growing])
    # a wear-dominated damage index is flagged, not shown as negative damage
    assert (risk.di_per_MGT >= 0).all()
    assert (risk.wear_dominated == (risk.di_net_per_MGT < 0)).all()
    assert risk.wear_dominated.any()
    assert (risk.di_per_MGT == risk.di_net_per_MGT.clip(lower=0)).all()
    for name in ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT"):
        assert (risk[name] >= 0).all() and (risk[name + "_std"] >= 0).all()
    assert (risk.artificial_removal_mm_per_MGT
            == (risk.crack_growth_mm_per_MGT - risk.natural_wear_mm_per_MGT).clip(lower=0)).all()
    assert risk.in_domain.mean() > 0.8
    assert set(risk.dominant_vehicle) - {""} <= {"passenger", "commuter", "freight", "heavy_haul"}
    assert risk.driver.str.len().min() > 0


def test_a_mix_is_the_share_weighted_sum_of_its_vehicles(model):
    rows = [curve(curve_id="p", traffic="passenger:1"), curve(curve_id="f", traffic="freight:1"),
            curve(curve_id="m", traffic="passenger:0.25;freight:0.75")]
    risk = curve_risk(network_from_records(rows)[0], model).set_index("curve_id")
    for name in ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT", "di_net_per_MGT"):
        mixed = 0.25 * risk.loc["p", name] + 0.75 * risk.loc["f", name]
        assert risk.loc["m", name] == pytest.approx(mixed, rel=1e-9, abs=1e-15)
    expected_std = np.hypot(0.25 * risk.loc["p", "crack_growth_mm_per_MGT_std"],
                            0.75 * risk.loc["f", "crack_growth_mm_per_MGT_std"])
    assert risk.loc["m", "crack_growth_mm_per_MGT_std"] == pytest.approx(expected_std)


def test_uncertainty_raises_the_rank():
    # Two curves with the same mean crack growth: the uncertain one ranks first.
    class Fixed:
        def predict_frame(self, X):
            out = pd.DataFrame(index=X.index)
            for prefix in ("", "low_"):
                for name, value in (("crack_growth_mm_per_MGT", 0.01),
                                    ("natural_wear_mm_per_MGT", 0.001), ("di_per_axle", 1e-6),
                                    ("fi_surf", -0.1), ("tgamma_N", 80.0)):
                    out[prefix + name] = value
                    out[prefix + name + "_std"] = np.where(X.radius_m < 500, 0.005, 0.0)
            out["in_domain"] = True
            out["domain_note"] = ""
            return out

    rows = [curve(curve_id="sure", radius_m=700.0), curve(curve_id="unsure", radius_m=450.0,
                                                          cant_mm=120.0)]
    risk = curve_risk(network_from_records(rows)[0], Fixed())
    assert list(risk.curve_id) == ["unsure", "sure"]


def test_surrogate_ranking_agrees_with_the_simulator(network, model):
    sample = network[network.rail == "high"].iloc[::6].head(50)
    assert len(sample) == 50
    surrogate = curve_risk(sample, model)
    simulator = curve_risk(sample, SimulatorModel(model.target_names_))
    both = surrogate.merge(simulator, on=["curve_id", "rail"], suffixes=("_sur", "_sim"))
    rho = spearmanr(both.risk_mm_per_year_sur, both.risk_mm_per_year_sim).statistic
    assert rho >= 0.9


def test_cli_risk_and_plan(tmp_path, capsys):
    assert main(["risk", "--network", str(EXAMPLE), "--top", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("rank") and lines[1].split()[0] == "1" and lines[5].split()[0] == "5"
    assert lines[1].split()[5] == "yes"   # the first curve-rail needs grinding
    assert main(["risk", "--network", str(EXAMPLE)]) == 0
    table = capsys.readouterr().out.splitlines()
    di = table[0].index("DI/MGT")
    shown = [line[di:].split()[0] for line in table[1:641]]
    assert "wear-dominated" in shown
    assert all(value == "wear-dominated" or float(value) >= 0 for value in shown)
    assert main(["risk", "--network", str(EXAMPLE), "--top", "3", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [r["risk_rank"] for r in records] == [1, 2, 3]
    assert records[0]["grinding_needed"] is True
    out = tmp_path / "plan"
    # 200 pass-km a month: the example's 50 cannot keep the cracks of its heavy lines
    # shallow (the greedy fallback; README, "Risk and grinding plans").
    assert main(["plan", "--network", str(EXAMPLE), "--years", "5", "--start-date",
                 "2027-01-01", "--capacity", "200", "--verify", "0", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("metal_removed_mm_km", "passes", "max_crack_depth_mm", "curves_over_limit"):
        assert f"plan.{key}" in summary and f"baseline.{key}" in summary
    # Over five years the exact plan keeps every crack shallow that monthly passes can
    # keep shallow (a wet R195 low rail under 57 MGT a year of heavy haul grows 0.53 mm
    # in a month), where grinding on a fixed cycle per radius band lets hundreds of
    # curve-rails pass the crack limit.
    assert summary["plan.exact"] is True
    assert summary["plan.curves_over_limit"] <= summary["curves_faster_than_monthly"]
    assert summary["plan.max_crack_depth_mm"] < 1.1 * summary["crack_limit_mm"]
    assert summary["baseline.curves_over_limit"] > 100
    assert summary["baseline.max_crack_depth_mm"] > 10 * summary["crack_limit_mm"]
    plan = pd.read_csv(out / "plan.csv")
    assert {"curve_id", "rail", "date", "cumulative_MGT", "depth_mm", "passes",
            "reason"} <= set(plan.columns)
    assert len(pd.read_csv(out / "risk.csv")) == 640


def test_cli_rejects_a_bad_network_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    frame = pd.read_csv(EXAMPLE).head(4)
    frame.loc[1, "radius_m"] = -200
    frame.loc[2, "traffic"] = "tram:1.0"
    frame.to_csv(bad, index=False)
    assert main(["risk", "--network", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "radius_m" in err
    assert main(["risk", "--network", str(bad), "--skip-bad-rows", "--top", "1"]) == 0
    assert "2 invalid row(s) skipped" in capsys.readouterr().out


class _HighRailOnly:
    """A model answering the high rail's targets but none of the low rail's."""

    def __init__(self, model):
        self.model = model

    def predict_frame(self, X, strict=False):
        frame = self.model.predict_frame(X, strict=strict)
        return frame[[c for c in frame.columns if not c.startswith("low_")]]


def test_a_model_without_the_risk_targets_is_a_one_line_error(network, model):
    with pytest.raises(ValueError, match=r"does not answer low_crack_growth_mm_per_MGT, "
                                         r"low_natural_wear_mm_per_MGT, .*low_tgamma_N: the "
                                         r"planner needs") as error:
        curve_risk(network.head(4), _HighRailOnly(model))
    assert "\n" not in str(error.value)


def test_every_lubrication_state_and_vehicle_has_its_assumption(network):
    assert set(RAIL_FRICTION) == set(INPUTS["lubrication"].allowed())
    assert set(SPEED_CAP_KMH) == set(INPUTS["vehicle"].allowed())
    queries = vehicle_queries(network)
    for name in ("radius_m", "speed_kmh", "cant_mm", "friction", "hardness_HB", "rail_wear_mm",
                 "axle_load_kN", "kx_MN_per_m", "ky_MN_per_m"):
        assert queries[name].map(INPUTS[name].contains).all(), name
