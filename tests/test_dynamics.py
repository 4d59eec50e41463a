"""The time-domain tier: balances, symmetry, the quasi-static limit, stability, irregularities."""

import contextlib
import io

import numpy as np
import pandas as pd
import pytest

import highfi
from highfi.constants import GRAVITY_M_PER_S2, TRACK_BASE_M
from highfi.dynamics import Track, dynamic_vehicle, run
from highfi.dynamics.irregularities import (IRREGULARITY_FIELDS, band_standard_deviation_mm,
                                            irregularities)
from highfi.dynamics.stability import is_stable
from highfi.geometry import contact_geometry
from highfi.profiles import standard
from highfi.vehicle import preset
from planner.cli import main


def quasi_static(vehicle, radius_m, cant_mm, speed_kmh):
    """The quasi-static tier's single-point chain on the same wheel and rail."""
    return highfi.simulate(highfi.Scenario(
        vehicle=vehicle, radius_m=radius_m, cant_mm=cant_mm, speed_kmh=speed_kmh,
        track_quality="ideal", wheel_population="single", rail_state="new")).to_dict()


@pytest.fixture(scope="module")
def curve_run():
    """Passenger traffic through R600 (cant 100 mm, 95 km/h) without irregularities."""
    return run("passenger", Track.curve(600.0, 100.0, curve_m=200.0, tangent_m=20.0), 95.0)


def test_perfect_tangent_at_low_speed_carries_no_lateral_force():
    result = run("passenger", Track.tangent(60.0), 40.0)
    assert result.converged
    wheels = result.wheels
    assert wheels["lateral_shift_mm"].abs().max() < 1e-9
    lateral = wheels.groupby(["time_s", "wheelset"])["lateral_force_kN"].apply(
        lambda f: f.iloc[0] - f.iloc[1])  # high (left) minus low (right): the net on the track
    assert lateral.abs().max() < 1e-9


def test_steady_curve_balances_the_unbalanced_lateral_acceleration(curve_run):
    """In the circular curve the rails carry the whole vehicle's mass times
    V^2/R - g h/s: the suspension forces are internal."""
    track, v = curve_run.track, dynamic_vehicle("passenger")
    _, start, end = next(section for section in track.sections if section[0] == "curve")
    wheels = curve_run.wheels
    # Every wheelset in the circular curve at the same instant, the car body's
    # entry transient over.
    times = wheels.groupby("time_s")["s_m"].agg(["min", "max"])
    inside = times[(times["min"] > end - 60.0) & (times["max"] < end)].index
    assert len(inside) > 5
    on_track = wheels[wheels["time_s"].isin(inside)]
    sign = np.where(on_track["rail"] == "high", 1.0, -1.0)
    total = (on_track["lateral_force_kN"] * sign).groupby(on_track["time_s"]).sum() * 1e3
    mass = v.body_mass_kg + 2 * v.bogie.frame_mass_kg + 4 * v.bogie.wheelset_mass_kg
    speed = 95.0 / 3.6
    acceleration = speed ** 2 / 600.0 - GRAVITY_M_PER_S2 * 0.1 / TRACK_BASE_M
    assert total.to_numpy() == pytest.approx(mass * acceleration, rel=0.01)


@pytest.mark.parametrize("vehicle, radius_m, cant_mm, speed_kmh",
                         [("passenger", 600.0, 100.0, 95.0), ("freight", 600.0, 100.0, 80.0)])
def test_steady_curve_is_the_quasi_static_equilibrium(vehicle, radius_m, cant_mm, speed_kmh):
    """Without the secondary yaw stiffness (which the quasi-static bogie does not
    have) the circular curve's steady state is the quasi-static tier's: angle of
    attack, T-gamma and Y/Q (or 0.002 of it) of the leading high-rail wheel within
    2 %, and the rails' damage rates per MGT within 3 % (1.5 % measured)."""
    body = dynamic_vehicle(vehicle).replace(secondary_yaw_Nm_per_rad=0.0)
    result = run(body, Track.curve(radius_m, cant_mm, curve_m=80.0, tangent_m=20.0), speed_kmh)
    static = quasi_static(vehicle, radius_m, cant_mm, speed_kmh)
    steady = result.section("curve")
    assert steady["angle_of_attack_mrad"] == pytest.approx(static["angle_of_attack_mrad"],
                                                           rel=0.02)
    assert steady["tgamma_N"] == pytest.approx(static["tgamma_N"], rel=0.02)
    assert steady["y_over_q"] == pytest.approx(static["y_over_q"], rel=0.02, abs=0.002)
    assert steady["lateral_shift_mm"] == pytest.approx(static["lateral_shift_mm"], abs=0.1)
    # The damage of the curve's traffic, reduced as the quasi-static tier reduces its own.
    rates = result.rates.set_index("section").loc["curve"]
    for name in ("natural_wear_mm_per_MGT", "crack_growth_mm_per_MGT", "wear_area_mm2_per_MGT",
                 "di_per_MGT", "low_natural_wear_mm_per_MGT", "low_wear_area_mm2_per_MGT"):
        assert rates[name] == pytest.approx(static[name], rel=0.03), name


def test_full_vehicle_in_the_curve_within_ten_percent_of_the_quasi_static_tier(curve_run):
    """The whole vehicle, its secondary yaw stiffness resisting the bogies' turn
    into the curve: within 10 % on angle of attack and T-gamma (README)."""
    static = quasi_static("passenger", 600.0, 100.0, 95.0)
    steady = curve_run.section("curve")
    assert steady["angle_of_attack_mrad"] == pytest.approx(static["angle_of_attack_mrad"],
                                                           rel=0.10)
    assert steady["tgamma_N"] == pytest.approx(static["tgamma_N"], rel=0.10)
    assert steady["tgamma_N"] > static["tgamma_N"]


def test_transitions_have_their_own_damage(curve_run):
    """T-gamma climbs through the entry clothoid: between the tangent's and the curve's,
    and so do the rates of the transition's traffic."""
    tangent, entry, curve = (curve_run.section(name)["tgamma_N"]
                             for name in ("tangent in", "transition in", "curve"))
    assert tangent < entry < curve
    assert curve_run.section("transition in")["tgamma_max_N"] <= 1.05 * curve
    wear = curve_run.rates.set_index("section")["wear_area_mm2_per_MGT"]
    assert wear["tangent in"] < wear["transition in"] < wear["curve"]
    assert list(curve_run.rates["section"]) == [name for name, _, _ in curve_run.track.sections]


def test_mirrored_track_gives_mirrored_results(tmp_path):
    """Straight track with irregularities, and the same track mirrored (alignment
    and cross-level negated): shifts change sign (within 1e-4 mm), the rails swap
    (T-gamma within 2 %, where the contact moves between two points)."""
    s = np.arange(0.0, 150.0, 0.25)
    irr = irregularities("QN3", s, seed=4)
    frames = {}
    for name, sign in (("as_is", 1.0), ("mirrored", -1.0)):
        frame = pd.DataFrame({"s_m": s, "alignment_mm": sign * irr["alignment_m"] * 1e3,
                              "cross_level_mm": sign * irr["cross_level_m"] * 1e3,
                              "gauge_mm": irr["gauge_m"] * 1e3})
        frame.to_csv(tmp_path / f"{name}.csv", index=False)
        frames[name] = run("commuter", Track.from_csv(tmp_path / f"{name}.csv"), 80.0).wheels
    a, b = frames["as_is"], frames["mirrored"]
    assert a["lateral_shift_mm"].abs().max() > 0.5
    high_a, low_b = a[a["rail"] == "high"], b[b["rail"] == "low"]
    assert low_b["lateral_shift_mm"].to_numpy() == pytest.approx(
        -high_a["lateral_shift_mm"].to_numpy(), abs=1e-4)
    assert low_b["tgamma_N"].to_numpy() == pytest.approx(high_a["tgamma_N"].to_numpy(),
                                                         rel=0.02, abs=0.01)


def test_hunting_above_the_critical_speed_only():
    """The passenger vehicle on new profiles: a 3 mm disturbance dies out at
    120 km/h and grows into a limit cycle at 300 km/h (its critical speed is
    175 km/h, benchmarks/bench_dynamics.py)."""
    stable, amplitude = is_stable("passenger", 120.0)
    assert stable and amplitude < 0.01
    stable, amplitude = is_stable("passenger", 300.0)
    assert not stable and amplitude > 2.0


def test_a_softly_guided_wheelset_oscillates_at_klingels_kinematic_wavelength():
    """Klingel's kinematic oscillation of a wheelset on tangent track,
    ``L = 2 pi sqrt(r0 b0 / lambda)`` (J. Klingel, "Über den Lauf der
    Eisenbahnwagen auf gerader Bahn", Organ für die Fortschritte des
    Eisenbahnwesens 38, 1883, 113-123; A. H. Wickens, *Fundamentals of rail
    vehicle dynamics*, Swets & Zeitlinger, 2003, ch. 2), with ``b0`` half the
    track base and the equivalent conicity of new
    S1002 on UIC60 1:40 at each half-wave's amplitude (EN 15302 harmonic
    linearisation of the contact table's rolling-radius difference): the
    passenger vehicle with its primary suspension softened to 0.3 MN/m at 20
    km/h, from 3 mm.  Measured: within 0.5 % from 3 to 1.9 mm (1-4 % at 1 mm,
    where the conicity changes fastest with amplitude)."""
    geometry = contact_geometry(standard("S1002"), standard("UIC60"),
                                shifts_mm=np.arange(-5.0, 5.001, 0.05))
    vehicle = preset("passenger")
    b0 = 0.5 * TRACK_BASE_M
    result = run("passenger", Track.tangent(50.0), 20.0, initial_shift_mm=3.0,
                 output_step_m=0.02, kx_MN_per_m=0.3, ky_MN_per_m=0.3)
    s = result.states["s_m"].to_numpy()
    y = result.states["wheelset1_shift_mm"].to_numpy()
    k = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    crossings = s[k] - y[k] * (s[k + 1] - s[k]) / (y[k + 1] - y[k])
    assert len(crossings) >= 4
    for start, end in zip(crossings[:3], crossings[1:4]):
        peak = np.abs(y[(s >= start) & (s <= end)]).max()
        conicity = geometry.equivalent_conicity(peak)
        klingel = np.pi * np.sqrt(vehicle.wheel_radius_m * b0 / conicity)
        assert end - start == pytest.approx(klingel, rel=0.01)


def test_irregularity_classes_rise_and_realise_their_spectrum():
    sds = [band_standard_deviation_mm(q) for q in ("QN1", "QN2", "QN3")]
    assert sds[0] < sds[1] < sds[2]
    assert band_standard_deviation_mm("ideal") == 0.0
    s = np.arange(0.0, 5000.0, 0.25)
    one = irregularities("QN2", s, seed=7, min_wavelength_m=3.0, max_wavelength_m=25.0)
    assert one["alignment_m"].std() * 1e3 == pytest.approx(sds[1], rel=0.15)
    again = irregularities("QN2", s[:100], seed=7, min_wavelength_m=3.0, max_wavelength_m=25.0)
    assert np.array_equal(again["alignment_m"], one["alignment_m"][:100])
    assert set(irregularities("ideal", s[:10])) == set(IRREGULARITY_FIELDS)


def test_contact_scatter_from_irregularities_rises_with_the_class():
    """On straight track the wheelset's shift to the rails spreads more on worse track."""
    spread = []
    for quality in ("QN1", "QN3"):
        result = run("passenger", Track.tangent(300.0, quality, seed=2), 120.0)
        spread.append(result.section("tangent out")["shift_to_rail_std_mm"])
    assert 0.0 < spread[0] < spread[1]


@pytest.mark.parametrize("call, message", [
    (lambda: run("passenger", Track.tangent(100.0), 500.0), "speed_kmh must lie in"),
    (lambda: run("passenger", "R600", 80.0), "track must be a Track"),
    (lambda: run("passenger", Track.tangent(100.0), 80.0, track_quality="QN1"),
     "come from the track"),
    (lambda: run("tram", Track.tangent(100.0), 80.0), "unknown vehicle preset 'tram'"),
    (lambda: Track.curve(600.0, 100.0, curve_m=-5.0), "curve_m must be >= 0"),
    (lambda: Track.curve(20.0, 100.0), "radius_m must be >= 50 m"),
    (lambda: Track.tangent(10.0), "at least 50 m of track"),
])
def test_bad_inputs_get_one_line_errors(call, message):
    with pytest.raises(ValueError, match=message) as error:
        call()
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("content, message", [
    ("x_m,alignment_mm\n0,1\n1,2\n", "needs a column s_m"),
    ("s_m,alignment_mm\n0,1\n0,2\n", "s_m must increase"),
    ("s_m,wobble_mm\n0,1\n1,2\n", "unknown columns wobble_mm"),
    ("s_m,alignment_mm\n0,1\n1,abc\n", "finite number"),
])
def test_bad_track_files_get_one_line_errors(tmp_path, content, message):
    path = tmp_path / "track.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        Track.from_csv(path)


def test_cli_writes_the_run_and_its_figure(tmp_path):
    out = tmp_path / "run"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main(["dynamics", "--radius-m", "800", "--cant-mm", "100", "--speed-kmh", "100",
                       "--curve-m", "60", "--tangent-m", "20", "--track-quality", "QN2",
                       "--out", str(out)])
    assert status == 0
    wheels = pd.read_csv(out / "wheels.csv")
    assert {"s_m", "tgamma_N", "y_over_q", "wear_area_mm2", "rail_contact_y_mm"} <= set(
        wheels.columns)
    sections = pd.read_csv(out / "sections.csv")
    assert list(sections["section"].unique()) == ["tangent in", "transition in", "curve",
                                                   "transition out", "tangent out"]
    assert pd.read_csv(out / "states.csv").shape[1] == 2 + 15 + 4
    rates = pd.read_csv(out / "rates.csv")
    assert {"natural_wear_mm_per_MGT", "low_crack_growth_mm_per_MGT"} <= set(rates.columns)
    assert (out / "dynamics.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = printed.getvalue()
    assert "x real time" in text and "transition in" in text
    assert main(["dynamics", "--speed-kmh", "0", "--out", str(out)]) == 2
    assert main(["dynamics", "--radius-m", "800"]) == 2


def test_circular_curve_without_irregularities_is_steady(curve_run):
    """Once the entry transient has died out, every metre of the circular curve
    gives the same contact: T-gamma and worn area within 1 % of their mean."""
    wheels = curve_run.wheels
    assert curve_run.converged
    assert np.isfinite(wheels[["tgamma_N", "wear_area_mm2", "y_over_q"]].to_numpy()).all()
    _, start, end = next(section for section in curve_run.track.sections
                         if section[0] == "curve")
    leading = wheels[(wheels["wheelset"] == 1) & (wheels["rail"] == "high")
                     & (wheels["s_m"] > start + 30.0) & (wheels["s_m"] < end)]
    for name in ("tgamma_N", "wear_area_mm2"):
        values = leading[name].to_numpy()
        assert values.min() > 0.0
        assert np.ptp(values) < 0.01 * values.mean()
