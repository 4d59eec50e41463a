"""A curving scenario in practical units, checked against :data:`highfi.inputs.INPUTS`.

This module imports no Numba kernel: building and checking a
:class:`Scenario` is cheap, so the planner, the service and the DOE can
validate inputs without loading the simulator.  :func:`highfi.simulate`
runs one.

Examples
--------
>>> from highfi.scenario import Scenario
>>> s = Scenario(vehicle="freight", radius_m=600.0, cant_mm=100.0, speed_kmh=80.0)
>>> s.axle_load_kN                       # the preset's 22.5 t
220.725
>>> round(s.lateral_acceleration_m_per_s2, 3)
0.169
>>> Scenario(hardness_HB=600.0)
Traceback (most recent call last):
...
ValueError: hardness_HB must lie in [150, 500] HB, got 600.0
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import pandas as pd

from highfi.constants import GRAVITY_M_PER_S2, TRACK_BASE_M
from highfi.inputs import INPUTS, TRACK_QUALITY_DEFAULT, VEHICLE_DEFAULT
from highfi.scatter import lateral_sigma_for
from highfi.vehicle import preset

__all__ = ["Scenario", "ScenarioResult"]


def _default(name: str):
    """The declared default of input ``name``; None where the preset or the class gives it."""
    default = INPUTS[name].default
    return None if default in (VEHICLE_DEFAULT, TRACK_QUALITY_DEFAULT) else default


# The inputs a vehicle preset supplies when a scenario leaves them out, from
# the preset's SI values.
_FROM_VEHICLE = {
    "axle_load_kN": lambda vehicle: vehicle.axle_load_N / 1e3,
    "kx_MN_per_m": lambda vehicle: vehicle.kx_N_per_m / 1e6,
    "ky_MN_per_m": lambda vehicle: vehicle.ky_N_per_m / 1e6,
}


@dataclass(frozen=True)
class Scenario:
    """A curving scenario in practical units.

    Every field is an input of :data:`highfi.inputs.INPUTS`, which holds its
    unit, domain, default and meaning; the constructor checks each against
    it and raises a one-line ``ValueError`` naming the field and its domain.

    Attributes
    ----------
    vehicle : str
        Vehicle preset (:mod:`highfi.vehicle`).
    axle_load_kN, kx_MN_per_m, ky_MN_per_m : float or None
        Axle load and primary stiffness per axlebox; None takes the preset's.
    radius_m : float
        Curve radius [m], ``inf`` for straight track; the curve's outer rail
        is the high rail.
    speed_kmh : float
        Speed [km/h].
    cant_mm : float
        Cant (superelevation) [mm].
    friction : float
        Coefficient of friction on the rail top.
    hardness_HB : float
        Rail hardness [HB].
    rail_wear_mm : float
        Vertical crown wear of the rail [mm].
    lateral_sigma_mm : float or None
        Standard deviation of the lateral offset between wheelset and rail
        [mm] over which the damage is integrated (:mod:`highfi.scatter`);
        None takes the vehicle preset's value for the track quality class
        from the scatter table (calibrated by the time-domain tier).
    lubrication : {"dry", "wet", "greased"}
        Rail state: ``wet`` scales wear as a natural wet rail; ``greased``
        lubricates the gauge corner and face (the greased friction of
        :class:`highfi.assumptions.ModelAssumptions` there and the
        greased-flange wear factor).
    rail_profile, wheel_profile : str
        Profile names or files (:func:`highfi.profiles.profile_from_spec`).
    rail_state : {"new", "run_in"}
        ``new``: ``rail_profile`` with ``rail_wear_mm`` of crown wear, the
        same for both rails; ``run_in``: the high and the low rail after
        ``run_in_mgt`` of the scenario's own traffic, worn from the new
        rail by :func:`highfi.evolve` (:mod:`highfi.run_in`).
    run_in_mgt : float
        Traffic that runs the rails in [MGT], where ``rail_state`` is ``run_in``.
    track_quality : {"ideal", "QN1", "QN2", "QN3"}
        Track quality class: ``ideal`` (no scatter) or UIC 518's; sets
        ``lateral_sigma_mm`` when that is None.
    wheel_population : {"fleet", "single"}
        ``fleet`` runs the axles on the preset's mix of new and worn wheels
        (:mod:`highfi.wheel_population`), ``single`` every axle on ``wheel_profile``.
    normal : {"hertz", "non-hertzian"}
        Normal-contact model of the damage patches (:func:`highfi.contact.contact_patch`):
        Hertz's ellipse, or the non-Hertzian patch from the profiles'
        separation (:mod:`highfi.nonhertz`).  The curving equilibrium itself
        uses Hertz's ellipses in both cases.
    tangential : {"fastsim", "exact"}
        Tangential-contact model of the damage patches: FASTSIM, or Kalker's
        exact half-space theory on a 20 x 20 grid (:mod:`highfi.halfspace`,
        about half a second a patch).  The equilibrium uses FASTSIM in both.
    """

    vehicle: str = _default("vehicle")
    axle_load_kN: float | None = _default("axle_load_kN")
    radius_m: float = _default("radius_m")
    speed_kmh: float = _default("speed_kmh")
    kx_MN_per_m: float | None = _default("kx_MN_per_m")
    ky_MN_per_m: float | None = _default("ky_MN_per_m")
    cant_mm: float = _default("cant_mm")
    friction: float = _default("friction")
    hardness_HB: float = _default("hardness_HB")
    rail_wear_mm: float = _default("rail_wear_mm")
    lateral_sigma_mm: float | None = _default("lateral_sigma_mm")
    lubrication: str = _default("lubrication")
    track_quality: str = _default("track_quality")
    wheel_population: str = _default("wheel_population")
    rail_profile: str = _default("rail_profile")
    rail_state: str = _default("rail_state")
    run_in_mgt: float = _default("run_in_mgt")
    wheel_profile: str = _default("wheel_profile")
    normal: str = _default("normal")
    tangential: str = _default("tangential")

    def __post_init__(self):
        vehicle = preset(INPUTS["vehicle"].check(self.vehicle))
        for name, spec in INPUTS.items():
            value = getattr(self, name)
            if value is None and name in _FROM_VEHICLE:
                value = _FROM_VEHICLE[name](vehicle)
            elif value is None and name == "lateral_sigma_mm":
                value = lateral_sigma_for(self.track_quality, self.vehicle)
            object.__setattr__(self, name, spec.check(value))

    @property
    def curvature_per_m(self) -> float:
        """Track curvature ``1 / R`` [1/m], 0 on straight track."""
        return 0.0 if math.isinf(self.radius_m) else 1.0 / self.radius_m

    @property
    def speed_m_per_s(self) -> float:
        """Speed [m/s]."""
        return self.speed_kmh / 3.6

    @property
    def lateral_acceleration_m_per_s2(self) -> float:
        """Unbalanced lateral acceleration ``V^2 / R - g h / s`` [m/s^2] (EN 13803)."""
        return (self.speed_m_per_s ** 2 * self.curvature_per_m
                - GRAVITY_M_PER_S2 * self.cant_mm * 1e-3 / TRACK_BASE_M)

    def to_dict(self) -> dict:
        """The inputs as a flat record."""
        return asdict(self)


@dataclass
class ScenarioResult:
    """Results of one scenario; :meth:`to_dict` gives a flat record with units in the names.

    Attributes
    ----------
    scenario : Scenario
    values : dict
        Result name (unit in the name) -> value; also readable as attributes.
    converged : bool
        Whether every curving equilibrium and every offset state was found.
    residual : float
        Largest scaled residual of the equilibria.
    iterations : int
        Iterations of the curving solver's local method, every wheel state,
        start and continuation step together (:func:`highfi.curving.solve_curving`).
    timing_ms : dict
        Milliseconds spent in the geometry, the equilibria and the damage.
    equilibria : list of dict
        Per wheel state: the ``wheel`` (:class:`highfi.wheel_population.WheelState`),
        the equilibrium ``state``, its contact ``points``, ``iterations`` and ``residual``.
    node_records : list of dict
        Per wheel state and offset of the contact scatter: the wheel's label,
        ``offset_mm`` (from the equilibrium, as mapped onto the curve by
        :mod:`highfi.scatter_shape`, before the flange limit), ``weight``
        (probability), the leading wheelset's ``shift_mm`` and
        ``angle_of_attack_mrad`` (its yaw: the equilibrium's unless
        ``ModelAssumptions.scatter_resteers``), whether the offset state's
        balances were found (``converged``, ``residual``) and the wheel results (T-gamma,
        FI_surf, flange contact, Y/Q).
    wear_depth_mm : dict
        ``"high"`` and ``"low"``: the expected wear depth per axle passage
        across the rail head [mm] on :data:`highfi.rail_damage.RAIL_GRID_MM`.
    """

    scenario: Scenario
    values: dict
    converged: bool
    residual: float
    iterations: int
    timing_ms: dict = field(default_factory=dict)
    equilibria: list = field(default_factory=list)
    node_records: list = field(default_factory=list)
    wear_depth_mm: dict = field(default_factory=dict)

    def __getattr__(self, name):
        values = self.__dict__.get("values", {})
        if name in values:
            return values[name]
        raise AttributeError(name)

    @property
    def contacts(self) -> pd.DataFrame:
        """One row per loaded contact point of each wheel state's equilibrium."""
        from highfi.curving.model import POINT_FIELDS

        records = []
        for equilibrium in self.equilibria:
            points = equilibrium["points"]
            for i, axle in enumerate(("leading", "trailing")):
                for s, rail in enumerate(("high", "low")):
                    for k in range(2):
                        if points[i, s, k, 0] > 0:
                            records.append({"wheel": equilibrium["wheel"].label,
                                            "wheelset": axle, "rail": rail, "point": k,
                                            **dict(zip(POINT_FIELDS[1:], points[i, s, k, 1:]))})
        return pd.DataFrame.from_records(records)

    @property
    def nodes(self) -> pd.DataFrame:
        """:attr:`node_records` as a table, one row per wheel state and offset."""
        return pd.DataFrame.from_records(self.node_records)

    def to_dict(self) -> dict:
        """Inputs, results and the solver's status as one flat record."""
        return {**self.scenario.to_dict(), **self.values, "converged": self.converged,
                "residual": self.residual, "iterations": self.iterations}
