"""Damage per axle passage and its rates: wear, rolling contact fatigue, cracks.

The models consume the per-cell FASTSIM solution (``highfi.fastsim``) and
the contact totals, and are small functions of arrays in SI units unless a
name carries another unit (``_mm``, ``_mm2``, ``_N``, ``_MGT`` ...).  Every
calibratable constant lives in one ``DamageParameters`` object; each model
takes ``params=None`` meaning the published defaults.

Modules, one job each:

- ``tgamma``: the wear number T-gamma, with and without spin;
- ``archard``: Archard local wear with Jendel's wear map and lubrication;
- ``energy_wear``: the USFD energy wear function;
- ``wear_profile``: the per-strip wear result both wear models return;
- ``shakedown``: the surface fatigue index FI_surf;
- ``wlrm``: the WLRM damage function, grade scaling and Miner accumulation;
- ``lateral``: where damage lands across the rail head (5 mm bins);
- ``rcf_index``: the wear-corrected RCF index;
- ``fatigue_growth`` and ``growth_table``: crack growth after initiation;
- ``growth_calibration``: the growth law calibrated to the WLRM's turning points;
- ``crack_geometry``: crack depth, wear truncation and severity;
- ``traffic``: rates per MGT of a traffic mix and the magic wear rate;
- ``materials``: strength estimated from hardness;
- ``parameters``: ``DamageParameters`` and the sources of its defaults.
"""

from importlib import import_module

# ``tgamma`` is a function named as its module: bound here, eagerly, so that a
# later import of the submodule cannot shadow the function (the module is light).
from highfi.damage.tgamma import patch_tgamma, tgamma

#: Public name -> the submodule that defines it.  Submodules load on first use,
#: so a caller that needs only crack geometry does not compile the Numba kernels.
_EXPORTS = {
    "DamageParameters": "parameters", "SOURCES": "parameters",
    "parameter_table_markdown": "parameters",
    "LUBRICATION": "archard", "lubrication_factor": "archard",
    "jendel_wear_coefficient": "archard", "archard_wear": "archard",
    "usfd_wear_rate": "energy_wear", "usfd_wear": "energy_wear",
    "WearProfile": "wear_profile",
    "fi_surf": "shakedown",
    "wlrm_damage": "wlrm", "wlrm_grade_factor": "wlrm", "accumulate_damage": "wlrm",
    "LateralDistribution": "lateral", "distribute_damage_laterally": "lateral",
    "rcf_wear_factor": "rcf_index", "wear_corrected_rcf_index": "rcf_index",
    "stress_index_Pa": "fatigue_growth", "energy_index_N": "fatigue_growth",
    "fatigue_crack_growth_mm": "fatigue_growth",
    "GrowthEntry": "growth_table", "GrowthTable": "growth_table",
    "load_growth_table": "growth_table", "table_crack_growth_mm": "growth_table",
    "wlrm_consistent_beta": "growth_calibration", "wlrm_consistent_alpha": "growth_calibration",
    "crack_depth_mm": "crack_geometry", "wear_to_remove_crack_mm": "crack_geometry",
    "crack_surface_length_mm": "crack_geometry", "net_crack_growth": "crack_geometry",
    "severity_category": "crack_geometry", "SEVERITY_LIMITS_MM": "crack_geometry",
    "PassageDamage": "traffic", "TrafficRates": "traffic", "traffic_rates": "traffic",
    "axle_passages_per_MGT": "traffic",
    "BRINELL_TO_PA": "materials", "hardness_pa": "materials",
    "tensile_strength_Pa": "materials", "yield_strength_Pa": "materials",
    "shear_yield_Pa": "materials", "grade_strength_Pa": "materials",
}

__all__ = ["tgamma", "patch_tgamma", *_EXPORTS]


def __getattr__(name):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'highfi.damage' has no attribute {name!r}")
    value = getattr(import_module(f"highfi.damage.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
