"""Contact-geometry tables of a scenario's profiles, cached per process and per crown wear.

Tables are computed per wheel state (:mod:`highfi.wheel_population`) for
crown wear on a :data:`WEAR_LEVEL_STEP_MM` grid and kept in a per-process
cache; a scenario's ``rail_wear_mm`` is interpolated between the two
nearest tables (:func:`highfi.geometry.blend_geometries`).  On run-in rails
(``rail_state="run_in"``) the tables are those of the run-in table's
entries (:mod:`highfi.run_in_table`), cached per entry and crown-wear
level and interpolated in curvature as well.  The rail is inclined by
:data:`highfi.constants.RAIL_INCLINATION_RAD`.
"""

from __future__ import annotations

import math
from functools import lru_cache

from highfi.constants import RAIL_INCLINATION_RAD, TRACK_GAUGE_MM
from highfi.geometry import ContactGeometry, blend_geometries, contact_geometry, prepared_profile
from highfi.profiles import Profile, profile_from_spec, with_flange_thickness
from highfi.run_in_table import curvature_weights, node_rails
from highfi.wheel_population import WheelState

__all__ = ["scenario_geometry", "prepared_rail", "WEAR_LEVEL_STEP_MM", "PROFILE_STEP_MM"]

#: Grid of tabulated crown-wear levels [mm].
WEAR_LEVEL_STEP_MM = 0.5
#: Lateral step of the resampled profiles the tables are built from [mm].
PROFILE_STEP_MM = 0.1


@lru_cache(maxsize=32)
def _prepared_wheel(wheel_spec: str, flange_thickness_mm: float | None):
    wheel = profile_from_spec(wheel_spec, "wheel")
    if flange_thickness_mm is not None:
        wheel = with_flange_thickness(wheel, flange_thickness_mm)
    return prepared_profile(wheel, PROFILE_STEP_MM)


@lru_cache(maxsize=512)
def _geometry_at_level(wheel_spec: str, flange_thickness_mm: float | None, rail_spec: str,
                       level: int, wheel_radius_m: float, separation: bool):
    """Contact table for crown wear ``level * WEAR_LEVEL_STEP_MM``."""
    return contact_geometry(_prepared_wheel(wheel_spec, flange_thickness_mm),
                            _crown_worn_rail(rail_spec, level), wheel_radius_m=wheel_radius_m,
                            rail_inclination_rad=RAIL_INCLINATION_RAD, separation=separation)


@lru_cache(maxsize=64)
def _crown_worn_rail(rail_spec: str, level: int) -> Profile:
    """The prepared rail ``rail_spec`` less ``level * WEAR_LEVEL_STEP_MM`` of crown wear."""
    rail = prepared_rail(rail_spec)
    return rail.with_crown_wear(level * WEAR_LEVEL_STEP_MM) if level > 0 else rail


# The run-in rails of every entry of the run-in table at every crown-wear
# level for the four presets: 4 x 10 x 25 pairs, each shared by the tables of
# all the preset's wheel states.
@lru_cache(maxsize=1024)
def _run_in_rails(rail_spec: str, level: int, vehicle: str, entry: int) -> tuple[Profile, Profile]:
    """The high and low rail of a run-in table entry on crown wear ``level`` steps."""
    return node_rails(vehicle, entry, _crown_worn_rail(rail_spec, level))


def _geometry_of_pair(wheel_spec: str, flange_thickness_mm: float | None, high: Profile,
                      low: Profile, wheel_radius_m: float, separation: bool):
    """Contact table on a given (high, low) pair of prepared rails.

    Gauge-face wear moves a rail's gauge point towards the field side
    (``metadata["gauge_point_shift_mm"]``, :func:`highfi.profiles.remove_wear`);
    the gauge widens by both rails' shifts, so that the worn rails stay where
    they are fastened instead of being moved back to the nominal gauge.
    """
    widening = sum(rail.metadata.get("gauge_point_shift_mm", 0.0) for rail in (high, low))
    return contact_geometry(_prepared_wheel(wheel_spec, flange_thickness_mm), (high, low),
                            wheel_radius_m=wheel_radius_m,
                            rail_inclination_rad=RAIL_INCLINATION_RAD,
                            gauge_mm=TRACK_GAUGE_MM + widening, separation=separation)


#: The table on a pair of rails, cached per profile object.
_geometry_on_rails = lru_cache(maxsize=16)(_geometry_of_pair)


# Every entry of the run-in table at every crown-wear level for every wheel state of
# the presets: 10 x 25 x 13 tables of 0.06 MB (1.3 MB with separation samples); a
# smaller LRU cache thrashes on a design of experiments, whose scenarios come in
# random order.
@lru_cache(maxsize=4096)
def _geometry_at_run_in_entry(wheel_spec: str, flange_thickness_mm: float | None,
                              rail_spec: str, level: int, vehicle: str, entry: int,
                              wheel_radius_m: float, separation: bool):
    """Contact table on the rails of a run-in table entry, crown wear ``level`` steps."""
    high, low = _run_in_rails(rail_spec, level, vehicle, entry)
    return _geometry_of_pair(wheel_spec, flange_thickness_mm, high, low, wheel_radius_m,
                             separation)


@lru_cache(maxsize=16)
def prepared_rail(spec: str) -> Profile:
    """The rail ``spec`` as the tables use it: inclined 1:40, on the 0.1 mm grid.

    This is the frame of the contact points' ``rail_contact_y_mm`` and of
    the wear depth across the head (:mod:`highfi.profiles.wear_removal`).
    """
    return prepared_profile(profile_from_spec(spec, "rail"), PROFILE_STEP_MM,
                            RAIL_INCLINATION_RAD)


def scenario_geometry(scenario, wheel_radius_m: float, wheel: WheelState | None = None,
                      rails: tuple[Profile, Profile] | None = None) -> ContactGeometry:
    """Contact table of the scenario's profiles, interpolated in crown wear.

    Parameters
    ----------
    scenario : highfi.scenario.Scenario
        Uses ``wheel_profile``, ``rail_profile``, ``rail_wear_mm`` and, for
        ``rail_state="run_in"``, ``vehicle`` and the curvature.
    wheel_radius_m : float
        Nominal rolling radius of the vehicle's wheels [m].
    wheel : WheelState, optional
        The wheel state; the scenario's ``wheel_profile`` as it is when None.
    rails : (Profile, Profile), optional
        The high and the low rail, prepared (:func:`prepared_rail`, or worn
        from it by :func:`highfi.profiles.remove_wear`), in place of the
        scenario's ``rail_profile`` and crown wear.

    The table holds the separation samples (``separation=True`` of
    :func:`highfi.geometry.contact_geometry`) only for
    ``scenario.normal="non-hertzian"``, the one model that uses them.
    """
    spec, thickness = ((scenario.wheel_profile, None) if wheel is None
                       else (wheel.profile, wheel.flange_thickness_mm))
    separation = scenario.normal == "non-hertzian"
    if rails is not None:
        return _geometry_on_rails(spec, thickness, rails[0], rails[1], wheel_radius_m,
                                  separation)
    if scenario.rail_state == "run_in":
        def at_level(level):
            return _blended([(_geometry_at_run_in_entry(spec, thickness, scenario.rail_profile,
                                                        level, scenario.vehicle, entry,
                                                        wheel_radius_m, separation), weight)
                             for entry, weight in curvature_weights(scenario.vehicle,
                                                                    scenario.curvature_per_m)])
    else:
        def at_level(level):
            return _geometry_at_level(spec, thickness, scenario.rail_profile, level,
                                      wheel_radius_m, separation)
    pos = scenario.rail_wear_mm / WEAR_LEVEL_STEP_MM
    level = int(math.floor(pos))
    t = pos - level
    lower = at_level(level)
    return lower if t < 1e-12 else blend_geometries(lower, at_level(level + 1), t)


def _blended(parts):
    """One table of (table, weight) pairs whose weights sum to 1 (one or two of them)."""
    if len(parts) == 1:
        return parts[0][0]
    (a, _), (b, weight) = parts
    return blend_geometries(a, b, weight)
