"""The quasi-static tier's contact scatter, calibrated by this tier's runs with irregularities.

The quasi-static tier (:mod:`highfi.scatter`) integrates each scenario's
damage over a normal distribution of the lateral offset between wheelset
and rails.  Its standard deviation per vehicle preset and track quality
class is the one this tier's wheelsets show: :func:`build_table` runs each
preset over :data:`TANGENT_M` of straight track with the class's
irregularities (:mod:`highfi.dynamics.irregularities`, one seed per run of
:data:`SEEDS`) at :func:`calibration_speed_kmh`, and takes the standard
deviation of every wheelset's shift to the rails (the wheelset's lateral
position less the track's alignment) over the second half of the track,
after the start's transient.  The table's value is the root mean square
over the seeds and the leading wheelset of each bogie, which carries most
of the rails' damage; the trailing wheelsets scatter about half as much
(their values are kept in the table too).  :func:`write_table` stores it
as the JSON file that :func:`highfi.scatter.read_scatter_table` reads
(``magicwear scatter-table``).

Why straight track
------------------
In a curve the cant deficiency holds the leading wheelset against its
high rail's gauge corner, where the rolling-radius difference rises
steeply, and the shift to the rails scatters less (passenger at 120 km/h
in R 1100 m: 0.3-1.6 mm against 1.0-1.9 mm on straight track,
``benchmarks/bench_dynamics.py``).  The table holds the straight-track
value, where the rolling-radius difference rises about linearly; the
quasi-static tier maps it onto each curve's rolling-radius difference
(:mod:`highfi.scatter_shape`), which gives the curve's narrower and skewed
spread.

Examples
--------
>>> calibration_speed_kmh("passenger"), calibration_speed_kmh("heavy_haul")
(120.0, 80.0)
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from highfi.doe.provenance import git_commit
from highfi.dynamics.run import run
from highfi.dynamics.track import Track
from highfi.inputs import TRACK_QUALITY_CLASSES
from highfi.run_in_build import REFERENCE_SPEED_CAP_KMH
from highfi.vehicle import PRESETS

__all__ = ["SEEDS", "TANGENT_M", "SPEED_CAP_KMH", "TABLE_FORMAT", "calibration_speed_kmh",
           "shift_sigma_mm", "build_table", "write_table"]

#: Irregularity seeds run per preset and class.
SEEDS = (1, 2, 3, 4, 5)
#: Length of the straight track of each run [m]; the second half is measured.
TANGENT_M = 1000.0
#: Highest calibration speed [km/h]: the envelope's curves of R 1100 m at
#: 150 mm of cant plus cant deficiency are run at 118 km/h.
SPEED_CAP_KMH = 120.0
#: Layout version of the table file.
TABLE_FORMAT = 1
# The half of the straight track measured (Track.tangent's second section).
_MEASURED_SECTION = "tangent out"
# Wheelsets per bogie: every second wheelset, from the first, leads its bogie.
_WHEELSETS_PER_BOGIE = 2


def calibration_speed_kmh(vehicle: str) -> float:
    """Speed of a preset's calibration runs [km/h]: its reference traffic's
    speed cap (:data:`highfi.run_in_build.REFERENCE_SPEED_CAP_KMH`), at most
    :data:`SPEED_CAP_KMH`."""
    return min(REFERENCE_SPEED_CAP_KMH[vehicle], SPEED_CAP_KMH)


def shift_sigma_mm(vehicle: str, track_quality: str, seed: int,
                   length_m: float = TANGENT_M) -> list[float]:
    """Standard deviation of each wheelset's shift to the rails [mm] in one run.

    Parameters
    ----------
    vehicle : str
        Vehicle preset.
    track_quality : {"QN1", "QN2", "QN3"}
        Irregularity class of the straight track.
    seed : int
        Irregularity seed.
    length_m : float
        Length of the straight track [m]; its second half is measured.

    Returns
    -------
    list of float
        One value per wheelset, leading first.
    """
    result = run(vehicle, Track.tangent(length_m, track_quality, seed=seed),
                 calibration_speed_kmh(vehicle))
    frame = result.sections
    rows = frame[(frame["section"] == _MEASURED_SECTION) & (frame["rail"] == "high")]
    return [float(value) for value in rows.sort_values("wheelset")["shift_to_rail_std_mm"]]


def _job(job: tuple[str, str, int]) -> tuple[str, str, int, list[float]]:
    vehicle, quality, seed = job
    return vehicle, quality, seed, shift_sigma_mm(vehicle, quality, seed)


def build_table(workers: int = 1, on_run=None) -> dict:
    """Run every preset over straight track of every irregular class and seed.

    Parameters
    ----------
    workers : int
        Processes running at once.
    on_run : callable, optional
        Called with ``(vehicle, track_quality, seed, sigmas_mm)`` after each run.

    Returns
    -------
    dict
        The table as :func:`write_table` stores it: per vehicle and class
        the root mean square over seeds and the bogies' leading wheelsets
        (``sigma_mm``) and each run's values for every wheelset (``runs_mm``).
    """
    if int(workers) != workers or workers < 1:
        raise ValueError(f"scatter table: workers must be a whole number >= 1, got {workers!r}")
    classes = [quality for quality in TRACK_QUALITY_CLASSES if quality != "ideal"]
    jobs = [(vehicle, quality, seed) for vehicle in PRESETS for quality in classes
            for seed in SEEDS]
    runs = {vehicle: {quality: {} for quality in classes} for vehicle in PRESETS}
    with ProcessPoolExecutor(max_workers=int(workers)) as pool:
        for vehicle, quality, seed, sigmas in pool.map(_job, jobs):
            runs[vehicle][quality][seed] = sigmas
            if on_run is not None:
                on_run(vehicle, quality, seed, sigmas)
    table = {"format": TABLE_FORMAT, "commit": git_commit(),
             "runs": {"tangent_m": TANGENT_M, "seeds": list(SEEDS),
                      "speed_kmh": {vehicle: calibration_speed_kmh(vehicle)
                                    for vehicle in PRESETS}},
             "sigma_mm": {}, "runs_mm": {}}
    for vehicle in PRESETS:
        table["sigma_mm"][vehicle] = {}
        table["runs_mm"][vehicle] = {}
        for quality in classes:
            values = [v for seed in SEEDS
                      for v in runs[vehicle][quality][seed][::_WHEELSETS_PER_BOGIE]]
            table["sigma_mm"][vehicle][quality] = round(
                math.sqrt(sum(v * v for v in values) / len(values)), 3)
            table["runs_mm"][vehicle][quality] = [
                [round(v, 3) for v in runs[vehicle][quality][seed]] for seed in SEEDS]
    return table


def write_table(table: dict, path: str | Path) -> Path:
    """Write ``table`` as JSON (data only: numbers and names)."""
    path = Path(path)
    path.write_text(json.dumps(table, indent=1) + "\n", encoding="utf-8")
    return path
