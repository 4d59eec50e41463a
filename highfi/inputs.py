"""The simulator's inputs, declared once: name, unit, domain, values, default, meaning.

:data:`INPUTS` lists every field of :class:`highfi.scenario.Scenario` in the
column order of a simulated dataset.  Everything that checks a scenario
input is built from it: the ``Scenario`` constructor, the DOE spec parser
(:mod:`highfi.doe.space`, which rejects a range outside the domain when the
spec loads), the curve-network validator's columns that feed the
simulator (:mod:`planner.network`), and the query service's schema.  The
module imports no Numba kernel, so validation stays light, and it follows
scikit-learn's ``_parameter_constraints``: the constraint is data, the
checking is one function.

The domains are where the models are valid, not where a design of
experiments samples: a DOE spec narrows them.

Examples
--------
>>> from highfi.inputs import INPUTS
>>> INPUTS["hardness_HB"].domain()
'[150, 500] HB'
>>> INPUTS["friction"].check(0.3)
0.3
>>> INPUTS["lubrication"].check("oiled")
Traceback (most recent call last):
...
ValueError: lubrication must be one of dry, wet, greased, got 'oiled'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from highfi.vehicle import PRESETS

__all__ = ["NumericInput", "CategoricalInput", "INPUTS", "INPUT_COLUMNS", "DOE_INPUTS",
           "OPTIONAL_INPUTS", "LUBRICATION_STATES", "NORMAL_MODELS", "TANGENTIAL_MODELS",
           "TRACK_QUALITY_CLASSES", "WHEEL_POPULATIONS", "VEHICLE_DEFAULT", "TRACK_QUALITY_DEFAULT",
           "input_table_markdown"]

#: Lubrication states of the rail: ``dry``; ``wet`` (natural moisture, lower
#: rail-top wear); ``greased`` (gauge-face lubrication: greased-flange
#: friction and wear on the gauge corner and face).
LUBRICATION_STATES = ("dry", "wet", "greased")
#: Normal-contact models of the damage patches: Hertz's ellipse from the
#: curvatures at the contact point, or the non-Hertzian patch from the
#: profiles' separation across it (:mod:`highfi.nonhertz`).
NORMAL_MODELS = ("hertz", "non-hertzian")
#: Tangential-contact models: Kalker's FASTSIM (three flexibilities), or
#: Kalker's exact half-space theory of steady rolling (:mod:`highfi.halfspace`),
#: which resolves spin-dominated contacts at a thousand times the cost.
TANGENTIAL_MODELS = ("fastsim", "exact")
#: Track quality classes: ``ideal`` (no irregularities: every axle on its
#: quasi-static position) and UIC 518 / EN 14363's QN1, QN2 and QN3 (QN1
#: better than QN2, QN3 beyond QN2); each sets the default contact scatter
#: (:mod:`highfi.scatter`).
TRACK_QUALITY_CLASSES = ("ideal", "QN1", "QN2", "QN3")
#: Wheel states the axles run on: ``fleet``, the vehicle preset's documented
#: mix of new and worn wheels (:mod:`highfi.wheel_population`); ``single``,
#: every axle on ``wheel_profile``.
WHEEL_POPULATIONS = ("fleet", "single")
#: Rail states of a scenario: the rail as laid or ground (``rail_profile``
#: with ``rail_wear_mm`` of crown wear); that rail run in by ``run_in_mgt``
#: of the vehicle preset's reference traffic, from the shipped run-in table
#: (:mod:`highfi.run_in_table`, milliseconds); or run in by the scenario's
#: own traffic (:mod:`highfi.run_in`, tens of seconds, cached).
RAIL_STATES = ("new", "run_in", "run_in_own")
#: Marks an input whose default is the vehicle preset's own value.
VEHICLE_DEFAULT = "vehicle preset"
#: Marks an input whose default follows from the scenario's track quality class.
TRACK_QUALITY_DEFAULT = "track quality class"


@dataclass(frozen=True)
class NumericInput:
    """A numeric input: its unit, its domain and its default.

    Attributes
    ----------
    name : str
        Field and column name, unit included (``radius_m``).
    unit : str
        The unit of the name (``"m"``; ``"-"`` for a pure number).
    low, high : float
        Domain bounds; ``low_open`` / ``high_open`` exclude them.
    default : float or str
        The value a scenario takes when the input is not given, or
        :data:`VEHICLE_DEFAULT` when it is the vehicle preset's.
    description : str
        What the input is, for documentation and error messages.
    doe : bool
        Whether a DOE spec declares it.
    optional : bool
        Whether a DOE spec may leave it out.
    """

    name: str
    unit: str
    low: float
    high: float
    low_open: bool
    high_open: bool
    default: float | str
    description: str
    doe: bool = True
    optional: bool = False

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the domain (False for NaN)."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def interval(self) -> str:
        """The domain as an interval, e.g. ``(0, 1]``."""
        return (f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.high_open else ']'}")

    def domain(self) -> str:
        """The interval with the unit, e.g. ``(0, 600] kN``."""
        return self.interval() if self.unit == "-" else f"{self.interval()} {self.unit}"

    def check(self, value) -> float:
        """``value`` as a float, or a one-line ``ValueError`` naming the domain."""
        if isinstance(value, bool):
            raise ValueError(f"{self.name} must be a number, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{self.name} must be a number, got {value!r}") from None
        if not self.contains(number):
            raise ValueError(f"{self.name} must lie in {self.domain()}, got {value!r}")
        return number


@dataclass(frozen=True)
class CategoricalInput:
    """A categorical input.

    Attributes
    ----------
    name : str
    values : tuple of str or None
        The allowed values; None for free text (a profile name or file, which
        :func:`highfi.profiles.profile_from_spec` resolves).
    default : str
    description : str
    doe : bool
        Whether a DOE spec may sample or fix it.
    optional : bool
        Whether a DOE spec may leave it out.
    """

    name: str
    values: tuple[str, ...] | None
    default: str
    description: str
    doe: bool = True
    optional: bool = False

    def allowed(self) -> tuple[str, ...] | None:
        """The values the simulator accepts (None: any non-empty text)."""
        return self.values

    def check(self, value) -> str:
        """``value`` if allowed, or a one-line ``ValueError`` listing what is."""
        if self.values is None:
            if not isinstance(value, str) or not value.strip():
                raise ValueError(f"{self.name} must be a non-empty name, got {value!r}")
        elif value not in self.values:
            raise ValueError(f"{self.name} must be one of {', '.join(self.values)}, "
                             f"got {value!r}")
        return value


Input = NumericInput | CategoricalInput

#: Every input of :class:`highfi.scenario.Scenario` and ``simulate_batch``,
#: in the column order of a simulated dataset.
INPUTS: dict[str, Input] = {spec.name: spec for spec in (
    NumericInput("axle_load_kN", "kN", 0.0, 600.0, True, False, VEHICLE_DEFAULT,
                 "static axle load, wheelset included"),
    NumericInput("radius_m", "m", 50.0, math.inf, False, False, math.inf,
                 "curve radius, inf for straight track; the outer rail is the high rail"),
    NumericInput("speed_kmh", "km/h", 0.0, 400.0, True, False, 80.0, "vehicle speed"),
    NumericInput("kx_MN_per_m", "MN/m", 0.0, 1000.0, True, False, VEHICLE_DEFAULT,
                 "primary longitudinal stiffness per axlebox"),
    NumericInput("ky_MN_per_m", "MN/m", 0.0, 1000.0, True, False, VEHICLE_DEFAULT,
                 "primary lateral stiffness per axlebox"),
    NumericInput("cant_mm", "mm", 0.0, 200.0, False, False, 0.0,
                 "installed cant (superelevation)"),
    NumericInput("friction", "-", 0.0, 1.0, True, False, 0.4,
                 "coefficient of friction on the rail top"),
    NumericInput("hardness_HB", "HB", 150.0, 500.0, False, False, 280.0,
                 "rail head hardness (R260 about 260-300, R350HT about 350-390)"),
    NumericInput("rail_wear_mm", "mm", 0.0, 15.0, False, False, 0.0,
                 "vertical crown wear of the rail"),
    NumericInput("lateral_sigma_mm", "mm", 0.0, 10.0, False, False, TRACK_QUALITY_DEFAULT,
                 "standard deviation of the lateral offset between wheelset and rail "
                 "(contact scatter); 0 runs every axle on its quasi-static position",
                 optional=True),
    NumericInput("run_in_mgt", "MGT", 0.0, 50.0, True, False, 5.0,
                 "traffic that runs the rails in where rail_state is run_in (the table's 5 MGT) or "
                 "run_in_own; a run-in ends sooner where 0.3 mm is worn at the deepest",
                 doe=False, optional=True),
    CategoricalInput("vehicle", tuple(PRESETS), "passenger",
                     "vehicle preset (highfi.vehicle)"),
    CategoricalInput("lubrication", LUBRICATION_STATES, "dry",
                     "rail state: wet scales wear as a natural wet rail; greased lubricates "
                     "the gauge corner and face", optional=True),
    CategoricalInput("track_quality", TRACK_QUALITY_CLASSES, "QN1",
                     "track quality class; sets lateral_sigma_mm where that is not given",
                     optional=True),
    CategoricalInput("wheel_population", WHEEL_POPULATIONS, "fleet",
                     "fleet: the preset's mix of new and worn wheels; single: every axle on "
                     "wheel_profile", doe=False, optional=True),
    CategoricalInput("rail_profile", None, "UIC60", "rail profile name or file",
                     doe=False, optional=True),
    CategoricalInput("rail_state", RAIL_STATES, "run_in",
                     "new: rail_profile with rail_wear_mm of crown wear; run_in: that rail "
                     "after run_in_mgt of the vehicle's reference traffic (the shipped table, "
                     "highfi.run_in_table); run_in_own: after run_in_mgt of the scenario's "
                     "own traffic (highfi.run_in)",
                     doe=False, optional=True),
    CategoricalInput("wheel_profile", None, "S1002", "wheel profile name or file",
                     doe=False, optional=True),
    CategoricalInput("normal", NORMAL_MODELS, "hertz",
                     "normal-contact model of the damage patches", doe=False, optional=True),
    CategoricalInput("tangential", TANGENTIAL_MODELS, "fastsim",
                     "tangential-contact model of the damage patches", doe=False,
                     optional=True),
)}

#: Input columns of ``simulate_batch``, in order.
INPUT_COLUMNS = tuple(INPUTS)
#: The inputs a DOE spec declares, in the dataset's column order.
DOE_INPUTS = {name: spec for name, spec in INPUTS.items() if spec.doe}
#: Inputs a DOE spec may leave out (they take their defaults).
OPTIONAL_INPUTS = frozenset(name for name, spec in DOE_INPUTS.items() if spec.optional)


def input_table_markdown() -> str:
    """The Markdown table of every input: name, unit, domain or values, default, meaning."""
    lines = ["| input | unit | domain or values | default | meaning |", "|---|---|---|---|---|"]
    for spec in INPUTS.values():
        if isinstance(spec, NumericInput):
            unit, domain = spec.unit, spec.interval()
            default = spec.default if isinstance(spec.default, str) else f"{spec.default:g}"
        else:
            unit = "-"
            domain = ", ".join(spec.values) if spec.values else "a shipped name or a file"
            default = spec.default
        lines.append(f"| `{spec.name}` | {unit} | {domain} | {default} | {spec.description} |")
    return "\n".join(lines) + "\n"
