"""The run_in_own rail state: the rails after the scenario's own traffic, cached per condition."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from highfi import DamageParameters, Scenario, evolve, simulate
from highfi import run_in as run_in_module
from highfi.run_in import (RUN_IN_MAX_STEPS, RUN_IN_STEP_DEPTH_MM, cache_folder, run_in_key,
                           run_in_rails)
from highfi.assumptions import ModelAssumptions

#: Passenger traffic in a wide curve on one new wheel without scatter: a cheap run-in.
WIDE = dict(vehicle="passenger", radius_m=2500.0, cant_mm=80.0, speed_kmh=160.0,
            run_in_mgt=0.5, track_quality="ideal", wheel_population="single")


@pytest.fixture()
def fresh_memory(monkeypatch):
    """An empty in-process run-in cache (the disk cache stays the session's)."""
    monkeypatch.setattr(run_in_module, "_memory", {})


def _same_profile(a, b):
    return np.array_equal(a.y, b.y) and np.array_equal(a.z, b.z)


def test_run_in_rails_are_the_evolution_s_last_rails(fresh_memory):
    scenario = Scenario(**WIDE)
    high, low = run_in_rails(scenario)
    run = evolve(scenario, 0.5, max_step_depth_mm=RUN_IN_STEP_DEPTH_MM, max_steps=RUN_IN_MAX_STEPS)
    assert run.steps["MGT_end"].iloc[-1] == pytest.approx(0.5)
    _, evolved_high, evolved_low = run.profiles[-1]
    assert _same_profile(high, evolved_high) and _same_profile(low, evolved_low)
    assert high.metadata["worn_area_mm2"] == evolved_high.metadata["worn_area_mm2"] > 0.0


def test_a_run_in_ends_where_its_deepest_wear_reaches_the_run_in_depth(fresh_memory,
                                                                          monkeypatch):
    # Half an MGT takes less than 0.01 mm off these rails: a 0.002 mm run-in depth ends it
    # early, exactly on that depth (the last step shortened), with the same steps before it.
    monkeypatch.setattr(run_in_module, "RUN_IN_DEPTH_MM", 0.002)
    scenario = Scenario(**WIDE)
    high, low = run_in_rails(scenario)
    full = evolve(scenario, 0.5, max_step_depth_mm=RUN_IN_STEP_DEPTH_MM,
                  max_steps=RUN_IN_MAX_STEPS)
    stopped = evolve(scenario, 0.5, max_step_depth_mm=RUN_IN_STEP_DEPTH_MM,
                     max_steps=RUN_IN_MAX_STEPS, stop_depth_mm=0.002)
    deepest = max(float(depth.max()) for depth in stopped.wear_depth_mm.values())
    assert deepest == pytest.approx(0.002, rel=1e-9)
    assert 0.0 < stopped.steps["MGT_end"].iloc[-1] < 0.5
    steps = len(stopped.steps)
    assert np.allclose(stopped.steps["MGT_end"].iloc[:-1], full.steps["MGT_end"].iloc[:steps - 1])
    assert stopped.steps["MGT_end"].iloc[-1] < full.steps["MGT_end"].iloc[steps - 1]
    _, stopped_high, stopped_low = stopped.profiles[-1]
    assert _same_profile(high, stopped_high) and _same_profile(low, stopped_low)


@pytest.mark.parametrize("depth", [0.0, -0.1, "0.3"])
def test_evolve_refuses_a_bad_stop_depth_in_one_line(depth):
    with pytest.raises(ValueError, match=r"^evolve: stop_depth_mm must be > 0 mm, got "):
        evolve(Scenario(**WIDE), 0.5, stop_depth_mm=depth)


def test_simulate_on_a_run_in_state_is_simulate_on_those_rails(fresh_memory):
    scenario = Scenario(**WIDE, rail_state="run_in_own")
    run_in = simulate(scenario).to_dict()
    rails = run_in_rails(scenario)
    on_rails = simulate(replace(scenario, rail_state="new"), rails=rails).to_dict()
    new = simulate(replace(scenario, rail_state="new")).to_dict()
    for name, value in on_rails.items():
        if name != "rail_state":
            assert run_in[name] == value, name
    # In this wide curve the new rails already wear at field rates (0.017 mm/MGT at the
    # high rail's deepest): half an MGT takes off less than 0.01 mm, which lowers the
    # deepest wear of both rails and leaves the worn areas within a few percent.
    for rail in ("", "low_"):
        assert run_in[rail + "wear_depth_max_mm"] < new[rail + "wear_depth_max_mm"]
    assert run_in["wear_area_mm2"] == pytest.approx(new["wear_area_mm2"], rel=0.03)
    assert run_in["low_wear_area_mm2"] == pytest.approx(new["low_wear_area_mm2"], rel=0.01)


def test_run_in_file_round_trip(fresh_memory, tmp_path, monkeypatch):
    monkeypatch.setenv("MAGICWEAR_CACHE_DIR", str(tmp_path))
    scenario = Scenario(**WIDE)
    high, low = run_in_rails(scenario)
    path = cache_folder() / f"{run_in_key(scenario, DamageParameters(), ModelAssumptions())}.json"
    assert path.parent == tmp_path / "run_in" and path.is_file()
    record = json.loads(path.read_text())
    assert record["scenario"]["radius_m"] == 2500.0
    monkeypatch.setattr(run_in_module, "_memory", {})
    read_high, read_low = run_in_rails(scenario)
    assert read_high is not high
    assert _same_profile(read_high, high) and _same_profile(read_low, low)
    depth, read_depth = high.metadata["wear_depth_mm"], read_high.metadata["wear_depth_mm"]
    assert np.array_equal(depth["depth_mm"], read_depth["depth_mm"])
    assert read_high.metadata["gauge_point_shift_mm"] == high.metadata["gauge_point_shift_mm"]
    # A file that is not a run-in (damaged, cut short) is run again and replaced.
    path.write_text("{not json")
    monkeypatch.setattr(run_in_module, "_memory", {})
    again, _ = run_in_rails(scenario)
    assert _same_profile(again, high) and json.loads(path.read_text())["high"]["name"]


def test_unwritable_cache_folder_keeps_the_run_in_in_memory(fresh_memory, tmp_path,
                                                            monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    monkeypatch.setenv("MAGICWEAR_CACHE_DIR", str(blocker))
    scenario = Scenario(**WIDE)
    first = run_in_rails(scenario)
    assert run_in_rails(scenario) is first
    assert not (blocker / "run_in").exists()


def test_run_in_key_holds_what_the_run_in_depends_on():
    scenario = Scenario(**WIDE)
    params, assumptions = DamageParameters(), ModelAssumptions()
    key = run_in_key(scenario, params, assumptions)
    assert key == run_in_key(replace(scenario, rail_state="run_in_own"), params, assumptions)
    for other in (replace(scenario, radius_m=2400.0), replace(scenario, run_in_mgt=1.0),
                  replace(scenario, lubrication="greased")):
        assert run_in_key(other, params, assumptions) != key
    assert run_in_key(scenario, DamageParameters.laboratory(), assumptions) != key
    assert run_in_key(scenario, params, ModelAssumptions(scatter_nodes=5.0)) != key
    fleet = replace(scenario, wheel_population="fleet")
    mix = {"design": 0.5, "avg_wheel": 0.5}
    assert run_in_key(fleet, params, assumptions, mix) != run_in_key(fleet, params, assumptions)
    assert run_in_key(fleet, params, assumptions, mix) == run_in_key(
        fleet, params, assumptions, {"avg_wheel": 0.5, "design": 0.5})


def test_a_run_in_wears_with_the_wheel_mix_the_simulation_uses(fresh_memory):
    scenario = Scenario(**{**WIDE, "run_in_mgt": 0.3, "wheel_population": "fleet"},
                        rail_state="run_in_own")
    mix = {"design": 0.5, "avg_wheel": 0.5}
    own = simulate(scenario, wheel_mix=mix).to_dict()
    rails = run_in_rails(scenario, wheel_mix=mix)
    assert simulate(replace(scenario, rail_state="new"), wheel_mix=mix,
                    rails=rails).to_dict()["wear_area_mm2"] == own["wear_area_mm2"]
    preset_mix = run_in_rails(scenario)
    assert not np.array_equal(preset_mix[0].z, rails[0].z)


@pytest.mark.parametrize("fields, message", [
    ({"rail_state": "worn"}, "rail_state must be one of new, run_in, run_in_own, got 'worn'"),
    ({"run_in_mgt": 0.0}, "run_in_mgt must lie in (0, 50] MGT, got 0.0"),
    ({"run_in_mgt": -1.0}, "run_in_mgt must lie in (0, 50] MGT, got -1.0"),
])
def test_bad_rail_state_is_one_line(fields, message):
    with pytest.raises(ValueError) as error:
        Scenario(**fields)
    assert str(error.value) == message


def test_a_run_in_that_cannot_run_says_so_in_one_line(fresh_memory):
    # Freight flanging in R300 wears the gauge corner several mm/MGT deep; 40 MGT in at
    # most 100 steps, 0.4 MGT or more each, would take more than 1 mm off in a step.
    scenario = Scenario(vehicle="freight", radius_m=300.0, cant_mm=80.0, speed_kmh=60.0,
                        run_in_mgt=40.0, rail_state="run_in_own")
    with pytest.raises(ValueError) as error:
        simulate(scenario)
    text = str(error.value)
    assert text.startswith("run-in over 40 MGT: step ") and "\n" not in text
    assert text.endswith("more than 1 mm; give a shorter run_in_mgt")


def test_the_source_digest_follows_the_code_not_the_compiled_caches(tmp_path, monkeypatch):
    (tmp_path / "data" / "profiles").mkdir(parents=True)
    (tmp_path / "model.py").write_text("K = 1\n")
    (tmp_path / "data" / "profiles" / "rail.prr").write_text("0 0\n")
    monkeypatch.setattr(run_in_module, "_PACKAGE", tmp_path)
    digest = run_in_module._source_digest.__wrapped__

    first = digest()
    (tmp_path / "__pycache__").mkdir()
    (tmp_path / "__pycache__" / "model.model-1.py311.nbi").write_bytes(b"numba index")
    (tmp_path / "notes.txt").write_text("not code")
    assert digest() == first
    (tmp_path / "data" / "profiles" / "rail.prr").write_text("0 1\n")
    second = digest()
    assert second != first
    (tmp_path / "model.py").write_text("K = 2\n")
    assert digest() != second
