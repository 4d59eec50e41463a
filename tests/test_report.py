"""Plan reports: the plan folder holds everything a report needs, the HTML has
every section and figure and escapes its text, the PDF is a PDF, identical runs
give identical tables, and a missing or broken plan folder ends with one line."""

import html
import json
import re
import shutil
from pathlib import Path

import pandas as pd
import pytest

from planner.cli import main
from planner.plan.outputs import CAPACITY_COLUMNS, PLAN_COLUMNS, TRAJECTORY_COLUMNS
from planner.report.html import IMAGE_PREFIX
from planner.report.sections import SECTION_TITLES

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "datasets" / "example_network.csv"
MODEL_CARD = ROOT / "planner" / "data" / "default_model" / "model.json"
START = "2025-01-01"
ODD_ID = '<b>x&"y</b>'
CURVES = 3
PLAN_FILES = ("plan.csv", "baseline.csv", "risk.csv", "trajectories.csv", "capacity.csv",
              "summary.json", "model_card.json")


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    """20 curves (40 curve-rails) of the example network; the first renamed to ODD_ID."""
    frame = pd.read_csv(EXAMPLE, dtype=str, keep_default_na=False)
    first = frame.curve_id.unique()[:20]
    frame = frame[frame.curve_id.isin(first)].copy()
    frame.loc[frame.curve_id == first[0], "curve_id"] = ODD_ID
    path = tmp_path_factory.mktemp("network") / "network.csv"
    frame.to_csv(path, index=False)
    return path


def plan_args(network, out, *extra):
    return ["plan", "--network", str(network), "--years", "2", "--start-date", START,
            "--out", str(out), *extra]


@pytest.fixture(scope="module")
def planned(network, tmp_path_factory):
    """A plan folder with its HTML and PDF report (``plan --report --pdf``)."""
    out = tmp_path_factory.mktemp("plan")
    assert main(plan_args(network, out, "--report", "--pdf", "--curves", str(CURVES))) == 0
    return out


@pytest.fixture(scope="module")
def planned_outside(network, tmp_path_factory):
    """A plan folder and report of ``network`` with one curve moved to R 120 m, below the
    default model's training domain (R 150 m)."""
    frame = pd.read_csv(network, dtype=str, keep_default_na=False)
    frame.loc[frame.curve_id == frame.curve_id.unique()[1], "radius_m"] = "120"
    path = tmp_path_factory.mktemp("outside") / "network.csv"
    frame.to_csv(path, index=False)
    out = tmp_path_factory.mktemp("plan_outside")
    assert main(plan_args(path, out, "--report", "--verify", "0", "--curves", str(CURVES))) == 0
    return out


def read_html(folder):
    return (folder / "report.html").read_text(encoding="utf-8")


def tables(text):
    return re.findall(r"<table>.*?</table>", text, flags=re.S)


def table_rows(text, caption):
    table = next(t for t in tables(text) if f"<caption>{caption}</caption>" in t)
    return re.findall(r"<tr><td>.*?</tr>", table)


def test_plan_folder_holds_everything_a_report_needs(planned):
    for name in PLAN_FILES:
        assert (planned / name).is_file(), name
    assert (planned / "model_card.json").read_bytes() == MODEL_CARD.read_bytes()
    plan = pd.read_csv(planned / "plan.csv")
    baseline = pd.read_csv(planned / "baseline.csv")
    assert list(plan.columns) == list(baseline.columns) == list(PLAN_COLUMNS)
    assert set(baseline.reason) <= {"cycle", "corrective"}
    risk = pd.read_csv(planned / "risk.csv", dtype={"curve_id": str})
    trajectories = pd.read_csv(planned / "trajectories.csv", dtype={"curve_id": str})
    capacity = pd.read_csv(planned / "capacity.csv")
    summary = json.loads((planned / "summary.json").read_text())
    assert list(trajectories.columns) == list(TRAJECTORY_COLUMNS)
    assert list(capacity.columns) == list(CAPACITY_COLUMNS)
    assert len(trajectories) == len(risk) * (summary["horizon_months"] + 1)
    assert list(capacity.month) == list(range(summary["horizon_months"]))
    assert capacity.plan_pass_km.max() == pytest.approx(summary["plan.peak_pass_km_per_month"],
                                                        abs=1e-4)
    assert capacity.baseline_pass_km.max() == pytest.approx(
        summary["baseline.peak_pass_km_per_month"], abs=1e-4)
    assert (capacity.capacity_pass_km == summary["capacity_km_per_month"]).all()
    # Grinding only ever lowers cracks; all the extra wear is what was ground.
    assert (trajectories.crack_depth_after_plan_mm
            <= trajectories.crack_depth_no_grinding_mm + 1e-4).all()
    end = trajectories[trajectories.month == summary["horizon_months"]].set_index(
        ["curve_id", "rail"])
    for label, actions in (("plan", plan), ("baseline", baseline)):
        by_rail = actions.groupby([actions.curve_id.astype(str), "rail"]).depth_mm
        ground = by_rail.sum()
        extra = (end[f"wear_{label}_mm"] - end["wear_no_grinding_mm"])
        # Each action's depth is written to 1 um (plan.csv), so a rail's sum may be off by
        # half a micrometre per action, plus the trajectories' own rounding.
        pd.testing.assert_series_equal(extra[extra > 0].sort_index(), ground.sort_index(),
                                       check_names=False,
                                       atol=5e-4 * by_rail.size().max() + 1e-4)


def test_html_has_every_section_and_figure_and_nothing_external(planned):
    text = read_html(planned)
    headings = re.findall(r"<h2>(.*?)</h2>", text)
    assert headings == [html.escape(title) for title in SECTION_TITLES]
    # Traffic mix, one per top-risk curve-rail, monthly capacity, baseline comparison.
    assert text.count(IMAGE_PREFIX) == 3 + CURVES
    assert "<script" not in text and "<link" not in text and 'src="http' not in text


def test_html_tables_show_the_plan_risk_and_every_domain_warning(planned, planned_outside):
    text = read_html(planned)
    risk = pd.read_csv(planned / "risk.csv", dtype={"curve_id": str}, keep_default_na=False)
    plan = pd.read_csv(planned / "plan.csv")
    assert len(table_rows(text, "Risk ranking")) == len(risk)  # 40 curve-rails, under 50
    assert len(table_rows(text, "Grinding plan")) == max(1, len(plan))
    if (risk.in_domain.astype(str) == "True").all():
        assert html.escape("Every curve-rail lies inside the surrogate's training domain.") \
            in text
    text = read_html(planned_outside)
    risk = pd.read_csv(planned_outside / "risk.csv", dtype={"curve_id": str},
                       keep_default_na=False)
    outside = risk[risk.in_domain.astype(str) == "False"]
    assert len(outside) > 0
    warnings = table_rows(text, "Domain warnings")
    assert len(warnings) == len(outside)
    for note in outside.domain_note:
        assert html.escape(note) in text
    assert f"{len(outside)} of {len(risk)} curve-rails lie outside" in text


def test_the_risk_ranking_reads_as_a_planner_acts(planned):
    text = read_html(planned)
    table = next(t for t in tables(text) if "<caption>Risk ranking</caption>" in t)
    header = re.findall(r"<th>(.*?)</th>", table)
    rows = [re.findall(r"<td>(.*?)</td>", row) for row in table_rows(text, "Risk ranking")]
    needed = [row[header.index("grinding needed")] for row in rows]
    assert needed == sorted(needed, key=lambda value: value != "yes") and needed[0] == "yes"
    di = [row[header.index("DI [1/MGT]")] for row in rows]
    assert all(value == "wear-dominated" or float(value) >= 0 for value in di)
    assert "never" in [row[header.index("years to crack limit")] for row in rows]


def test_html_escapes_curve_ids(planned):
    text = read_html(planned)
    assert html.escape(ODD_ID) in text
    assert ODD_ID not in text and "<b>" not in text


def test_pdf_is_written(planned):
    data = (planned / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
    assert data.count(b"/Type /Page\n") + data.count(b"/Type /Page ") >= 2 + 3 + CURVES


def test_report_command_top_rows_and_dated_folder(planned, tmp_path, capsys):
    assert main(["report", "--plan", str(planned), "--out", str(tmp_path), "--top", "5",
                 "--curves", "1", "--dated"]) == 0
    folder = tmp_path / START
    assert "report.html" in capsys.readouterr().out
    text = read_html(folder)
    assert len(table_rows(text, "Risk ranking")) == 5 and "The full table is risk.csv" in text
    assert text.count(IMAGE_PREFIX) == 3 + 1
    assert not (folder / "report.pdf").exists()


def test_identical_runs_give_identical_tables(network, planned, tmp_path):
    assert main(plan_args(network, tmp_path, "--dated", "--report", "--curves",
                          str(CURVES))) == 0
    again = tmp_path / START
    for name in PLAN_FILES:
        assert (again / name).read_bytes() == (planned / name).read_bytes(), name
    assert tables(read_html(again)) == tables(read_html(planned))
    assert read_html(again) == read_html(planned)  # figures too: PNGs carry no time stamp


@pytest.mark.parametrize("damage, reason", [
    ("absent", "does not exist or is not a folder: run magicwear plan first"),
    ("no trajectories", "lacks trajectories.csv: run magicwear plan first"),
    ("bad summary", "summary.json is not valid JSON"),
    ("old capacity", "capacity.csv lacks column(s) capacity_pass_km: run magicwear plan again"),
])
def test_missing_or_broken_plan_folder_ends_with_one_line(planned, tmp_path, capsys, damage,
                                                          reason):
    folder = tmp_path / "plan"
    if damage != "absent":
        shutil.copytree(planned, folder)
    if damage == "no trajectories":
        (folder / "trajectories.csv").unlink()
    elif damage == "bad summary":
        (folder / "summary.json").write_text("{not json")
    elif damage == "old capacity":
        capacity = pd.read_csv(folder / "capacity.csv")
        capacity.drop(columns="capacity_pass_km").to_csv(folder / "capacity.csv", index=False)
    assert main(["report", "--plan", str(folder), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("magicwear report: error: plan folder ")
    assert reason in err
    assert not (tmp_path / "out" / "report.html").exists()
