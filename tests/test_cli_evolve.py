"""``magicwear evolve`` and the scenario options it shares with ``magicwear simulate``."""

import contextlib
import inspect
import io
import json

import pandas as pd
import pytest

from highfi.evolution import (MAX_STEP_DEPTH_MM, RATE_COLUMNS, SMOOTHING_KERNEL, SMOOTHING_MM,
                              evolve)
from highfi.profiles.wear_removal import SMOOTHING_KERNELS
from highfi.inputs import INPUTS, TRACK_QUALITY_CLASSES, WHEEL_POPULATIONS
from highfi.scatter import lateral_sigma_for
from planner.cli import build_parser, main
from planner.commands import evolve as evolve_command

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# A short run: 0.1 MGT in two steps of at most 0.02 mm of the default passenger scenario
# (R 600 m, whose deepest wear is about 0.25 mm/MGT on the new rail).
SHORT = ["--mgt", "0.1", "--max-step-depth-mm", "0.02", "--max-steps", "2"]


@pytest.fixture(scope="module")
def evolved(tmp_path_factory):
    """One short evolve run: its folder, exit status, printed summary and progress lines."""
    out = tmp_path_factory.mktemp("evolve") / "run"
    summary, progress = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(summary), contextlib.redirect_stderr(progress):
        status = main(["evolve", *SHORT, "--out", str(out)])
    return out, status, summary.getvalue(), progress.getvalue()


def test_evolve_writes_steps_profiles_and_figure(evolved):
    out, status, summary, progress = evolved
    assert status == 0
    steps = pd.read_csv(out / "steps.csv")
    assert len(steps) == 2
    for prefix in ("", "low_"):
        for name in (*RATE_COLUMNS, "wear_depth_rate_max_mm_per_MGT", "worn_area_mm2",
                     "wear_depth_max_mm"):
            assert prefix + name in steps.columns
    assert {"MGT_start", "MGT_end", "converged"} <= set(steps.columns)
    assert steps["MGT_end"].iloc[-1] == pytest.approx(0.1)
    assert steps["MGT_start"].iloc[0] == 0.0
    assert (steps["MGT_start"].iloc[1:].to_numpy() == steps["MGT_end"].iloc[:-1].to_numpy()).all()
    assert steps["converged"].all()
    assert (steps["worn_area_mm2"].diff().iloc[1:] > 0).all()   # wear accumulates

    profiles = pd.read_csv(out / "profiles.csv")
    assert list(profiles.columns) == ["MGT", "rail", "y_mm", "z_mm"]
    assert set(profiles["rail"]) == {"high", "low"}
    mgt = sorted(profiles["MGT"].unique())
    assert mgt == pytest.approx([0.0, *steps["MGT_end"]])     # the start and every step
    assert (profiles.groupby("MGT")["rail"].nunique() == 2).all()

    assert (out / "evolution.png").read_bytes()[:8] == PNG_SIGNATURE
    assert "2 steps" in summary and "0.1 MGT run" in summary
    assert "every step converged" in summary and "worn area" in summary
    assert "deepest wear" in summary and "crack growth" in summary
    # One progress line per step on stderr, the traffic run so far.
    lines = progress.splitlines()
    assert len(lines) == 2 and lines[-1].strip().startswith("0.1 of 0.1 MGT")


def test_evolve_defaults_follow_the_library():
    args = build_parser().parse_args(["evolve", "--mgt", "1", "--out", "x"])
    assert args.max_steps == inspect.signature(evolve).parameters["max_steps"].default == 50
    assert args.track_quality == INPUTS["track_quality"].default
    assert args.wheel_population == INPUTS["wheel_population"].default
    # The help repeats highfi.evolution's defaults without importing the simulator.
    assert (evolve_command._MAX_STEP_DEPTH_MM, evolve_command._SMOOTHING_MM,
            evolve_command._SMOOTHING_KERNEL) == (MAX_STEP_DEPTH_MM, SMOOTHING_MM,
                                                  SMOOTHING_KERNEL)
    assert evolve_command._SMOOTHING_KERNELS == tuple(sorted(SMOOTHING_KERNELS))


def test_help_lists_the_declared_values(capsys):
    for command in ("simulate", "evolve"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "{" + ",".join(TRACK_QUALITY_CLASSES) + "}" in text
        assert "{" + ",".join(WHEEL_POPULATIONS) + "}" in text
        assert "{laboratory,field}" in text and "--lateral-sigma-mm" in text


def _simulate_json(capsys, *options):
    assert main(["simulate", "--json", *options]) == 0
    return json.loads(capsys.readouterr().out)


def test_scatter_options_reach_the_scenario(capsys):
    record = _simulate_json(capsys, "--track-quality", "QN2")
    assert record["track_quality"] == "QN2"
    assert record["lateral_sigma_mm"] == lateral_sigma_for("QN2", "passenger")
    record = _simulate_json(capsys, "--track-quality", "QN3", "--lateral-sigma-mm", "2.5")
    assert record["track_quality"] == "QN3" and record["lateral_sigma_mm"] == 2.5


def test_wheel_population_reaches_the_scenario(capsys):
    record = _simulate_json(capsys, "--vehicle", "freight", "--radius-m", "1200",
                            "--wheel-population", "fleet")
    assert record["wheel_population"] == "fleet" and record["converged"] is True


def test_field_damage_set_scales_wear_by_the_field_factor(capsys):
    # The field set (the default) takes a quarter of the laboratory map's coefficients and
    # keeps some cells out of its seizure and severe regions, so it wears at most a quarter
    # of the laboratory set; the crack growth does not depend on the wear map.
    ideal = ("--track-quality", "ideal", "--wheel-population", "single", "--rail-state", "new")
    default = _simulate_json(capsys, *ideal)
    laboratory = _simulate_json(capsys, *ideal, "--damage-set", "laboratory")
    field = _simulate_json(capsys, *ideal, "--damage-set", "field")
    for prefix in ("", "low_"):
        assert field[prefix + "wear_area_mm2"] == default[prefix + "wear_area_mm2"]
        assert 0.0 < field[prefix + "wear_area_mm2"] <= 0.25 * laboratory[
            prefix + "wear_area_mm2"] * (1 + 1e-9)
        assert field[prefix + "crack_growth_mm_per_MGT"] == pytest.approx(
            laboratory[prefix + "crack_growth_mm_per_MGT"], rel=1e-9)


def test_simulate_table_shows_the_new_results(capsys):
    assert main(["simulate", "--track-quality", "QN1", "--damage-set", "field"]) == 0
    out = capsys.readouterr().out
    for name in ("critical_y_mm", "low_critical_y_mm", "flange_contact_share", "y_over_q_max"):
        assert f"  {name} " in out
    sigma = lateral_sigma_for("QN1", "passenger")
    assert f"track quality QN1 (lateral sigma {sigma:g} mm)" in out and "field damage set" in out


@pytest.mark.parametrize("options, words", [
    (["simulate", "--track-quality", "QN9"], "track_quality must be one of ideal, QN1"),
    (["simulate", "--wheel-population", "many"], "wheel_population must be one of"),
    (["simulate", "--lateral-sigma-mm", "12"], "lateral_sigma_mm must lie in [0, 10] mm"),
    (["simulate", "--damage-set", "lab"], "--damage-set must be one of laboratory, field"),
    (["simulate", "--damage-set", "field", "--params", "p.json"], "mutually exclusive"),
    (["evolve", "--mgt", "-1", "--out", "{tmp}/out"], "mgt must lie in (0, 1000] MGT"),
    (["evolve", "--mgt", "1", "--max-steps", "0", "--out", "{tmp}/out"], "max_steps"),
    (["evolve", "--mgt", "1", "--max-step-depth-mm", "0", "--out", "{tmp}/out"],
     "max_step_depth_mm"),
    (["evolve", "--mgt", "1", "--smoothing-mm", "-1", "--out", "{tmp}/out"], "--smoothing-mm"),
    (["evolve", "--mgt", "1", "--track-quality", "QN9", "--out", "{tmp}/out"], "track_quality"),
    (["evolve", "--mgt", "1", "--out", "{tmp}/file.txt"], "is not a folder"),
    (["evolve", "--mgt", "1", "--out", "{tmp}/file.txt/out"], "not a folder"),
])
def test_bad_input_is_one_line_with_status_2(tmp_path, capsys, options, words):
    (tmp_path / "file.txt").write_text("not a folder")
    argv = [option.replace("{tmp}", str(tmp_path)) for option in options]
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"magicwear {argv[0]}: error: ")
    assert words in lines[0]
    assert captured.out == ""
    assert not (tmp_path / "out").exists()  # nothing written on bad input


def test_a_step_that_did_not_converge_exits_1_and_still_writes(tmp_path, capsys, monkeypatch):
    import dataclasses

    import highfi.evolution

    real = highfi.evolution.evolve

    def second_step_fails(*args, **kwargs):
        run = real(*args, **kwargs)
        steps = run.steps.copy()
        steps.loc[1, "converged"] = False
        return dataclasses.replace(run, steps=steps)

    monkeypatch.setattr(highfi.evolution, "evolve", second_step_fails)
    assert main(["evolve", *SHORT, "--out", str(tmp_path)]) == 1
    assert "NOT CONVERGED in step(s) 2" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "steps.csv")["converged"].tolist() == [True, False]
    assert (tmp_path / "evolution.png").read_bytes()[:8] == PNG_SIGNATURE
