"""Contact scatter: quadrature, offset states, flange limits, what the scatter does to damage."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from highfi import Scenario, simulate
from highfi.curving import contact_work, geometry_table, solve_curving
from highfi.curving.offsets import (_ANGLE, OFFSET_TOLERANCE, _carrying, flange_limits_mm,
                                    offset_state, offset_unknowns, solve_offset_state)
from highfi.curving.model import residual
from highfi.curving_inputs import scenario_curving_parameters
from highfi.assumptions import ModelAssumptions
from highfi.rail_damage import RAIL_GRID_MM
from highfi.dynamics import Track, run
from highfi.dynamics.scatter_calibration import SEEDS, shift_sigma_mm
from highfi.scatter import lateral_sigma_for, offset_nodes, read_scatter_table
from highfi.vehicle import PRESETS, preset
from planner.cli import main
from highfi.scenario_geometry import scenario_geometry


@settings(max_examples=60, deadline=None)
@given(sigma=st.floats(0.01, 10.0), count=st.integers(2, 41))
def test_nodes_are_a_symmetric_rule_with_the_exact_variance(sigma, count):
    offsets, weights = offset_nodes(sigma, count)
    assert offsets.size == weights.size == count
    assert math.isclose(weights.sum(), 1.0, rel_tol=1e-12)
    np.testing.assert_allclose(offsets, -offsets[::-1], atol=1e-12)
    assert np.all(np.diff(offsets) > 0)
    assert math.isclose(float(np.sum(weights * offsets ** 2)), sigma ** 2, rel_tol=1e-10)


def test_no_scatter_is_one_node_at_zero():
    for sigma, count in ((0.0, 7), (3.0, 1)):
        offsets, weights = offset_nodes(sigma, count)
        assert offsets.tolist() == [0.0] and weights.tolist() == [1.0]


@pytest.mark.parametrize("sigma, count, message", [
    (-1.0, 7, "lateral_sigma_mm must be >= 0 mm, got -1.0"),
    (float("nan"), 7, "lateral_sigma_mm must be >= 0 mm, got nan"),
    (2.0, 0, "the scatter needs at least one node, got 0"),
    (2.0, 2.5, "the scatter needs at least one node, got 2.5"),
])
def test_bad_quadrature_input_is_one_line(sigma, count, message):
    with pytest.raises(ValueError) as error:
        offset_nodes(sigma, count)
    assert str(error.value) == message


def test_track_quality_and_vehicle_set_the_scatter_unless_given():
    table = read_scatter_table()["sigma_mm"]
    assert Scenario().lateral_sigma_mm == table["passenger"]["QN1"]  # the default class
    assert Scenario(track_quality="ideal").lateral_sigma_mm == 0.0  # the single-point chain
    for vehicle in PRESETS:
        for name, sigma in table[vehicle].items():
            assert (Scenario(vehicle=vehicle, track_quality=name).lateral_sigma_mm == sigma
                    == lateral_sigma_for(name, vehicle))
    assert Scenario(track_quality="QN3", lateral_sigma_mm=1.5).lateral_sigma_mm == 1.5


def test_scatter_table_covers_every_preset_and_grows_with_the_class():
    table = read_scatter_table()
    assert set(table["sigma_mm"]) == set(PRESETS)
    for vehicle, classes in table["sigma_mm"].items():
        assert list(classes) == ["QN1", "QN2", "QN3"]
        assert 0.0 < classes["QN1"] < classes["QN2"] < classes["QN3"] < 10.0
        # Each value is the root mean square of its runs' leading wheelsets.
        for quality, sigma in classes.items():
            leading = [v for run in table["runs_mm"][vehicle][quality] for v in run[::2]]
            assert len(table["runs_mm"][vehicle][quality]) == len(SEEDS)
            assert sigma == pytest.approx(math.sqrt(np.mean(np.square(leading))), abs=2e-3)


def test_scatter_table_is_what_the_time_domain_tier_computes():
    """One run of the shipped table, repeated: the passenger on QN1 track, seed 1."""
    runs = read_scatter_table()["runs_mm"]["passenger"]["QN1"]
    np.testing.assert_allclose(shift_sigma_mm("passenger", "QN1", SEEDS[0]), runs[0],
                               atol=2e-3)


def test_a_scatter_table_that_does_not_parse_is_one_line(tmp_path):
    path = tmp_path / "scatter.json"
    path.write_text("{not json", encoding="utf-8")
    with pytest.raises(ValueError) as error:
        read_scatter_table(path)
    assert str(error.value).startswith(f"scatter table {path}: cannot be read")
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("fields, message", [
    ({"track_quality": "QN9"}, "track_quality must be one of ideal, QN1, QN2, QN3, got 'QN9'"),
    ({"lateral_sigma_mm": -1.0}, "lateral_sigma_mm must lie in [0, 10] mm, got -1.0"),
    ({"wheel_population": "all"}, "wheel_population must be one of fleet, single, got 'all'"),
])
def test_bad_scatter_inputs_are_one_line(fields, message):
    with pytest.raises(ValueError) as error:
        Scenario(**fields)
    assert str(error.value) == message


@pytest.fixture(scope="module")
def new_profiles_table():
    return scenario_geometry(Scenario(), 0.46)


def test_flange_limits_are_the_last_shifts_before_the_flange_carries(new_profiles_table):
    table = new_profiles_table
    low, high = flange_limits_mm(table, 0.6)
    # S1002 on UIC60 1:40 at 1435 mm gauge and 1360 mm back to back is
    # symmetric: the same flangeway clearance each way.
    assert low == -high and 5.5 < high < 7.0
    shifts = table.shifts_mm
    left, right = _carrying(table.values, 0, _ANGLE), _carrying(table.values, 1, _ANGLE)
    k = int(np.argmin(np.abs(shifts - high)))
    assert np.all(left[(shifts >= 0) & (shifts <= high)] < 0.6)
    assert np.all(right[(shifts <= 0) & (shifts >= low)] < 0.6)
    assert left[k] < 0.6 <= left[k + 1]
    k = int(np.argmin(np.abs(shifts - low)))
    assert right[k] < 0.6 <= right[k - 1]


@pytest.fixture(scope="module")
def r800():
    scenario = Scenario(vehicle="passenger", radius_m=800.0, cant_mm=80.0, speed_kmh=100.0)
    geometry = scenario_geometry(scenario, 0.46)
    parameters = scenario_curving_parameters(scenario, ModelAssumptions())
    X, points, _, worst = solve_curving(parameters, geometry)
    assert worst < 1e-4
    return parameters, geometry, X, points


@pytest.mark.parametrize("resteer", [False, True])
def test_zero_offset_is_the_equilibrium(r800, resteer):
    parameters, geometry, X, points = r800
    table = geometry_table(geometry)
    node_points = np.zeros_like(points)
    unknowns, steps = offset_unknowns(resteer)
    state, worst = offset_state(X, X, 0.0, -6.2e-3, 6.2e-3, parameters, table,
                                contact_work(20, 20), node_points,
                                np.full((unknowns.size,) * 2, np.nan), unknowns, steps)
    np.testing.assert_array_equal(state, X)
    assert worst < OFFSET_TOLERANCE
    np.testing.assert_allclose(node_points, points, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("resteer", [False, True])
@pytest.mark.parametrize("offset_mm", [-3.0, -1.0, 0.5, 4.0])
def test_offset_states_balance_what_they_solve_and_stop_at_the_flange(r800, offset_mm, resteer):
    """Held: the yaws stay the equilibrium's and the torques balance; re-steered: the
    yaw moments balance too."""
    parameters, geometry, X, points = r800
    table = geometry_table(geometry)
    work = contact_work(20, 20)
    node_points = np.zeros_like(points)
    unknowns, steps = offset_unknowns(resteer)
    jacobian = np.full((unknowns.size,) * 2, np.nan)
    state, worst = offset_state(X, X, offset_mm * 1e-3, -6.2e-3, 6.2e-3, parameters, table,
                                work, node_points, jacobian, unknowns, steps)
    assert worst < OFFSET_TOLERANCE and np.isfinite(jacobian).all()
    for i in (0, 3):
        assert state[i] == pytest.approx(min(max(X[i] + offset_mm * 1e-3, -6.2e-3), 6.2e-3),
                                         abs=1e-15)
    R = np.empty(6)
    residual(state, parameters, table, work, node_points, R)
    assert max(abs(R[2]), abs(R[5])) < OFFSET_TOLERANCE
    if resteer:
        assert max(abs(R[1]), abs(R[4])) < OFFSET_TOLERANCE
    else:
        assert state[1] == X[1] and state[4] == X[4]
    # The released lateral balance: moving outwards needs an outward push of the track.
    assert np.sign(R[0]) == -np.sign(offset_mm) or abs(R[0]) < 1e-3


def test_a_neighbours_jacobian_leads_to_the_same_offset_state(r800):
    """Outwards from 1 mm to 2 mm: started from the 1 mm state and its Jacobian, or afresh."""
    parameters, geometry, X, points = r800
    table = geometry_table(geometry)
    work = contact_work(20, 20)
    node_points = np.zeros_like(points)
    unknowns, steps = offset_unknowns(True)
    inner_jacobian = np.full((4, 4), np.nan)
    inner, _ = offset_state(X, X, 1e-3, -6.2e-3, 6.2e-3, parameters, table, work, node_points,
                            inner_jacobian, unknowns, steps)
    carried, worst = offset_state(X, inner, 2e-3, -6.2e-3, 6.2e-3, parameters, table, work,
                                  node_points, inner_jacobian, unknowns, steps)
    fresh_jacobian = np.full((4, 4), np.nan)
    fresh, fresh_worst = offset_state(X, inner, 2e-3, -6.2e-3, 6.2e-3, parameters, table, work,
                                      node_points, fresh_jacobian, unknowns, steps)
    assert max(worst, fresh_worst) < OFFSET_TOLERANCE
    # Yaw [rad] and spin [-] of both wheelsets agree within what two states whose scaled
    # residuals are each below the tolerance can differ by, to first order:
    # |J^-1| (2 tolerance) per unknown, J the Jacobian of the scaled balances.
    bound = np.abs(np.linalg.inv(fresh_jacobian)) @ np.full(4, 2 * OFFSET_TOLERANCE)
    assert np.all(np.abs(carried - fresh)[unknowns] <= 1.5 * bound)
    np.testing.assert_array_equal(carried[[0, 3]], fresh[[0, 3]])


def test_past_the_end_of_the_equilibriums_branch_the_wheelsets_turn_past_radial():
    """A soft heavy-haul bogie near flange contact in R 345 m (a default-space scenario).

    Where the bogie re-steers at every offset (``scatter_resteers = 1``), its
    offset states on the branch through the equilibrium end within a tenth
    of a millimetre outwards: Newton's method from the equilibrium stalls on
    a residual of 0.08 at every positive offset node.  The balances
    have a root there with both wheelsets turned past radial (negative yaw,
    the flange pointing away from the high rail); :func:`solve_offset_state`
    finds it, and the scenario converges at every node, as it does with the
    yaws held (the default).
    """
    scenario = Scenario(vehicle="heavy_haul", axle_load_kN=247.0, radius_m=345.0,
                        speed_kmh=52.0, kx_MN_per_m=1.56, ky_MN_per_m=0.42, cant_mm=82.0,
                        friction=0.6, hardness_HB=371.0, rail_wear_mm=5.4)
    geometry = scenario_geometry(scenario, preset(scenario.vehicle).wheel_radius_m)
    resteering = ModelAssumptions(scatter_resteers=1.0)
    parameters = scenario_curving_parameters(scenario, resteering)
    X, points, _, worst = solve_curving(parameters, geometry)
    assert worst < 1e-4 and abs(X[1]) < 1e-3
    low, high = flange_limits_mm(geometry, ModelAssumptions().flange_angle_rad)
    table, work = geometry_table(geometry), contact_work(20, 20)
    R = np.empty(6)
    unknowns, steps = offset_unknowns(True)
    for offset_m in (0.25e-3, 0.5e-3, 1e-3):
        node_points = np.zeros_like(points)
        _, stalled = offset_state(X, X, offset_m, low * 1e-3, high * 1e-3, parameters, table,
                                  work, node_points, np.full((4, 4), np.nan), unknowns, steps)
        assert stalled > 0.02   # 0.046 at 0.25 mm on the shipped run-in table
        state, worst = solve_offset_state(X, X, offset_m, low * 1e-3, high * 1e-3, parameters,
                                          table, work, node_points, np.full((4, 4), np.nan),
                                          resteer=True)
        assert worst < OFFSET_TOLERANCE
        residual(state, parameters, table, work, node_points, R)
        assert max(abs(R[1]), abs(R[2]), abs(R[4]), abs(R[5])) == pytest.approx(worst)
        assert state[0] == pytest.approx(X[0] + offset_m, abs=1e-15)
        assert state[1] < -10e-3 and state[4] < -10e-3
    for assumptions in (resteering, ModelAssumptions()):
        result = simulate(scenario, assumptions=assumptions)
        assert result.converged and all(node["converged"] for node in result.node_records)


def test_held_offsets_give_the_time_domain_tiers_t_gamma():
    """A freight wagon in R2500 (QN1, 70 mm of deficiency, one new S1002): the
    quasi-static scatter's T-gamma against the time-domain tier's on the same rails.

    Re-steered at every offset, the stiff bogie yaws as a whole at its tread-side
    offsets (3.4 mrad at -1.3 mm) and the leading wheelset's T-gamma is about three
    times the tier's; with the yaws held at the equilibrium's, as the tier's mean
    angle of attack at a given shift stays (``benchmarks/bench_offset_yaw.py``), it
    lies within 25 % of it on both rails.
    """
    track = Track.curve(2500.0, 80.0, curve_m=300.0, track_quality="QN1", seed=1)
    result = run("freight", track, 160.0, rail_state="run_in", output_step_m=0.5)
    start, end = [s[1:] for s in result.track.sections if s[0] == "curve"][0]
    wheels = result.wheels
    leading = wheels[(wheels.wheelset == 1) & (wheels.s_m >= start + 30.0) & (wheels.s_m <= end)]
    dynamic = [leading.loc[leading.rail == rail, "tgamma_N"].mean() for rail in ("high", "low")]
    scenario = Scenario(vehicle="freight", radius_m=2500.0, cant_mm=80.0, speed_kmh=160.0,
                        wheel_population="single")
    for assumptions, low, high in ((ModelAssumptions(), 0.8, 1.25),
                                   (ModelAssumptions(scatter_resteers=1.0), 2.0, math.inf)):
        values = simulate(scenario, assumptions=assumptions).values
        for quasi, reference in zip((values["tgamma_N"], values["low_tgamma_N"]), dynamic):
            assert low < quasi / reference < high


def test_vanishing_scatter_gives_the_single_point_results():
    base = dict(vehicle="freight", radius_m=600.0, cant_mm=100.0, speed_kmh=80.0)
    point = simulate(Scenario(**base, track_quality="ideal")).to_dict()
    narrow = simulate(Scenario(**base, lateral_sigma_mm=1e-7)).to_dict()
    for name in ("tgamma_N", "wear_area_mm2", "di_per_axle", "low_wear_area_mm2",
                 "crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT"):
        assert narrow[name] == pytest.approx(point[name], rel=1e-4, abs=1e-15), name


@pytest.fixture(scope="module")
def tangent():
    base = dict(vehicle="passenger", radius_m=math.inf, cant_mm=0.0, speed_kmh=120.0,
                wheel_population="single", rail_state="new")
    # An explicit 4 mm of scatter: wide enough that the band's growth stands out from the
    # contact's own jumps between S1002's points (the default for QN2 is 1.57 mm).
    return (simulate(Scenario(**base, track_quality="ideal")),
            simulate(Scenario(**base, track_quality="QN2", lateral_sigma_mm=4.0)))


def test_scatter_on_tangent_track_is_symmetric_between_the_rails(tangent):
    _, scattered = tangent
    values = scattered.to_dict()
    assert scattered.converged
    for name in ("wear_area_mm2", "tgamma_N", "di_per_axle", "wear_depth_max_mm"):
        assert values[name] == pytest.approx(values["low_" + name], rel=1e-6), name
    high = scattered.wear_depth_mm["high"]
    np.testing.assert_allclose(high, scattered.wear_depth_mm["low"], rtol=0,
                               atol=1e-5 * high.max())


def test_scatter_spreads_the_running_band(tangent):
    point, scattered = tangent

    def band_mm(depth):
        worn = RAIL_GRID_MM[depth > 0.05 * depth.max()]
        return worn.max() - worn.min()

    assert band_mm(scattered.wear_depth_mm["high"]) > 1.5 * band_mm(point.wear_depth_mm["high"])
    nodes = scattered.nodes
    assert len(nodes) == 7 and nodes["weight"].sum() == pytest.approx(1.0)
    assert nodes["converged"].all()


def test_scatter_table_command_rejects_bad_workers_in_one_line(tmp_path, capsys):
    assert main(["scatter-table", "--workers", "0", "--out", str(tmp_path / "t.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("scatter table: workers must be a whole number >= 1, got 0")
    assert "\n" not in err and not (tmp_path / "t.json").exists()
