"""Building the run-in table (:mod:`highfi.run_in_table`): each preset's reference traffic, run in.

:func:`build_table` runs every vehicle preset's reference traffic
(:func:`reference_scenario`) in on the new rails at every radius of
:data:`REFERENCE_RADII_M` (:func:`highfi.evolve`, steps of at most
:data:`highfi.run_in.RUN_IN_STEP_DEPTH_MM`) and keeps the wear depth it
removed from each rail; :func:`write_table` stores it as the JSON file
that :func:`highfi.run_in_table.read_table` reads (``magicwear
run-in-table``).

Examples
--------
>>> s = reference_scenario("passenger", 1100.0)
>>> s.cant_mm, round(s.speed_kmh, 1), s.rail_state
(80.0, 118.2, 'new')
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from highfi.evolution import StepTooDeepError, evolve
from highfi.inputs import INPUTS
from highfi.rail_damage import RAIL_GRID_MM
from highfi.run_in import RUN_IN_DEPTH_MM, RUN_IN_STEP_DEPTH_MM
from highfi.run_in_table import TABLE_FORMAT, TABLE_MGT
from highfi.scenario import Scenario
from highfi.vehicle import PRESETS

__all__ = ["REFERENCE_RADII_M", "REFERENCE_CANT_MM", "REFERENCE_DEFICIENCY_MM",
           "REFERENCE_SPEED_CAP_KMH", "TABLE_MAX_STEPS", "reference_scenario", "build_table",
           "write_table"]

#: Radii of the table [m], sharpest first; ``inf`` is straight track.
REFERENCE_RADII_M = (150.0, 200.0, 300.0, 400.0, 550.0, 800.0, 1200.0, 2000.0, 4000.0, math.inf)
#: Cant of the reference traffic's curves [mm] (0 on straight track).
REFERENCE_CANT_MM = 80.0
#: Cant deficiency of the reference traffic [mm], where the speed cap allows it.
REFERENCE_DEFICIENCY_MM = 70.0
#: Highest speed of each preset's reference traffic [km/h]: main-line
#: passenger and commuter trains, mixed-traffic freight, heavy haul.
REFERENCE_SPEED_CAP_KMH = {"passenger": 160.0, "commuter": 140.0, "freight": 100.0,
                           "heavy_haul": 80.0}
#: Most traffic steps of one entry: the sharpest curves' new rails wear tens
#: of mm/MGT at the deepest point, so a step of at most
#: :data:`highfi.run_in.RUN_IN_STEP_DEPTH_MM` takes a few thousandths of an MGT.
TABLE_MAX_STEPS = 400
# h_eq = 11.8 V^2 / R [mm, km/h, m] (EN 13803's equilibrium cant at 1500 mm rail spacing).
_EQUILIBRIUM_CANT_FACTOR = 11.8


def reference_scenario(vehicle: str, radius_m: float) -> Scenario:
    """The reference traffic of ``vehicle`` on a new rail in a curve of ``radius_m``.

    80 mm of cant and the speed of 70 mm cant deficiency, capped at the
    preset's :data:`REFERENCE_SPEED_CAP_KMH`; straight track without cant at
    the cap; every other input at its default, the rail ``new``.
    """
    cap = REFERENCE_SPEED_CAP_KMH[INPUTS["vehicle"].check(vehicle)]
    if math.isinf(radius_m):
        return Scenario(vehicle=vehicle, radius_m=math.inf, cant_mm=0.0, speed_kmh=cap,
                        rail_state="new")
    speed = math.sqrt((REFERENCE_CANT_MM + REFERENCE_DEFICIENCY_MM) * radius_m
                      / _EQUILIBRIUM_CANT_FACTOR)
    return Scenario(vehicle=vehicle, radius_m=float(radius_m), cant_mm=REFERENCE_CANT_MM,
                    speed_kmh=min(speed, cap), rail_state="new")


def _run_in_depths(job: tuple[str, float]) -> tuple[str, float, list, list, bool, float, str]:
    """One entry of the table: the run-in depths of the high and the low rail [mm], whether
    every step converged, the traffic the run-in reached [MGT] and how it ended.

    A run-in ends on the table's traffic (``"traffic"``), or before it where
    the deepest wear reaches :data:`highfi.run_in.RUN_IN_DEPTH_MM`
    (``"depth"``), where its :data:`TABLE_MAX_STEPS` are used up
    (``"steps"``), or where a step would wear deeper than
    :data:`highfi.evolution.MAX_WEAR_PER_STEP_MM` (``"grooving"``: the gauge
    face of the sharpest curves grooving, which the single-valued profile
    cannot follow), when the entry keeps the rails of the step before it.
    """
    vehicle, radius = job
    ended = "traffic"
    try:
        run = evolve(reference_scenario(vehicle, radius), TABLE_MGT,
                     max_step_depth_mm=RUN_IN_STEP_DEPTH_MM, max_steps=TABLE_MAX_STEPS,
                     stop_depth_mm=RUN_IN_DEPTH_MM)
    except StepTooDeepError as error:  # a plain ValueError crosses the process boundary
        if error.partial is None:
            raise ValueError(f"run-in table: {vehicle} in R{radius:g}: {error}") from None
        run, ended = error.partial, "grooving"
    reached = float(run.steps["MGT_end"].iloc[-1])
    if ended == "traffic" and reached < TABLE_MGT * (1.0 - 1e-9):
        deepest = max(float(depth.max()) for depth in run.wear_depth_mm.values())
        ended = "depth" if deepest >= RUN_IN_DEPTH_MM * (1.0 - 1e-6) else "steps"
    return (vehicle, radius, run.wear_depth_mm["high"].tolist(),
            run.wear_depth_mm["low"].tolist(), bool(run.steps["converged"].all()), reached,
            ended)


def build_table(workers: int = 1, on_entry=None) -> dict:
    """Run every preset's reference traffic in at every radius of the table.

    Parameters
    ----------
    workers : int
        Processes running entries at once.
    on_entry : callable, optional
        Called with ``(vehicle, radius_m, converged, mgt_reached, ended)`` after each
        entry (``ended`` as :func:`_run_in_depths` gives it).

    Returns
    -------
    dict
        The table as :func:`write_table` stores it.
    """
    if int(workers) != workers or workers < 1:
        raise ValueError(f"run-in table: workers must be a whole number >= 1, got {workers!r}")
    jobs = [(vehicle, radius) for vehicle in PRESETS for radius in REFERENCE_RADII_M]
    entries = {vehicle: {} for vehicle in PRESETS}
    with ProcessPoolExecutor(max_workers=int(workers)) as pool:
        for vehicle, radius, high, low, converged, reached, ended in pool.map(_run_in_depths,
                                                                              jobs):
            entries[vehicle][radius] = {"high": high, "low": low, "converged": converged,
                                        "mgt_reached": reached, "ended": ended}
            if on_entry is not None:
                on_entry(vehicle, radius, converged, reached, ended)
    return {
        "format": TABLE_FORMAT, "mgt": TABLE_MGT, "stop_depth_mm": RUN_IN_DEPTH_MM,
        "grid_mm": RAIL_GRID_MM.tolist(),
        "reference": {"cant_mm": REFERENCE_CANT_MM, "deficiency_mm": REFERENCE_DEFICIENCY_MM,
                      "speed_cap_kmh": REFERENCE_SPEED_CAP_KMH},
        "vehicles": {vehicle: {
            "radius_m": [radius if math.isfinite(radius) else "inf"
                         for radius in REFERENCE_RADII_M],
            "converged": [entries[vehicle][radius]["converged"] for radius in REFERENCE_RADII_M],
            "mgt_reached": [entries[vehicle][radius]["mgt_reached"]
                            for radius in REFERENCE_RADII_M],
            "ended": [entries[vehicle][radius]["ended"] for radius in REFERENCE_RADII_M],
            "high_depth_mm": [entries[vehicle][radius]["high"] for radius in REFERENCE_RADII_M],
            "low_depth_mm": [entries[vehicle][radius]["low"] for radius in REFERENCE_RADII_M],
        } for vehicle in PRESETS},
    }


def write_table(table: dict, path: str | Path) -> Path:
    """Write ``table`` as JSON (data only: numbers and names)."""
    path = Path(path)
    path.write_text(json.dumps(table, indent=None, separators=(",", ":")) + "\n",
                    encoding="utf-8")
    return path


