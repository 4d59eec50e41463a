"""The ``run_in_own`` rail state: a scenario's rails after a few MGT of its own traffic.

A newly laid or ground rail against new and worn wheels meets them on a few
narrow bands, where the gauge corner's 13 mm radius and the crown's
curvature jump give small, highly loaded patches.  It wears fast for a few
MGT until its head conforms to the wheels' running bands, and then settles
at a steady rate (Jendel [1]_; Enblom and Berg [2]_): the rates a track
engineer measures on rails in service, and the ones the field envelope of
``shared/docs/realism.md`` holds, are the settled ones.
:func:`run_in_rails` gives that state: the high and the low rail after
``scenario.run_in_mgt`` of the scenario's own traffic (its vehicle, wheel
population, contact scatter, friction and lubrication), or sooner where the
deepest wear of either rail reaches :data:`RUN_IN_DEPTH_MM`, worn step by
step from the new rail by :func:`highfi.evolve` with its default smoothing
and steps of at most :data:`RUN_IN_STEP_DEPTH_MM`.  The default rail state,
``run_in``, takes the run-in of the vehicle preset's reference traffic from
the shipped table instead (:mod:`highfi.run_in_table`): milliseconds
instead of tens of seconds, at the price of the scenario's own conditions.

Length
------
A ground rail settles once it has lost the material between its new head
and the shape its wheels' running bands wear it to: a depth, which a sharp
curve wears off within an MGT and a wide one not within a grinding cycle.
The default traffic, 5 MGT, is half the shortest preventive grinding cycle
on curves (10-30 MGT), so a rail in service between grindings is near it;
:data:`RUN_IN_DEPTH_MM`, 0.3 mm, two to three preventive grinding passes of
0.1-0.2 mm, ends the run-in of the curves of about R 550 m and sharper
before it, short of the worn gauge faces that the single-valued profile
cannot follow (5 MGT takes 0.4-4.3 mm off the reference traffic's rails in
R 150-400 m).  Both are this project's choices, not fitted values.

Step depth
----------
Each step of the evolution removes its wear at once (an explicit step), so
the rates of consecutive steps carry an error that swings with the step's
depth.  Passenger traffic in R1100 (QN1 scatter, the fleet's wheels, the
field set), the last step rates of a 1 MGT run-in: 0.150-0.176
mm/MGT (+-10 %) at :func:`highfi.evolve`'s 0.1 mm per step, 0.154-0.170
(+-5 %) at 0.05 mm and 0.153-0.159 (+-2 %) at 0.025 mm: first-order
convergence.  At 0.1 mm the rails a run-in ends on hang on the last
step's swing: equilibria equal to within the solver's tolerance took
them from 0.139 to 0.168 mm/MGT, at 0.025 mm to 0.15263 and 0.15264.
The run-in therefore steps 0.025 mm: up to four times the steps, within
the :data:`RUN_IN_MAX_STEPS` allowed (a run-in of 1 MGT in R700-924 m
takes about 21 s instead of 5 s, in R300 23-36 s instead of 7-22 s).

A run-in costs one simulation per traffic step (tens of seconds),
so each result is cached: in the process (the last :data:`MEMORY_ENTRIES`
conditions) and on disk, one JSON file per condition under
``$MAGICWEAR_CACHE_DIR/run_in`` (default ``~/.cache/magicwear/run_in``).  A
file's name is the SHA-256 hash of everything the run-in depends on: the
scenario's inputs (its rail state left out), the damage parameters, the
model assumptions, the evolution's settings and the simulator's source
code, so that a changed simulator never reads an old run-in.  The files are
data (coordinates and numbers), never unpickled; a cache folder that cannot
be written leaves the run-in in memory only.

References
----------
.. [1] T. Jendel, "Prediction of wheel profile wear: comparisons with field
   measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.
.. [2] R. Enblom, M. Berg, "Proposed procedure and trial simulation of rail
   profile evolution due to uniform wear", Proceedings of the Institution of
   Mechanical Engineers, Part F 222 (2008) 15-25.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from highfi.assumptions import ModelAssumptions
from highfi.damage import DamageParameters
from highfi.evolution import (MAX_WEAR_PER_STEP_MM, SMOOTHING_KERNEL, SMOOTHING_MM,
                              StepTooDeepError, evolve)
from highfi.profiles import Profile
from highfi.scenario import Scenario

__all__ = ["run_in_rails", "run_in_key", "cache_folder", "MEMORY_ENTRIES", "RUN_IN_MAX_STEPS",
           "RUN_IN_STEP_DEPTH_MM", "RUN_IN_DEPTH_MM", "CACHE_ENV"]

#: Environment variable naming the cache folder (``run_in`` is made inside it).
CACHE_ENV = "MAGICWEAR_CACHE_DIR"
#: Run-in conditions kept in the process.
MEMORY_ENTRIES = 64
#: Most traffic steps of one run-in (:func:`highfi.evolve`'s ``max_steps``).
RUN_IN_MAX_STEPS = 100
#: Deepest wear of one run-in step [mm] (:func:`highfi.evolve`'s
#: ``max_step_depth_mm``; the module notes say why it is finer than the
#: evolution's default).
RUN_IN_STEP_DEPTH_MM = 0.025
#: Deepest wear at which a run-in ends before its traffic [mm]
#: (:func:`highfi.evolve`'s ``stop_depth_mm``; the module notes say why).
RUN_IN_DEPTH_MM = 0.3
_PACKAGE = Path(__file__).resolve().parent
_memory: dict[str, tuple[Profile, Profile]] = {}


def cache_folder() -> Path:
    """The run-in files' folder: ``$MAGICWEAR_CACHE_DIR/run_in`` or the user's cache's."""
    root = os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "magicwear"
    return Path(root) / "run_in"


@lru_cache(maxsize=1)
def _source_digest() -> str:
    """SHA-256 of the simulator's source files and shipped profiles (no compiled caches)."""
    digest = hashlib.sha256()
    profiles = _PACKAGE / "data" / "profiles"
    for path in sorted(_PACKAGE.rglob("*")):
        source = path.suffix == ".py" and "__pycache__" not in path.parts
        if path.is_file() and (source or path.is_relative_to(profiles)):
            digest.update(str(path.relative_to(_PACKAGE)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def run_in_key(scenario: Scenario, params: DamageParameters, assumptions: ModelAssumptions,
               wheel_mix: dict[str, float] | None = None) -> str:
    """The cache key of a run-in: a SHA-256 hash of everything it depends on."""
    inputs = {name: value for name, value in scenario.to_dict().items() if name != "rail_state"}
    mix = None if wheel_mix is None else sorted((str(k), float(v)) for k, v in wheel_mix.items())
    condition = {"scenario": inputs, "params": asdict(params), "assumptions": asdict(assumptions),
                 "wheel_mix": mix,
                 "evolution": [RUN_IN_STEP_DEPTH_MM, SMOOTHING_MM, SMOOTHING_KERNEL,
                               RUN_IN_MAX_STEPS, RUN_IN_DEPTH_MM],
                 "source": _source_digest()}
    text = json.dumps(condition, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def _plain(value):
    """``value`` with every array as ``{"array": [...]}``, for JSON."""
    if isinstance(value, np.ndarray):
        return {"array": value.tolist()}
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    return value


def _restored(value):
    """The inverse of :func:`_plain`."""
    if isinstance(value, dict):
        if set(value) == {"array"}:
            array = np.asarray(value["array"], dtype=float)
            array.setflags(write=False)
            return array
        return {key: _restored(item) for key, item in value.items()}
    return value


def _profile_record(profile: Profile) -> dict:
    return {"y_mm": profile.y.tolist(), "z_mm": profile.z.tolist(), "name": profile.name,
            "source": profile.source, "inclination_rad": profile.inclination_rad,
            "metadata": _plain(profile.metadata)}


def _profile_from_record(record: dict) -> Profile:
    return Profile(np.asarray(record["y_mm"], dtype=float), np.asarray(record["z_mm"], dtype=float),
                   "rail", str(record["name"]), source=record["source"],
                   inclination_rad=float(record["inclination_rad"]),
                   metadata=_restored(record["metadata"]))


def _read(path: Path) -> tuple[Profile, Profile] | None:
    """The cached rails, or None where the file is missing or not a run-in file."""
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        return _profile_from_record(record["high"]), _profile_from_record(record["low"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _write(path: Path, rails: tuple[Profile, Profile], scenario: Scenario) -> None:
    """Write the rails atomically; a folder that cannot be written is left alone."""
    record = {"scenario": scenario.to_dict(), "high": _profile_record(rails[0]),
              "low": _profile_record(rails[1])}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        partial.write_text(json.dumps(record, default=repr), encoding="utf-8")
        os.replace(partial, path)
    except OSError:
        pass


def _remember(key: str, rails: tuple[Profile, Profile]) -> tuple[Profile, Profile]:
    if len(_memory) >= MEMORY_ENTRIES:
        _memory.pop(next(iter(_memory)))
    _memory[key] = rails
    return rails


def run_in_rails(scenario: Scenario, params: DamageParameters | None = None,
                 assumptions: ModelAssumptions | None = None,
                 wheel_mix: dict[str, float] | None = None) -> tuple[Profile, Profile]:
    """The scenario's high and low rail after ``scenario.run_in_mgt`` of its own traffic.

    Parameters
    ----------
    scenario : Scenario
        The traffic and the new rail (``rail_profile`` with ``rail_wear_mm``
        of crown wear); its ``rail_state`` is not read.
    params, assumptions, wheel_mix
        As for :func:`highfi.simulate`; the run-in wears with them.

    Returns
    -------
    (Profile, Profile)
        The worn high and low rails, prepared as
        :func:`highfi.scenario_geometry.prepared_rail` does, with the worn
        area and depth in their metadata (:func:`highfi.profiles.remove_wear`).

    Raises
    ------
    ValueError
        One line, where a step of the run-in would wear deeper than
        :data:`highfi.evolution.MAX_WEAR_PER_STEP_MM` (too much traffic for
        :data:`RUN_IN_MAX_STEPS` steps).

    Examples
    --------
    Passenger traffic on a wide curve, on one new wheel without contact
    scatter, run in by 0.5 MGT: the head loses metal, the high rail more
    than the low one.

    >>> from highfi import Scenario
    >>> high, low = run_in_rails(Scenario(vehicle="passenger", radius_m=2500.0, cant_mm=80.0,
    ...                                   speed_kmh=160.0, run_in_mgt=0.5,
    ...                                   track_quality="ideal", wheel_population="single"))
    >>> high.metadata["worn_area_mm2"] > low.metadata["worn_area_mm2"] > 0.0
    True
    """
    params = params or DamageParameters()
    assumptions = assumptions or ModelAssumptions()
    key = run_in_key(scenario, params, assumptions, wheel_mix)
    if key in _memory:
        return _memory[key]
    path = cache_folder() / f"{key}.json"
    cached = _read(path)
    if cached is not None:
        return _remember(key, cached)
    try:
        run = evolve(replace(scenario, rail_state="new"), scenario.run_in_mgt, params, assumptions,
                     max_step_depth_mm=RUN_IN_STEP_DEPTH_MM, max_steps=RUN_IN_MAX_STEPS,
                     wheel_mix=wheel_mix, stop_depth_mm=RUN_IN_DEPTH_MM)
    except StepTooDeepError as error:
        raise ValueError(f"run-in over {scenario.run_in_mgt:g} MGT: step {error.step} of at "
                         f"most {RUN_IN_MAX_STEPS} would wear {error.depth_mm:.3g} mm deep "
                         f"({error.rate_mm_per_MGT:.3g} mm/MGT), more than "
                         f"{MAX_WEAR_PER_STEP_MM:g} mm; give a shorter run_in_mgt") from None
    _, high, low = run.profiles[-1]
    _write(path, (high, low), scenario)
    return _remember(key, (high, low))
