"""The curving model apart from its solver: named parameters, the residual, the driver."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba.core.caching import NullCache
from numba.core.registry import CPUDispatcher

import highfi.curving.model as model
import highfi.curving.solver as solver
from highfi.assumptions import ModelAssumptions
from highfi.curving import (CONVERGED_RESIDUAL, POINT_FIELDS, CurvingParameters, contact_work,
                            curving_parameters, equilibrium, geometry_table, initial_state,
                            residual, solve_curving)
from highfi.curving_inputs import scenario_curving_parameters
from highfi.geometry import FIELDS
from highfi.scenario import Scenario
from highfi.scenario_geometry import scenario_geometry
from highfi.vehicle import preset
from highfi.wheel_population import wheel_states


@pytest.fixture(scope="module")
def curve():
    """A passenger bogie in a 600 m curve: parameters and contact table."""
    scenario = Scenario(radius_m=600.0, speed_kmh=80.0, cant_mm=60.0)
    geometry = scenario_geometry(scenario, preset(scenario.vehicle).wheel_radius_m)
    return scenario_curving_parameters(scenario, ModelAssumptions()), geometry


def test_parameters_are_named_floats():
    values = dict.fromkeys(CurvingParameters._fields, 1)
    P = curving_parameters(values)
    assert all(type(value) is float for value in P)
    with pytest.raises(ValueError, match=r"missing \['nu'\], unknown \['speed'\]"):
        curving_parameters({**{k: 1.0 for k in values if k != "nu"}, "speed": 1.0})


def test_kernels_are_compiled_and_cached():
    kernels = [f for module in (model, solver) for f in vars(module).values()
               if isinstance(f, CPUDispatcher)]
    assert {"residual", "wheel_contact_forces", "levenberg_marquardt", "jacobian"} <= {
        f.__name__ for f in kernels}
    assert all(not isinstance(f._cache, NullCache) for f in kernels)


def test_solution_zeroes_the_residual_and_reports_its_points(curve):
    P, geometry = curve
    X, points, iterations, worst = solve_curving(P, geometry)
    assert worst < 1e-7 and iterations > 0
    R = np.empty(6)
    again = np.zeros_like(points)
    residual(X, P, geometry_table(geometry), contact_work(20, 20), again, R)
    assert np.max(np.abs(R)) == worst
    np.testing.assert_array_equal(again, points)
    assert points.shape == (2, 2, 2, len(POINT_FIELDS))
    # The leading wheelset runs outwards with a positive angle of attack.
    assert X[0] > 0 and X[1] > 0


def test_driver_restarts_then_continues_in_plain_python(curve):
    """A local solver that never converges sees every start and every path step."""
    P, geometry = curve
    P = P._replace(kx_N_per_m=40e6, ky_N_per_m=20e6)
    calls = []

    def never(X, P_step, table, work, points, max_iterations):
        calls.append((X.copy(), P_step, max_iterations))
        return 1, 1.0

    X, iterations, worst = equilibrium(initial_state(P), P, geometry_table(geometry),
                                       contact_work(4, 4), np.zeros((2, 2, 2, 16)), never)
    assert worst == 1.0 and iterations == len(calls) == 1 + 9 + 3 * 9
    starts = [x for x, _, _ in calls[1:10]]
    assert sorted({round(x[0], 6) for x in starts}) == [0.0, 0.003, 0.006]
    assert sorted({round(x[3], 6) for x in starts}) == [-0.004, 0.0, 0.004]
    straight, curved = calls[10][1], calls[18][1]
    assert straight.curvature_per_m == 0.0 and straight.torque_leading_Nm == 0.0
    assert curved == P
    # Stiffness path: capped at 10 MN/m from straight track, then geometric to P.
    easy = [p for _, p, _ in calls[19:28]]
    assert easy[0].curvature_per_m == 0.0 and easy[-1].kx_N_per_m == 10e6
    stiff = [p.kx_N_per_m for _, p, _ in calls[28:]]
    assert stiff[0] == 10e6 and stiff[-1] == P.kx_N_per_m
    assert stiff[4] == pytest.approx(math.sqrt(10e6 * 40e6))


def test_second_local_solver_takes_over_where_the_first_fails(curve, monkeypatch):
    P, geometry = curve
    seen = []

    def fails(X, P_step, table, work, points, max_iterations):
        seen.append(max_iterations)
        points[:] = np.nan
        return 1, 0.5

    monkeypatch.setattr(solver, "LOCAL_SOLVERS", (fails, solver.levenberg_marquardt))
    X, points, iterations, worst = solve_curving(P, geometry)
    # The passenger bogie is stiff (31 MN/m): every start and both paths.
    assert worst < 1e-7 and iterations > len(seen) == 1 + 9 + 3 * 9
    assert np.isfinite(points).all()

    def worse(X, P_step, table, work, points, max_iterations):
        points[:] = np.nan
        return 1, 0.9

    # Neither converges: the least-squares search from the smaller residual's
    # state (the last path's start, straight track) with turned yaws finds
    # the equilibrium the local solvers found above.
    monkeypatch.setattr(solver, "LOCAL_SOLVERS", (fails, worse))
    found, points, _, worst = solve_curving(P, geometry)
    assert worst < solver.CONVERGED_RESIDUAL and np.isfinite(points).all()
    np.testing.assert_allclose(found, X, atol=1e-6)
    # Without it: that state as it stands, with its own points.
    monkeypatch.setattr(solver, "_TURNED_YAW_STEPS", ())
    X, points, _, worst = solve_curving(P, geometry)
    assert worst == 0.5
    np.testing.assert_array_equal(X, np.zeros(6))
    assert np.isfinite(points).all()


def test_turned_least_squares_finds_an_equilibrium_every_restart_missed(monkeypatch):
    """A passenger bogie soft in longitudinal shear (0.36 MN/m) in R 162 m on 6.6 mm of
    crown wear, dry at a friction of 0.17 (scenario 14156 of reference_lhs_20000), on
    new S1002, the first wheel state solved (no neighbour's equilibrium to start from).

    Both local solvers, from every start and along both paths, stop at a scaled
    residual of 0.012; the least squares, started with the wheelsets turned, finds
    the equilibrium at nearly the same leading shift (within 0.04 mm) with the
    leading wheelset yawed 4.2 mrad further.
    """
    scenario = Scenario(vehicle="passenger", axle_load_kN=227.68584162734408,
                        radius_m=162.29211165663307, speed_kmh=44.49930650473391,
                        kx_MN_per_m=0.3591382408231765, ky_MN_per_m=5.304254839942021,
                        cant_mm=21.136090303548865, friction=0.165014717753413,
                        hardness_HB=293.8146938991393, rail_wear_mm=6.592234065588105)
    wheel = wheel_states("passenger", "S1002", "fleet", None)[0]
    assert wheel.label == "design"
    P = scenario_curving_parameters(scenario, ModelAssumptions())
    geometry = scenario_geometry(scenario, preset("passenger").wheel_radius_m, wheel)
    X, points, _, worst = solve_curving(P, geometry)
    assert worst < CONVERGED_RESIDUAL
    R = np.empty(6)
    model.residual(X, P, geometry_table(geometry), contact_work(20, 20), points, R)
    assert np.max(np.abs(R)) == pytest.approx(worst, rel=1e-6, abs=1e-12)
    monkeypatch.setattr(solver, "_TURNED_YAW_STEPS", ())
    stuck, _, _, stuck_worst = solve_curving(P, geometry)
    assert stuck_worst > 20 * CONVERGED_RESIDUAL
    assert abs(X[0] - stuck[0]) < 0.05e-3 and 1e-3 < abs(X[1] - stuck[1]) < 10e-3


def test_a_wheel_state_starts_from_its_neighbours_equilibria_where_its_own_starts_fail():
    """A thin-flanged heavy-haul wheel in R 219 m on 5.1 mm of crown wear, greased
    (scenario 1428 of reference_lhs_20000).

    From its own starts and paths, and the least squares after them, the Sd 28.5 mm
    state stops at a scaled residual of 0.045 after 1888 iterations; the
    equilibrium of the preset's Sd 30.5 mm state (the leading wheelset at 8.2 mm
    of shift), tried right after its first start, converges in 82 with both
    wheelsets at 10.2 mm, against the flange, before any generic restart.
    (Scenario 189, whose state stopped at 0.078 with the Numba kernels loaded from
    their cache, converged alone with freshly compiled ones: the two differ in the
    last digits.)
    """
    scenario = Scenario(vehicle="heavy_haul", axle_load_kN=128.25155281496137,
                        radius_m=218.61004304396326, speed_kmh=60.181803803071645,
                        kx_MN_per_m=0.3376565352929499, ky_MN_per_m=4.545563601040975,
                        cant_mm=60.79605533197334, friction=0.24942342588677965,
                        hardness_HB=356.8948640308489, rail_wear_mm=5.0967260948898785,
                        lubrication="greased")
    P = scenario_curving_parameters(scenario, ModelAssumptions())
    states = {w.label: w for w in wheel_states("heavy_haul", "S1002", "fleet", None)}
    radius = preset("heavy_haul").wheel_radius_m
    neighbour, _, _, neighbour_worst = solve_curving(
        P, scenario_geometry(scenario, radius, states["Sd 30.5 mm"]))
    assert neighbour_worst < CONVERGED_RESIDUAL
    geometry = scenario_geometry(scenario, radius, states["Sd 28.5 mm"])
    _, _, alone_iterations, alone = solve_curving(P, geometry)
    assert alone > 0.01
    X, points, iterations, worst = solve_curving(P, geometry, neighbour_states=[neighbour])
    assert worst < CONVERGED_RESIDUAL
    # The first start and the neighbour's alone: no restart, path or least squares.
    assert iterations < 2 * solver._MAX_ITERATIONS < alone_iterations
    R = np.empty(6)
    model.residual(X, P, geometry_table(geometry), contact_work(20, 20), points, R)
    assert np.max(np.abs(R)) == pytest.approx(worst, rel=1e-6, abs=1e-12)
    assert X[0] - neighbour[0] > 1.5e-3 and X[3] - neighbour[3] > 1.5e-3


@settings(max_examples=60, deadline=None)
@given(gap_mm=st.floats(0.0, 0.05), angles=st.tuples(st.floats(0.0, 1.2), st.floats(0.0, 1.2)),
       compliance=st.tuples(st.floats(1e-7, 1e-6), st.floats(1e-7, 1e-6)),
       shares=st.tuples(st.floats(-0.3, 0.4), st.floats(-0.3, 0.4)),
       load=st.floats(1e3, 2e5))
def test_load_sharing_solves_the_approach_and_the_vertical_balance(gap_mm, angles, compliance,
                                                                    shares, load):
    """Two points of one wheel: one common approach d, Hertz's law, the wheel load carried.

    Each point at vertical gap g and contact angle delta takes
    N = ((d - g) cos(delta) / c)^1.5, and sum N (cos(delta) + s sin(delta)) is the
    wheel's vertical load (the model's notes).
    """
    row = np.zeros((2, len(FIELDS)))
    row[:, FIELDS.index("present")] = 1.0
    row[:, FIELDS.index("gap_mm")] = 0.0, gap_mm
    row[:, FIELDS.index("contact_angle_rad")] = angles
    compliance, shares = np.array(compliance), np.array(shares)
    factor = np.cos(angles) + shares * np.sin(angles)
    loads = model.share_wheel_load(row, np.ones(2, dtype=bool), compliance, shares, load)
    assert float(np.dot(loads, factor)) == pytest.approx(load, rel=1e-12)
    loaded = loads > 0
    assert loaded[0]  # the point at zero gap always carries
    gaps = np.array([0.0, gap_mm * 1e-3])
    approach = gaps + compliance * loads ** (2 / 3) / np.cos(angles)
    if loaded.all():
        assert approach[1] == pytest.approx(approach[0], rel=1e-10)
    else:
        assert approach[0] <= gaps[1] * (1 + 1e-12)  # d short of the second point


def test_one_point_carries_the_load_over_its_vertical_factor():
    row = np.zeros((2, len(FIELDS)))
    row[0, FIELDS.index("present")] = 1.0
    row[0, FIELDS.index("contact_angle_rad")] = 0.5
    loads = model.share_wheel_load(row, np.array([True, False]), np.array([3e-7, 1.0]),
                              np.array([0.2, 0.0]), 5e4)
    assert loads[1] == 0.0
    assert loads[0] == pytest.approx(5e4 / (math.cos(0.5) + 0.2 * math.sin(0.5)), rel=1e-15)


def test_jacobian_by_pairs_of_columns_is_the_plain_forward_difference(curve):
    """Three evaluations for six columns give the column-by-column difference."""
    P, geometry = curve
    X, points, _, _ = solve_curving(P, geometry)
    X = X + np.array([2e-4, 1e-4, 1e-4, -3e-4, -1e-4, 2e-5])  # off the equilibrium
    table, work = geometry_table(geometry), contact_work(20, 20)
    scratch = np.zeros_like(points)
    R = np.empty(6)
    residual(X, P, table, work, scratch, R)
    J = np.empty((6, 6))
    solver.jacobian(X, P, table, work, scratch, R, J)
    plain = np.empty((6, 6))
    moved = np.empty(6)
    for j, step in enumerate(solver._FD_STEP):
        X_step = X.copy()
        X_step[j] += step
        residual(X_step, P, table, work, scratch, moved)
        plain[:, j] = (moved - R) / step
    np.testing.assert_allclose(J, plain, rtol=1e-6, atol=1e-6 * np.abs(plain).max())
    yaw_and_spin = np.empty((6, 6))
    solver.jacobian(X, P, table, work, scratch, R, yaw_and_spin, 1)
    np.testing.assert_array_equal(yaw_and_spin[:, [0, 3]], 0.0)
    np.testing.assert_allclose(yaw_and_spin[:, [1, 2, 4, 5]], J[:, [1, 2, 4, 5]], rtol=1e-12,
                               atol=1e-12 * np.abs(J).max())


@pytest.mark.parametrize("radius_m", [600.25, 650.25])
def test_a_thin_flange_finds_its_equilibrium_in_the_contact_jump(radius_m):
    """S1002 worn to a 31 mm flange in a passenger bogie at R 600-650 m (70 mm of
    deficiency): the leading wheel's contact jumps from the flange root to the
    flank between the grid shifts 7.6 and 7.7 mm, and the equilibrium lies in
    that jump.  It
    converges in a few tens of iterations (before the blend between the two
    grid shifts let the contact migrate along the wheel, 490 and 705
    iterations, stuck at residuals of 1.7e-2 and 2.2e-4)."""
    scenario = Scenario(vehicle="passenger", radius_m=radius_m, cant_mm=80.0,
                        speed_kmh=math.sqrt(150.0 * radius_m / 11.8), friction=0.4,
                        rail_state="new")
    wheel = next(w for w in wheel_states("passenger", "S1002", "fleet", None)
                 if w.flange_thickness_mm == 31.0)
    geometry = scenario_geometry(scenario, preset("passenger").wheel_radius_m, wheel)
    X, points, iterations, residual = solve_curving(
        scenario_curving_parameters(scenario, ModelAssumptions()), geometry)
    assert residual < CONVERGED_RESIDUAL and iterations < 60
    assert 7.6 < X[0] * 1e3 < 7.7
    angle = POINT_FIELDS.index("contact_angle_rad")
    # The leading high-rail wheel on its flange root (0.43 rad) or flank (1.22 rad).
    assert max(points[0, 0, k, angle] for k in range(2) if points[0, 0, k, 0] > 0) > 0.4
