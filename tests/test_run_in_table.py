"""The run-in table of the default rail state: reference traffic, interpolation, shipped file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from highfi import Scenario, evolve, simulate
from highfi.profiles import remove_wear
from highfi.rail_damage import RAIL_GRID_MM
from highfi.run_in import RUN_IN_DEPTH_MM, RUN_IN_STEP_DEPTH_MM
from highfi.run_in_build import (REFERENCE_CANT_MM, REFERENCE_DEFICIENCY_MM, REFERENCE_RADII_M,
                                 REFERENCE_SPEED_CAP_KMH, TABLE_MAX_STEPS, reference_scenario,
                                 write_table)
from highfi.run_in_table import (TABLE_FORMAT, TABLE_MGT, TABLE_PATH, check_run_in_mgt,
                                 curvature_weights, node_rails, read_table)
from highfi.scenario_geometry import prepared_rail
from highfi.vehicle import PRESETS


def _cant_deficiency_mm(scenario):
    return 11.8 * scenario.speed_kmh ** 2 / scenario.radius_m - scenario.cant_mm


@pytest.mark.parametrize("vehicle", list(PRESETS))
@pytest.mark.parametrize("radius_m", REFERENCE_RADII_M)
def test_reference_traffic_runs_at_the_reference_cant_deficiency_or_its_cap(vehicle, radius_m):
    s = reference_scenario(vehicle, radius_m)
    cap = REFERENCE_SPEED_CAP_KMH[vehicle]
    assert s.rail_state == "new" and s.speed_kmh <= cap
    if math.isinf(radius_m):
        assert (s.cant_mm, s.speed_kmh) == (0.0, cap)
    elif s.speed_kmh < cap:
        assert s.cant_mm == REFERENCE_CANT_MM
        assert _cant_deficiency_mm(s) == pytest.approx(REFERENCE_DEFICIENCY_MM)
    else:
        assert _cant_deficiency_mm(s) < REFERENCE_DEFICIENCY_MM


def _bump(centre_mm, depth_mm):
    return (depth_mm * np.exp(-0.5 * ((RAIL_GRID_MM - centre_mm) / 5.0) ** 2)).tolist()


@pytest.fixture()
def synthetic_table(tmp_path):
    """A table whose high-rail depth is a 0.1 mm bump at R 1000 m and a 0.3 mm one at R 500 m."""
    radii = [500.0, 1000.0, "inf"]
    entry = {"radius_m": radii, "converged": [True, False, True],
             "high_depth_mm": [_bump(-30.0, 0.3), _bump(-20.0, 0.1), _bump(0.0, 0.0)],
             "low_depth_mm": [_bump(0.0, 0.05), _bump(0.0, 0.02), _bump(0.0, 0.0)],
             "mgt_reached": [TABLE_MGT] * 3}
    table = {"format": TABLE_FORMAT, "mgt": TABLE_MGT, "grid_mm": RAIL_GRID_MM.tolist(),
             "vehicles": {vehicle: entry for vehicle in PRESETS}}
    path = write_table(table, tmp_path / "table.json")
    read_table.cache_clear()
    yield path
    read_table.cache_clear()


def _expected(depth, crown_wear_mm=0.0):
    rail = prepared_rail("UIC60")
    if crown_wear_mm:
        rail = rail.with_crown_wear(crown_wear_mm)
    return remove_wear(rail, RAIL_GRID_MM, np.asarray(depth))


def test_an_entry_s_rails_are_the_new_rail_less_its_depth(synthetic_table):
    # Entries in order of curvature: straight track, R 1000 m, R 500 m.
    high, low = node_rails("passenger", 2, prepared_rail("UIC60"), synthetic_table)
    assert np.array_equal(high.z, _expected(_bump(-30.0, 0.3)).z)
    assert np.array_equal(low.z, _expected(_bump(0.0, 0.05)).z)
    worn, _ = node_rails("passenger", 2, prepared_rail("UIC60").with_crown_wear(2.0),
                         synthetic_table)
    assert np.array_equal(worn.z, _expected(_bump(-30.0, 0.3), crown_wear_mm=2.0).z)
    straight, _ = node_rails("passenger", 0, prepared_rail("UIC60"), synthetic_table)
    assert straight is prepared_rail("UIC60")


def test_weights_are_linear_in_curvature_and_clamped_beyond_the_sharpest_radius(
        synthetic_table):
    # 1/750 lies a third of the way from 1/1000 to 1/500.
    weights = curvature_weights("commuter", 1.0 / 750.0, synthetic_table)
    assert [k for k, _ in weights] == [1, 2]
    assert [w for _, w in weights] == pytest.approx([2.0 / 3.0, 1.0 / 3.0])
    assert curvature_weights("commuter", 1.0 / 200.0, synthetic_table) == [(2, 1.0)]
    assert curvature_weights("commuter", 1.0 / 1000.0, synthetic_table) == [(1, 1.0)]
    assert curvature_weights("commuter", 0.0, synthetic_table) == [(0, 1.0)]


def test_a_scenario_between_entries_blends_their_contact_tables():
    from highfi.geometry import blend_geometries
    from highfi.scenario_geometry import scenario_geometry

    read_table.cache_clear()
    wheel_radius = 0.46
    # R 1000 m lies between the entries of R 1200 and R 800 m, 0.6 / 0.4 in curvature.
    assert [w for _, w in curvature_weights("passenger", 1.0 / 1000.0)] == pytest.approx(
        [0.6, 0.4])
    wide, sharp, between = (scenario_geometry(Scenario(vehicle="passenger", radius_m=radius),
                                              wheel_radius) for radius in (1200.0, 800.0, 1000.0))
    assert np.allclose(between.values, blend_geometries(wide, sharp, 0.4).values, atol=1e-12,
                       equal_nan=True)
    assert not np.allclose(wide.values, sharp.values, equal_nan=True)


def test_another_run_in_traffic_is_refused_in_one_line(synthetic_table):
    with pytest.raises(ValueError, match=rf"^rail_state 'run_in' takes the run-in table's "
                                         rf"{TABLE_MGT:g} MGT, got run_in_mgt 2; use rail_state "
                                         r"'run_in_own' for another traffic$"):
        check_run_in_mgt(2.0, synthetic_table)
    read_table.cache_clear()
    with pytest.raises(ValueError, match="^rail_state 'run_in' takes the run-in table's"):
        simulate(Scenario(run_in_mgt=2.0))


@pytest.mark.parametrize("content, message", [
    (None, "cannot be read"),
    ("{not json", "cannot be read"),
    (json.dumps({"format": 99}), f"not a run-in table of format {TABLE_FORMAT}"),
    (json.dumps({"format": TABLE_FORMAT, "mgt": 1.0, "grid_mm": [0.0], "vehicles": {}}),
     "no entry for vehicle 'passenger'; build it again (magicwear run-in-table)"),
])
def test_a_bad_table_file_is_one_line(tmp_path, content, message):
    path = tmp_path / "table.json"
    if content is not None:
        path.write_text(content)
    read_table.cache_clear()
    with pytest.raises(ValueError) as error:
        read_table(path)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_the_shipped_table_covers_every_preset_and_radius():
    read_table.cache_clear()
    table = read_table()
    assert table["mgt"] == TABLE_MGT and np.array_equal(table["grid_mm"], RAIL_GRID_MM)
    record = json.loads(TABLE_PATH.read_text())
    assert record["reference"] == {"cant_mm": REFERENCE_CANT_MM,
                                   "deficiency_mm": REFERENCE_DEFICIENCY_MM,
                                   "speed_cap_kmh": REFERENCE_SPEED_CAP_KMH}
    for vehicle in PRESETS:
        curvatures, high, low, _, reached = table["vehicles"][vehicle]
        assert np.allclose(np.sort(curvatures), sorted(
            0.0 if math.isinf(r) else 1.0 / r for r in REFERENCE_RADII_M))
        assert (high >= 0.0).all() and (low >= 0.0).all()
        assert ((reached > 0.0) & (reached <= TABLE_MGT * (1.0 + 1e-12))).all()
        # An entry ends on the table's traffic, on the run-in's depth or (only in
        # curves sharper than R 400 m) where a step would groove the gauge face.
        entry = record["vehicles"][vehicle]
        for radius, ended, mgt, deepest in zip(entry["radius_m"], entry["ended"],
                                               entry["mgt_reached"],
                                               np.maximum(np.max(entry["high_depth_mm"], axis=1),
                                                          np.max(entry["low_depth_mm"], axis=1))):
            assert ended in ("traffic", "depth", "steps", "grooving")
            assert (mgt == pytest.approx(TABLE_MGT)) == (ended == "traffic")
            assert deepest <= RUN_IN_DEPTH_MM * (1.0 + 1e-9)
            if ended == "depth":
                assert deepest == pytest.approx(RUN_IN_DEPTH_MM, rel=1e-6)
            if ended == "grooving":
                assert radius != "inf" and radius < 400.0
        # The sharpest curve's high rail runs in deepest, straight track's least.
        assert high[-1].max() > high[0].max()


def test_a_shipped_entry_is_the_run_in_of_its_reference_traffic():
    scenario = reference_scenario("passenger", math.inf)
    run = evolve(scenario, TABLE_MGT, max_step_depth_mm=RUN_IN_STEP_DEPTH_MM,
                 max_steps=TABLE_MAX_STEPS, stop_depth_mm=RUN_IN_DEPTH_MM)
    read_table.cache_clear()
    curvatures, high, low, converged, reached = read_table()["vehicles"]["passenger"]
    assert curvatures[0] == 0.0 and converged[0] == run.steps["converged"].all()
    assert reached[0] == pytest.approx(TABLE_MGT, rel=1e-12)
    assert np.allclose(high[0], run.wear_depth_mm["high"], rtol=1e-6, atol=1e-9)
    assert np.allclose(low[0], run.wear_depth_mm["low"], rtol=1e-6, atol=1e-9)


def test_an_entry_whose_step_would_wear_too_deep_keeps_the_rails_before_it(monkeypatch):
    """The builder keeps the evolution up to the step that would have worn more than 1 mm."""
    import highfi.run_in_build as build
    from highfi.evolution import StepTooDeepError

    def stopping_evolve(scenario, mgt, **options):
        partial = evolve(scenario, 0.02, max_steps=1)
        raise StepTooDeepError(2, 90.0, 0.0125, partial)

    monkeypatch.setattr(build, "evolve", stopping_evolve)
    vehicle, radius, high, low, converged, reached, ended = build._run_in_depths(
        ("passenger", 300.0))
    expected = evolve(reference_scenario("passenger", 300.0), 0.02, max_steps=1)
    assert (vehicle, radius, reached, ended) == ("passenger", 300.0, pytest.approx(0.02),
                                                 "grooving")
    assert np.array_equal(high, expected.wear_depth_mm["high"])
    assert np.array_equal(low, expected.wear_depth_mm["low"])
    assert converged == bool(expected.steps["converged"].all())

    def failing_first_step(scenario, mgt, **options):
        raise StepTooDeepError(1, 90.0, 0.0125)

    monkeypatch.setattr(build, "evolve", failing_first_step)
    with pytest.raises(ValueError, match=r"^run-in table: passenger in R300: evolve: step 1 "):
        build._run_in_depths(("passenger", 300.0))


def test_the_command_marks_entries_that_ended_early_or_did_not_converge(monkeypatch, tmp_path,
                                                                       capsys):
    import highfi.run_in_build as build
    from planner.cli import main

    def entries_of_each_kind(workers, on_entry=None):
        on_entry("passenger", 150.0, True, 0.5 * TABLE_MGT, "grooving")
        on_entry("passenger", 200.0, False, TABLE_MGT, "traffic")
        on_entry("passenger", 300.0, True, 0.8 * TABLE_MGT, "depth")
        entry = {"radius_m": [150.0, 200.0, 300.0], "converged": [True, False, True],
                 "mgt_reached": [0.5 * TABLE_MGT, TABLE_MGT, 0.8 * TABLE_MGT],
                 "ended": ["grooving", "traffic", "depth"],
                 "high_depth_mm": [[0.0]] * 3, "low_depth_mm": [[0.0]] * 3}
        return {"format": TABLE_FORMAT, "mgt": TABLE_MGT, "grid_mm": [0.0],
                "vehicles": {vehicle: entry for vehicle in PRESETS}}

    monkeypatch.setattr(build, "build_table", entries_of_each_kind)
    assert main(["run-in-table", "--out", str(tmp_path / "table.json")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith(f"passenger  R 150 m  STOPPED at {0.5 * TABLE_MGT:.3g} MGT "
                             "(a step would wear more than 1 mm)")
    assert lines[1].endswith("passenger  R 200 m  NOT CONVERGED")
    assert lines[2].endswith(f"passenger  R 300 m  run in to {RUN_IN_DEPTH_MM:g} mm at "
                             f"{0.8 * TABLE_MGT:.3g} MGT")
    n = len(PRESETS)
    assert lines[-1].endswith(f"{n} entries with a step that did not converge, {n} run in to "
                              f"{RUN_IN_DEPTH_MM:g} mm before {TABLE_MGT:g} MGT, {n} stopped "
                              f"short ({n} by grooving)")
