"""``ModelAssumptions``: the vehicle-independent assumptions of a curving scenario.

Where a scenario's inputs (:mod:`highfi.inputs`) say what is simulated, these
say how the model treats it: where the rail head ends and the gauge corner
begins, how slippery a greased gauge face is, how much adhesion a driven axle
leaves for curving.  They are a parameter set with a unit, a source and a
range per value, like :class:`highfi.damage.DamageParameters`, and
:func:`highfi.simulate` takes them as ``assumptions=``.  The table of values
is ``docs/model_assumptions.md`` (a test keeps it identical to
:func:`parameter_table_markdown`).

Examples
--------
>>> from highfi.assumptions import ModelAssumptions
>>> ModelAssumptions().greased_friction
0.1
>>> ModelAssumptions(gauge_angle_rad=0.7)
Traceback (most recent call last):
...
ValueError: ModelAssumptions: gauge_angle_rad must be < flange_angle_rad, got 0.7 >= 0.6

References
----------
.. [1] U. Olofsson and R. Lewis, "Tribology of the wheel-rail contact", in
   S. Iwnicki (ed.), *Handbook of Railway Vehicle Dynamics*, CRC Press,
   2006, chapter 5, doi:10.1201/9781420004892.
.. [2] F. Prahl, "Why a healthy wheel/rail interface is essential to your
   bottom line", Mass Transit 31(3), 2005, 54-58 (gauge-face lubrication to
   a friction below 0.2, rail top 0.3-0.4).
.. [3] EN 13715:2020, Railway applications - Wheelsets and bogies - Wheels -
   Tread profile (the S1002 flange flank at 70 degrees).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from highfi.parameter_sets import (check_fields, parameter_table_markdown as _table,
                                   parameters_from_json, sourced)

__all__ = ["ModelAssumptions", "parameter_table_markdown"]


@dataclass(frozen=True)
class ModelAssumptions:
    """Vehicle-independent assumptions of the quasi-static curving scenario.

    Attributes
    ----------
    gauge_angle_rad : float
        Contact angle about which a contact passes from the rail head to the
        gauge corner [rad]; greased-gauge friction and wear apply above it,
        blended over +-0.1 rad (:func:`highfi.curving.gauge_weight`).
    flange_angle_rad : float
        Contact angle above which a contact counts as flange contact [rad].
    greased_friction : float
        Coefficient of friction on a greased gauge corner and face.
    traction_adhesion_share : float
        Largest share of the rail-top friction a driven axle uses for
        tractive effort in the curve (traction control keeps the rest).
    scatter_nodes : float
        Number of lateral offsets over which the contact scatter is
        integrated (:func:`highfi.scatter.offset_nodes`), a whole number.
    scatter_follows_curve : float
        1: the straight-track offsets are mapped onto each wheel state's
        rolling-radius difference in the curve (:mod:`highfi.scatter_shape`);
        0: they are applied as they are, a normal distribution about the
        equilibrium.
    scatter_stretch_max : float
        Largest ratio of a mapped offset to its straight-track offset
        (:func:`highfi.scatter_shape.curve_offsets_mm`).
    scatter_resteers : float
        0: at each offset of the scatter the wheelsets keep their
        equilibrium's yaw angles and only their spins are solved again; 1:
        their yaw angles are solved again too, the bogie re-steering
        quasi-statically at every offset (:mod:`highfi.curving.offsets`).
    """

    gauge_angle_rad: float = sourced(
        0.35, "rad", "magicwear's choice: 20 deg; on the UIC60 inclined 1:40 the 13 mm "
        "gauge-corner radius takes over from the 80 mm one at 0.25-0.3 rad, where the "
        "+-0.1 rad blend begins", lo=0.0, hi=1.2, lo_open=True)
    flange_angle_rad: float = sourced(
        0.6, "rad", "magicwear's choice: 34 deg, above gauge-corner contacts (0.3-0.45 rad "
        "on UIC60) and below the S1002 flange flank's 70 deg (EN 13715)", lo=0.0, hi=1.3,
        lo_open=True)
    greased_friction: float = sourced(
        0.1, "-", "Olofsson and Lewis (2006): lubricated flange about 0.1; gauge-face "
        "lubrication aims below 0.2 (Prahl 2005)", lo=0.0, hi=1.0, lo_open=True)
    traction_adhesion_share: float = sourced(
        1.0 / 3.0, "-", "magicwear's choice: traction control keeps two thirds of the "
        "adhesion in reserve in curves", lo=0.0, hi=1.0)
    scatter_nodes: float = sourced(
        7.0, "-", "magicwear's choice: seven equally likely offsets keep neighbouring "
        "wear bands within a patch width of each other up to 3 mm of scatter (the scatter "
        "table's largest)", lo=1.0, hi=41.0)
    scatter_follows_curve: float = sourced(
        1.0, "-", "magicwear's choice, against the time-domain tier: in curves the leading "
        "wheelset's shift spreads by 0.01-1.2 mm (passenger, QN1, R 800-2500 m) against 1.14 mm "
        "on straight track, compressed on the flange side", lo=0.0, hi=1.0)
    scatter_stretch_max: float = sourced(
        1.5, "-", "magicwear's choice, against the time-domain tier: wide curves' spreads reach "
        "1.3-1.45 times the straight track's (QN1, R4000: passenger 1.45 against 1.14 mm, "
        "freight 2.62 against 1.82)",
        lo=1.0, hi=5.0)
    scatter_resteers: float = sourced(
        0.0, "-", "magicwear's choice, against the time-domain tier: at a given shift to the "
        "rails the leading wheelset's mean angle of attack stays at its equilibrium's (QN1, "
        "every preset); with the yaws held the quasi-static T-gamma of 417 default-space "
        "scenarios lies x0.98 from the tier's in the median (log-ratio standard deviation "
        "0.42), re-steered x1.64 (1.33)", lo=0.0, hi=1.0)

    def __post_init__(self):
        check_fields(self)
        if self.scatter_nodes != int(self.scatter_nodes):
            raise ValueError("ModelAssumptions: scatter_nodes must be a whole number, got "
                             f"{self.scatter_nodes!r}")
        for name in ("scatter_follows_curve", "scatter_resteers"):
            if getattr(self, name) not in (0.0, 1.0):
                raise ValueError(f"ModelAssumptions: {name} must be 0 or 1, got "
                                 f"{getattr(self, name)!r}")
        if not self.gauge_angle_rad < self.flange_angle_rad:
            raise ValueError("ModelAssumptions: gauge_angle_rad must be < flange_angle_rad, "
                             f"got {self.gauge_angle_rad!r} >= {self.flange_angle_rad!r}")

    @classmethod
    def from_json(cls, text: str) -> ModelAssumptions:
        """Assumptions from a JSON object; keys left out keep their defaults."""
        return parameters_from_json(cls, text)

    @property
    def sources(self) -> dict[str, str]:
        """Field name -> source."""
        return {f.name: f.metadata["source"] for f in fields(self)}


def parameter_table_markdown() -> str:
    """The Markdown table of every assumption: name, default, unit and source."""
    return _table(ModelAssumptions)
