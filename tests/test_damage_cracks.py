"""Crack geometry, wear truncation, severity, fatigue growth and the growth table."""

import json
import math

import numpy as np
import pytest

from highfi.damage import (DamageParameters, GrowthTable, crack_depth_mm,
                           crack_surface_length_mm, energy_index_N, fatigue_crack_growth_mm,
                           load_growth_table, net_crack_growth, severity_category,
                           shear_yield_Pa, stress_index_Pa, table_crack_growth_mm,
                           wear_to_remove_crack_mm)
from highfi.fastsim import fastsim


# --- geometry -------------------------------------------------------------

def test_removing_a_2mm_crack_at_20_degrees_takes_0p68mm():
    assert round(wear_to_remove_crack_mm(2.0, 20.0), 2) == 0.68
    assert wear_to_remove_crack_mm(2.0, 20.0) == pytest.approx(2.0 * math.sin(math.radians(20)))
    # At the default angle: within the 15 to 30 degrees cracks grow at (Magel 2011).
    removal = wear_to_remove_crack_mm(2.0)
    assert 2.0 * math.sin(math.radians(15)) <= removal <= 2.0 * math.sin(math.radians(30))
    assert wear_to_remove_crack_mm(2.0, 90.0) == pytest.approx(2.0)


def test_surface_length_inverts_depth():
    lengths = np.array([0.5, 2.0, 12.0])
    depth = crack_depth_mm(lengths, 25.0)
    np.testing.assert_allclose(crack_surface_length_mm(depth, 25.0), lengths)
    params = DamageParameters(crack_angle_deg=30.0)
    assert crack_surface_length_mm(1.0, params=params) == pytest.approx(2.0)


def test_wear_truncates_crack_growth():
    angle = 20.0
    s = math.sin(math.radians(angle))
    assert net_crack_growth(1e-5, 1e-6, angle) == pytest.approx(1e-5 - 1e-6 / s)
    # Wear that removes exactly the crack's depth growth stops it.
    assert net_crack_growth(1e-5, 1e-5 * s, angle) == pytest.approx(0.0, abs=1e-20)
    assert net_crack_growth(1e-6, 1e-6, angle) < 0


def test_severity_categories_at_their_limits():
    lengths = [0.0, 9.99, 10.0, 19.99, 20.0, 29.99, 30.0, 80.0]
    expected = ["light", "light", "moderate", "moderate", "heavy", "heavy", "severe", "severe"]
    assert list(severity_category(lengths)) == expected
    assert severity_category(25.0) == "heavy"


# --- fatigue model --------------------------------------------------------

def test_fatigue_growth_law():
    params = DamageParameters(fatigue_alpha_si=1e8, fatigue_beta_si=3.0)
    assert fatigue_crack_growth_mm(100e6, "SI", params) == pytest.approx(100.0 ** 3 / 1e8)
    assert fatigue_crack_growth_mm(0.0) == 0.0
    assert fatigue_crack_growth_mm(50.0, "EI") == pytest.approx(50.0 ** 0.528 / 1.09e6)


def test_default_stress_index_growth_is_of_order_1e7_to_1e5_mm_per_passage():
    rates = fatigue_crack_growth_mm(np.array([50e6, 200e6, 400e6]), "SI")
    assert np.all((rates > 5e-8) & (rates < 1e-5))
    assert np.all(np.diff(rates) > 0)


def test_energy_index_threshold():
    np.testing.assert_allclose(energy_index_N([0.0, 15.0, 40.0]), [0.0, 0.0, 25.0])


def test_stress_index_from_the_fastsim_field():
    r = fastsim(6e-3, 4e-3, 1e5, 0.3, 2e-3, 1e-3, 0.0, nx=20, ny=20)
    k = 310e6
    tau = np.hypot(r.px, r.py).max()
    assert stress_index_Pa(r, k) == pytest.approx(tau - 0.6 * k)
    assert stress_index_Pa(r, hardness_HB=260) == pytest.approx(tau - 0.6 * shear_yield_Pa(260))
    assert stress_index_Pa(r, 2 * tau) == 0.0
    rolling = fastsim(6e-3, 4e-3, 1e5, 0.3, 0.0, 0.0, 0.0, nx=20, ny=20)
    assert stress_index_Pa(rolling, k) == 0.0


# --- growth table ---------------------------------------------------------

def test_shipped_growth_table_entry():
    table = load_growth_table()
    entry = table.nearest(0.2, 0.1)
    assert (entry.traction_coefficient, entry.creepage_percent, entry.a_min_mm) == (0.2, 0.1, 0.26)
    assert entry.coefficients == (7.53e-6, -3.05e-4, 2.28e-3, 2.49e-2, 3.10e-2)
    a = 1.5
    nm = 7.53e-6 * a**4 - 3.05e-4 * a**3 + 2.28e-3 * a**2 + 2.49e-2 * a + 3.10e-2
    assert table_crack_growth_mm(a, 0.2, 0.1) == pytest.approx(nm * 1e-6)
    # Shallower than a_min the crack does not grow.
    np.testing.assert_array_equal(table_crack_growth_mm([0.0, 0.25], 0.2, 0.1), [0.0, 0.0])
    assert table_crack_growth_mm(0.26, 0.2, 0.1) > 0


def test_user_entries_from_csv_and_json_and_nearest_choice(tmp_path):
    csv_file = tmp_path / "extra.csv"
    csv_file.write_text("traction_coefficient,creepage_percent,a_min_mm,p4,p3,p2,p1,p0\n"
                        "0.4,0.5,0.1,0,0,0,0,2.0\n")
    json_file = tmp_path / "extra.json"
    json_file.write_text(json.dumps([{"traction_coefficient": 0.3, "creepage_percent": 1.0,
                                      "a_min_mm": 0.2, "p4": 0, "p3": 0, "p2": 0, "p1": 1.0,
                                      "p0": 0}]))
    table = load_growth_table(csv_file).with_entries_from(json_file)
    assert len(table.entries) == 3
    assert table.nearest(0.38, 0.45).creepage_percent == 0.5
    assert table.nearest(0.3, 0.9).creepage_percent == 1.0
    assert table.nearest(0.21, 0.12).traction_coefficient == 0.2
    assert table_crack_growth_mm(0.3, 0.4, 0.6, table) == pytest.approx(2.0e-6)
    assert table_crack_growth_mm(2.0, 0.3, 1.0, table) == pytest.approx(2.0e-6)


def test_user_entry_replaces_an_entry_with_the_same_condition(tmp_path):
    path = tmp_path / "override.json"
    path.write_text(json.dumps({"entries": [{"traction_coefficient": 0.2,
                                             "creepage_percent": 0.1, "a_min_mm": 0.5,
                                             "p4": 0, "p3": 0, "p2": 0, "p1": 0, "p0": 1.0}]}))
    table = load_growth_table(path)
    assert len(table.entries) == 1 and table.entries[0].a_min_mm == 0.5


@pytest.mark.parametrize("content, name", [
    ("traction_coefficient,creepage_percent,a_min_mm,p4,p3,p2,p1\n0.2,0.1,0.2,0,0,0,0\n", "p0"),
    ("traction_coefficient,creepage_percent,a_min_mm,p4,p3,p2,p1,p0\n1.5,0.1,0.2,0,0,0,0,1\n",
     "traction_coefficient"),
    ("traction_coefficient,creepage_percent,a_min_mm,p4,p3,p2,p1,p0\n0.2,0.1,x,0,0,0,0,1\n",
     "a_min_mm"),
    ("traction_coefficient,creepage_percent,a_min_mm,p4,p3,p2,p1,p0\n0.2,0.1,0.2,0,0,0,0,1\n"
     "0.2,0.1,0.3,0,0,0,0,1\n", "twice"),
])
def test_bad_growth_table_files_give_one_line_errors(tmp_path, content, name):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError) as info:
        load_growth_table(path)
    assert name in str(info.value) and "\n" not in str(info.value)


def test_empty_growth_table_is_rejected_at_query(tmp_path):
    path = tmp_path / "empty.json"
    path.write_text("[]")
    with pytest.raises(ValueError, match="no entries"):
        GrowthTable.from_file(path).nearest(0.2, 0.1)


@pytest.mark.parametrize("call, name", [
    (lambda: wear_to_remove_crack_mm(-1.0, 20.0), "length_mm"),
    (lambda: wear_to_remove_crack_mm(2.0, 0.0), "angle_deg"),
    (lambda: wear_to_remove_crack_mm(2.0, 120.0), "angle_deg"),
    (lambda: crack_surface_length_mm(float("nan"), 20.0), "depth_mm"),
    (lambda: net_crack_growth(-1.0, 0.0), "crack_growth"),
    (lambda: severity_category(-3.0), "surface_length_mm"),
    (lambda: fatigue_crack_growth_mm(1e6, "XI"), "kind"),
    (lambda: fatigue_crack_growth_mm(-1e6), "index"),
    (lambda: table_crack_growth_mm(-0.1, 0.2, 0.1), "depth_mm"),
    (lambda: table_crack_growth_mm(1.0, 2.0, 0.1), "traction_coefficient"),
    (lambda: load_growth_table("/nonexistent/table.csv"), "not found"),
])
def test_bad_inputs_give_one_line_errors(call, name):
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    assert name in message and "\n" not in message
