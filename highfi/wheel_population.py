"""Wheel populations: the mix of new and worn wheels a vehicle fleet runs on.

A rail is loaded by a fleet, not by one new wheel: between reprofilings a
wheel's flange thins and its tread hollows, and wheels of the same fleet
scatter widely (Dirks 2015 measured commuter units 6-12 times over 15
months and found large differences between wheels of one unit).  With
``wheel_population="fleet"`` :func:`highfi.simulate` solves
the curving equilibrium for every wheel state of the vehicle preset's mix
and weighs the damage by the state's share of the axles; ``"single"`` (the
default until the field calibration lands) runs every axle on the
scenario's ``wheel_profile``.

The states
----------
- ``design``: the scenario's ``wheel_profile`` as given (new S1002 by
  default, flange thickness 32.5 mm, EN 13715);
- ``Sd <t> mm``: the same profile with its flange face worn to a flange
  thickness ``t`` (:func:`highfi.profiles.with_flange_thickness`): S1002
  flanges thin from 32.5 mm to the 28 mm reprofiling range of most
  operators (EN 15313's limit for thin flanges is 22 mm);
- the measured wheels shipped with the package (MiniProf files from the
  CONTACT program's examples): ``avg_wheel``, the average of a measured
  fleet, and ``Car7216_0001r`` and ``Car7358_0001r``, two measured worn
  wheels of a commuter fleet.

The shares (:data:`DEFAULT_MIXES`) are this project's estimate of a fleet
between reprofilings (about a third new or newly turned, the rest spread
over the wear life), not a measured census; a network with wheel
measurements passes its own (:func:`wheel_states` with ``mix=``).

Examples
--------
>>> [(w.label, w.weight) for w in wheel_states("freight", "S1002")]
[('design', 0.35), ('Sd 30.5 mm', 0.35), ('Sd 28.5 mm', 0.3)]
>>> wheel_states("passenger", "S1002", mix={"design": 0.5, "Sd 40 mm": 0.5})
Traceback (most recent call last):
...
ValueError: wheel mix: flange thickness 40 mm must lie in (22, 32.5] mm
"""

from __future__ import annotations

import re
from typing import NamedTuple

from highfi.profiles.flange import MIN_FLANGE_THICKNESS_MM
from highfi.vehicle import preset

__all__ = ["WheelState", "DEFAULT_MIXES", "MEASURED_WHEELS", "wheel_states"]

#: The measured wheels a mix may name (shipped profile names).
MEASURED_WHEELS = ("avg_wheel", "Car7216_0001r", "Car7358_0001r")
#: Flange thickness of new S1002 [mm] (EN 13715).
_NEW_FLANGE_MM = 32.5
_THICKNESS = re.compile(r"^Sd (\d+(?:\.\d+)?) mm$")

#: Default wheel mix per vehicle preset: state label -> share of the axles.
DEFAULT_MIXES = {
    "passenger": {"design": 0.3, "Sd 31.75 mm": 0.1, "Sd 31 mm": 0.1, "Sd 30.25 mm": 0.1,
                  "avg_wheel": 0.4},
    "commuter": {"design": 0.25, "avg_wheel": 0.25, "Car7216_0001r": 0.25,
                 "Car7358_0001r": 0.25},
    "freight": {"design": 0.35, "Sd 30.5 mm": 0.35, "Sd 28.5 mm": 0.3},
    "heavy_haul": {"design": 0.35, "Sd 30.5 mm": 0.35, "Sd 28.5 mm": 0.3},
}


class WheelState(NamedTuple):
    """One wheel state of a population.

    Attributes
    ----------
    label : str
        ``design``, ``Sd <t> mm`` or a measured wheel's name.
    profile : str
        The wheel profile's name or file.
    flange_thickness_mm : float or None
        Flange thickness to wear the profile to [mm]; None keeps it as it is.
    weight : float
        Share of the axles on this state.
    """

    label: str
    profile: str
    flange_thickness_mm: float | None
    weight: float


def _state(label: str, design_profile: str, weight: float) -> WheelState:
    if label == "design":
        return WheelState(label, design_profile, None, weight)
    if label in MEASURED_WHEELS:
        return WheelState(label, label, None, weight)
    match = _THICKNESS.match(label)
    if match is None:
        raise ValueError(f"wheel mix: unknown wheel state {label!r}; use 'design', "
                         f"'Sd <thickness> mm' or one of {', '.join(MEASURED_WHEELS)}")
    thickness = float(match.group(1))
    if not MIN_FLANGE_THICKNESS_MM < thickness <= _NEW_FLANGE_MM:
        raise ValueError(f"wheel mix: flange thickness {thickness:g} mm must lie in "
                         f"({MIN_FLANGE_THICKNESS_MM:g}, {_NEW_FLANGE_MM:g}] mm")
    return WheelState(label, design_profile, thickness, weight)


def wheel_states(vehicle: str, design_profile: str, population: str = "fleet",
                 mix: dict[str, float] | None = None) -> list[WheelState]:
    """The wheel states of a scenario and their shares.

    Parameters
    ----------
    vehicle : str
        Vehicle preset, whose :data:`DEFAULT_MIXES` entry is the default mix.
    design_profile : str
        The scenario's ``wheel_profile``: the ``design`` state, and the
        profile whose flange the ``Sd`` states wear.
    population : {"fleet", "single"}
        ``single`` gives the design profile alone.
    mix : dict, optional
        State label -> share, overriding the preset's; shares >= 0 summing to 1.

    Returns
    -------
    list of WheelState
    """
    if population == "single":
        return [WheelState("design", design_profile, None, 1.0)]
    if population != "fleet":
        raise ValueError(f"wheel_population must be one of fleet, single, got {population!r}")
    preset(vehicle)
    mix = DEFAULT_MIXES[vehicle] if mix is None else mix
    if not mix:
        raise ValueError("wheel mix: needs at least one wheel state")
    for label, share in mix.items():
        if not (isinstance(share, (int, float)) and 0.0 <= share <= 1.0):
            raise ValueError(f"wheel mix: share of {label!r} must lie in [0, 1], got {share!r}")
    total = sum(mix.values())
    if abs(total - 1.0) > 1e-6:
        raise ValueError(f"wheel mix: shares must sum to 1, got {total:g}")
    return [_state(label, design_profile, float(share)) for label, share in mix.items()
            if share > 0.0]
