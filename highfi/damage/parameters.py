"""``DamageParameters``: every calibratable value of the damage models in one place.

A calibration job changes values through ``dataclasses.replace`` or a JSON
document (``to_json`` / ``from_json``) without touching code.  Each field
carries its unit, its source and its allowed range in the dataclass field
metadata; ``SOURCES`` maps field names to sources, and
``parameter_table_markdown()`` renders the table that
``docs/damage_parameters.md`` lists (a test keeps the two identical).

Print the documentation table with::

    PYTHONPATH=. python -c "import highfi.damage as d; print(d.parameter_table_markdown(), end='')"
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields

from highfi.parameter_sets import check_fields, parameters_from_json, sourced
from highfi.parameter_sets import parameter_table_markdown as parameter_table

__all__ = ["DamageParameters", "SOURCES", "parameter_table_markdown"]

_JENDEL = "Jendel, Wear 253 (2002), dry wear map"
_USFD = "Lewis & Dwyer-Joyce (2004); Braghin et al., Wear 261 (2006)"
_BURSTOW = "Burstow, RSSB WLRM reports (2003, 2004)"


@dataclass(frozen=True)
class DamageParameters:
    """Calibratable constants of the wear, fatigue and crack-growth models.

    Defaults are the field-calibrated set: the published values, or the
    middle of a published range where the literature gives one, with the
    wear map scaled to field coefficients, its seizure region limited to
    sliding and its severe region to the work densities where rolling-sliding
    tests find it (``field_wear_factor``, ``seizure_slip_m_per_s``,
    ``severe_work_density_N_per_mm2``);
    :meth:`laboratory` is Jendel's map as published.  All values are plain floats; a name
    carries its unit unless the value is SI or dimensionless.  See
    ``docs/damage_parameters.md`` for the table of values and sources.
    """

    # Archard wear with Jendel's map (dimensionless wear coefficients k).
    jendel_k1: float = sourced(350e-4, "-", f"{_JENDEL}: 300-400e-4 (p > 0.8 H); middle",
                              lo=0.0)
    jendel_k2: float = sourced(5.5e-4, "-", f"{_JENDEL}: 1-10e-4 (v <= 0.2 m/s); middle",
                              lo=0.0)
    jendel_k3: float = sourced(35e-4, "-",
                              f"{_JENDEL}: 30-40e-4 (0.2 < v <= 0.7 m/s); middle", lo=0.0)
    jendel_k4: float = sourced(5.5e-4, "-", f"{_JENDEL}: 1-10e-4 (v > 0.7 m/s); middle",
                              lo=0.0)
    jendel_pressure_ratio: float = sourced(0.8, "-", f"{_JENDEL}: seizure region p > 0.8 H",
                                          lo=0.0, lo_open=True)
    jendel_v1_m_per_s: float = sourced(0.2, "m/s", f"{_JENDEL}: first slip-velocity boundary",
                                      lo=0.0, lo_open=True)
    jendel_v2_m_per_s: float = sourced(0.7, "m/s",
                                      f"{_JENDEL}: second slip-velocity boundary",
                                      lo=0.0, lo_open=True)
    jendel_velocity_band: float = sourced(1.5, "-",
                                         "magicwear's choice: each slip-velocity boundary is "
                                         "blended over [v/band, v*band]; 1 gives Jendel's step "
                                         "map", lo=1.0)
    jendel_pressure_band: float = sourced(1.1, "-",
                                         "magicwear's choice: the seizure boundary is blended "
                                         "over [0.8 H/band, 0.8 H*band]; 1 gives Jendel's step "
                                         "map", lo=1.0)
    field_wear_factor: float = sourced(
        0.25, "-", "the field set (the default) takes 0.25; 1 reproduces the laboratory map "
        "(DamageParameters.laboratory()): field Archard coefficients about 4x below "
        "pin-on-disc values from the same rail, Stockholm commuter curve R 300 m (Lewis & "
        "Olofsson, Wear 257 (2004) 721-729); allowed 0.05-1", lo=0.05, hi=1.0)
    seizure_slip_m_per_s: float = sourced(
        0.2, "m/s", "slip velocity above which the seizure region (p > 0.8 H) applies; 0 "
        "is Jendel's map (any slip, DamageParameters.laboratory()); the field set (the "
        "default) takes 0.2 m/s (magicwear's choice: "
        "Jendel's seizure data come from pin-on-disc sliding at 0.05-1.8 m/s and pressures "
        "at the edge of those tested, so high pressure at rolling slip keeps the map's "
        "slip-velocity regions); allowed 0-1 m/s", lo=0.0, hi=1.0)
    severe_work_density_N_per_mm2: float = sourced(
        10.4, "N/mm^2", "frictional work per rolled distance and contact area of a slipping "
        "cell (mu p s, s its local slip) above which the severe region (0.2-0.7 m/s of slip) "
        "of Jendel's map applies, blended over the slip-velocity band; the field set (the "
        "default) takes 10.4, the mild/severe transition in T-gamma/A of the USFD twin-disc "
        "tests of rail steel, which roll and slide as a wheel does (Lewis & Dwyer-Joyce "
        "2004; Braghin et al., Wear 261 (2006)), where Jendel's regions come from "
        "pin-on-disc sliding; 0 is Jendel's map (the slip velocity alone, "
        "DamageParameters.laboratory()); allowed 0-80", lo=0.0, hi=80.0)
    seizure_work_density_N_per_mm2: float = sourced(
        77.2, "N/mm^2", "frictional work density (mu p s) of a cell above which the seizure "
        "region (p > 0.8 H) of Jendel's map applies, blended over the slip-velocity band; "
        "the field set (the default) takes 77.2, the severe/catastrophic transition in "
        "T-gamma/A of the same USFD twin-disc tests (Lewis & Dwyer-Joyce 2004; Braghin et "
        "al., Wear 261 (2006)), the rolling-sliding counterpart of pin-on-disc seizure; 0 "
        "is Jendel's map (pressure alone, DamageParameters.laboratory()); allowed 0-200",
        lo=0.0, hi=200.0)
    wet_share: float = sourced(
        0.0, "-", "share of the days an unlubricated rail in the open is wet and wears at "
        "lubrication_wet; 0 by default in both sets because the field factor of Lewis & "
        "Olofsson (2004) already holds the natural lubrication of their site; a site with "
        "weather records sets it; allowed 0-1", lo=0.0, hi=1.0)
    lubrication_wet: float = sourced(0.25, "-",
                                    "Jendel, Wear 253 (2002): natural wet rail about 1/4 of dry "
                                    "(field vs pin-on-disc tests)", lo=0.0, hi=1.0,
                                    lo_open=True)
    lubrication_greased: float = sourced(1.0 / 500.0, "-",
                                        "Jendel (2002), Braghin et al. (2006): greased flange "
                                        "1/10 to 1/800; 1/500 as in the locomotive study",
                                        lo=0.0, hi=1.0, lo_open=True)
    # Energy (T-gamma) wear, USFD wear function.
    usfd_mild_slope_ug_per_m_N: float = sourced(5.3, "ug/(m N)",
                                               f"{_USFD}: mild regime 5.3 T/A", lo=0.0)
    usfd_severe_rate_ug_per_m_mm2: float = sourced(55.0, "ug/(m mm^2)",
                                                  f"{_USFD}: severe regime, constant",
                                                  lo=0.0)
    usfd_catastrophic_slope_ug_per_m_N: float = sourced(61.9, "ug/(m N)",
                                                       f"{_USFD}: catastrophic regime "
                                                       "61.9 T/A", lo=0.0)
    usfd_mild_limit_N_per_mm2: float = sourced(10.4, "N/mm^2",
                                              f"{_USFD}: mild/severe transition",
                                              lo=0.0, lo_open=True)
    usfd_severe_limit_N_per_mm2: float = sourced(77.2, "N/mm^2",
                                                f"{_USFD}: severe/catastrophic transition",
                                                lo=0.0, lo_open=True)
    steel_density_kg_per_m3: float = sourced(7850.0, "kg/m^3", "density of rail steel",
                                            lo=0.0, lo_open=True)
    # Material strength estimated from Brinell hardness.
    uts_per_HB_MPa: float = sourced(3.45, "MPa/HB",
                                   "Ekberg et al., FFEMS 25 (2002) usage; UTS ~ 3.45 HB MPa "
                                   "(hardness-strength estimate for the shakedown limit)",
                                   lo=0.0, lo_open=True)
    yield_to_uts: float = sourced(0.6, "-", "pearlitic rail steel: yield ~ 0.6 UTS", lo=0.0, hi=1.0,
                                 lo_open=True)
    reference_hardness_HB: float = sourced(260.0, "HB",
                                          f"{_BURSTOW}: normal-grade rail (R260) for which "
                                          "the damage function was fitted", lo=0.0,
                                          lo_open=True)
    # WLRM damage function (per axle passage, normal-grade rail).
    wlrm_threshold_N: float = sourced(15.0, "N", f"{_BURSTOW}: no damage below", lo=0.0)
    wlrm_peak_N: float = sourced(65.0, "N", f"{_BURSTOW}: peak of the damage function",
                                lo=0.0, lo_open=True)
    wlrm_zero_N: float = sourced(175.0, "N",
                                f"{_BURSTOW}: wear and RCF balance (damage 0)", lo=0.0,
                                lo_open=True)
    wlrm_peak_damage: float = sourced(1e-5, "1/passage",
                                     f"{_BURSTOW}: read off the damage-function figure",
                                     lo=0.0, lo_open=True)
    # Wear-corrected RCF index (iron-ore locomotive study).
    rcf_wear_onset_N: float = sourced(100.0, "N (J/m)",
                                     "iron-ore locomotive study (Hossein Nia et al., Wear "
                                     "338-339, 2015): E1", lo=0.0)
    rcf_wear_full_N: float = sourced(150.0, "N (J/m)",
                                    "iron-ore locomotive study (Hossein Nia et al., Wear "
                                    "338-339, 2015): E2", lo=0.0,
                                    lo_open=True)
    # Crack geometry and growth.
    crack_angle_deg: float = sourced(20.0, "deg",
                                    "Magel, RCF review (2011): cracks grow at 15-30 deg; ~20 deg",
                                    lo=0.0, hi=90.0, lo_open=True)
    si_threshold_factor: float = sourced(0.6, "-",
                                        "Dirks et al., FFEMS (2015); Kabo: SI "
                                        "counts shear traction above 0.6 k", lo=0.0)
    ei_threshold_N: float = sourced(15.0, "N",
                                   "Dirks et al., FFEMS (2015); Kabo: EI "
                                   "counts T-gamma above 15 N", lo=0.0)
    fatigue_alpha_si: float = sourced(4.0e10, "cycle/mm",
                                     "starting value for calibration: 1e-6 mm/cycle at "
                                     "SI = 200 MPa", lo=0.0, lo_open=True)
    fatigue_beta_si: float = sourced(2.0, "-", "starting value for calibration", lo=0.0,
                                    lo_open=True)
    fatigue_alpha_ei: float = sourced(1.09e6, "cycle/mm",
                                     "calibrated (highfi.damage.growth_calibration): depth "
                                     "growth equals the chain's wear at the WLRM's balance "
                                     "of 175 N, with the chain's wear under a patch's centre "
                                     "of 2.62e-8 mm per N of T-gamma and passage (median "
                                     "over 15-200 N, benchmarks/bench_crack_calibration.py)",
                                     lo=0.0, lo_open=True)
    fatigue_beta_ei: float = sourced(0.528, "-",
                                    "calibrated (highfi.damage.growth_calibration): growth "
                                    "net of a wear proportional to T-gamma peaks at the "
                                    "WLRM's 65 N (Burstow)", lo=0.0, lo_open=True)

    def __post_init__(self):
        check_fields(self)
        for low, high in (("jendel_v1_m_per_s", "jendel_v2_m_per_s"),
                          ("usfd_mild_limit_N_per_mm2", "usfd_severe_limit_N_per_mm2"),
                          ("wlrm_threshold_N", "wlrm_peak_N"), ("wlrm_peak_N", "wlrm_zero_N"),
                          ("rcf_wear_onset_N", "rcf_wear_full_N")):
            if not getattr(self, low) < getattr(self, high):
                raise ValueError(f"DamageParameters: {low} must be < {high}, got "
                                 f"{getattr(self, low)!r} >= {getattr(self, high)!r}")
        if not self.jendel_v1_m_per_s * self.jendel_velocity_band \
                < self.jendel_v2_m_per_s / self.jendel_velocity_band:
            raise ValueError("DamageParameters: jendel_velocity_band must keep the two "
                             "slip-velocity bands apart (v1 * band < v2 / band), got "
                             f"{self.jendel_velocity_band!r}")

    @classmethod
    def laboratory(cls) -> DamageParameters:
        """Jendel's published map as measured on pin-on-disc (no field factor, seizure
        and severe wear by slip velocity alone): the values of the seeds' published
        simulations."""
        return cls(field_wear_factor=1.0, seizure_slip_m_per_s=0.0,
                   severe_work_density_N_per_mm2=0.0, seizure_work_density_N_per_mm2=0.0)

    @classmethod
    def field(cls) -> DamageParameters:
        """The field-calibrated set, the defaults: Jendel's map times the field factor
        0.25 of Lewis and Olofsson (2004), seizure only above 0.2 m/s of slip and
        77.2 N/mm^2 of frictional work density, the severe region only above 10.4
        N/mm^2 (see the fields' sources and ``docs/damage_parameters.md``)."""
        return cls()

    def to_json(self, indent: int | None = 2) -> str:
        """The parameter values as a JSON object (field name -> number)."""
        return json.dumps(asdict(self), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> DamageParameters:
        """Parameters from a JSON object; keys left out keep their defaults.

        Unknown keys and values that are not numbers are rejected with a
        one-line ``ValueError`` naming the key; out-of-range values are
        rejected by the constructor.
        """
        return parameters_from_json(cls, text)


SOURCES: dict[str, str] = {f.name: f.metadata["source"] for f in fields(DamageParameters)}


def parameter_table_markdown() -> str:
    """The Markdown table of every field: name, default, unit and source."""
    return parameter_table(DamageParameters)
