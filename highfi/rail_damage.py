"""From the contact points of the equilibria to per-rail damage: patches, sums, rates.

Each loaded contact point is recomputed on the fine grid
(:func:`highfi.contact.contact_patch`) and given to the damage models of
:mod:`highfi.damage` (:func:`patches_damage`, all the points of one
wheelset state at a time).  :class:`RailDamage` sums one
rail's patches over the wheel states, the offsets of the contact scatter
and the bogie's axles into expectations per axle passage, and reduces them
to its results per passage and per MGT; :func:`wheel_results` summarises
one wheel's patches.

Reductions
----------
T-gamma sums a wheel's contact patches, FI_surf is their maximum.  The wear
depth and the crack growth per axle passage are accumulated across the
rail head on the :data:`RAIL_GRID_MM` grid of the rail profile's lateral
coordinate; ``wear_depth_max_mm`` is the deepest wear.  The rail's crack
growth is the fastest across the head (the fatigue model with the energy
index), and the natural wear that truncates it is the wear depth averaged
across the head with the crack growth as the weight: the wear that the
growing cracks see, so that the magic wear rate and the artificial removal
compare the growth and the wear of the same cracks.  ``critical_y_mm`` is
the growth-weighted mean position of the cracks.  Reading the wear at the
single fastest-growing point instead makes the natural wear jump where two
contact bands grow cracks alike (x1.7 between neighbours of a 2 % radius
sweep, x1.04 to x1.4 with the weighting; ``benchmarks/bench_realism.py``).
Where no crack grows, the natural wear is the deepest wear.  Worn
area and damage index are expectations over every patch.  Per-MGT rates
are for traffic of this vehicle alone (:func:`highfi.damage.traffic_rates`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from highfi.assumptions import ModelAssumptions
from highfi.constants import GRAVITY_M_PER_S2
from highfi.contact import contact_patch
from highfi.curving import POINT_FIELDS, gauge_weight
from highfi.damage import (DamageParameters, PassageDamage, archard_wear, crack_depth_mm,
                           energy_index_N, fatigue_crack_growth_mm, fi_surf, hardness_pa,
                           lubrication_factor, tgamma, traffic_rates, wlrm_damage)
from highfi.damage.archard import jendel_table
from highfi.geometry import FIELDS
from highfi.patch_wear import PatchWear, hertz_patches_wear

__all__ = ["patches_damage", "RailDamage", "wheel_results", "RAIL_GRID_MM"]

#: The contact-geometry fields that Hertz's curvatures are built from.
_CURVATURE_FIELDS = ("contact_angle_rad", "rolling_radius_m", "curvature_wheel_per_m",
                     "curvature_rail_per_m")

#: Lateral grid of the rail profile on which wear depth is accumulated [mm].
RAIL_GRID_MM = np.arange(-60.0, 60.0001, 0.5)


def _wear_factor(scenario, contact_angle_rad: float, params: DamageParameters,
                 assumptions: ModelAssumptions) -> float:
    """Lubrication factor of the wear at one contact point (a dry day = 1).

    An unlubricated (``dry``) rail in the open is wet on a share of the days
    (``params.wet_share``), when it wears at the natural wet-rail factor.
    ``greased`` lubricates the gauge corner and face: the greased-flange
    factor is blended in with the same weight as the gauge-face friction.
    """
    weather = 1.0 - params.wet_share + params.wet_share * lubrication_factor("wet", params)
    if scenario.lubrication == "wet":
        return lubrication_factor("wet", params)
    if scenario.lubrication == "dry":
        return weather
    weight = gauge_weight(contact_angle_rad, assumptions.gauge_angle_rad)
    return (1.0 - weight) * weather + weight * lubrication_factor("greased", params)


def _strip_load_share(patch) -> np.ndarray:
    """Normal load of each lateral strip over the largest strip's [-]."""
    loads = np.sum(patch.pressure * patch.dx[:, None], axis=1)
    peak = loads.max()
    return loads / peak if peak > 0.0 else loads


def _patches_one_by_one(scenario, fields, geometry_points, hardness, params) -> PatchWear:
    """Each point's patch through :func:`highfi.contact.contact_patch` and
    :func:`highfi.damage.archard_wear`: any normal and tangential model."""
    patches, wears = [], []
    for f, geometry_point in zip(fields.rows(), geometry_points):
        patch, _ = contact_patch(geometry_point, f["normal_force_N"], f["mu"], f["xi"], f["eta"],
                                 f["phi_per_m"], normal=scenario.normal, bound="elliptic",
                                 tangential=scenario.tangential)
        patches.append(patch)
        wears.append(archard_wear(patch, scenario.speed_m_per_s, hardness, "dry", params))
    a, b, Fx, Fy = (np.array([getattr(p, name) for p in patches])
                    for name in ("a", "b", "Fx", "Fy"))
    return PatchWear(a, b, Fx, Fy, np.array([w.depth_per_strip_m for w in wears]),
                     np.array([w.strip_y_m for w in wears]),
                     np.array([w.strip_width_m for w in wears]),
                     np.array([_strip_load_share(p) for p in patches]))


def _hertz_patches(scenario, fields, geometry_points, hardness, params) -> PatchWear:
    """The same for Hertz's ellipse and FASTSIM, all points in one compiled call
    (:func:`highfi.patch_wear.hertz_patches_wear`)."""
    geometry = np.array(geometry_points)[:, [FIELDS.index(name) for name in _CURVATURE_FIELDS]]
    creep = np.column_stack([fields[name] for name in ("xi", "eta", "phi_per_m")])
    return hertz_patches_wear(geometry, fields["normal_force_N"], fields["mu"], creep,
                              scenario.speed_m_per_s, hardness, jendel_table(params, "dry"))


def patches_damage(scenario, points, geometry_points, params: DamageParameters,
                   assumptions: ModelAssumptions, grade_factor: float) -> list[dict]:
    """Fine-grid contact solutions and the damage models for the loaded points of one state.

    Each point's patch is solved on the fine grid and worn (Archard with
    Jendel's map): with Hertz's ellipse and FASTSIM (the default models)
    all the points in one compiled call, with other models point by point.
    The models of one number per patch (T-gamma, FI_surf, WLRM damage,
    crack growth) run once over all the points.

    Parameters
    ----------
    scenario : highfi.scenario.Scenario
    points : sequence of ndarray
        The curving solver's records of the loaded points
        (:data:`highfi.curving.POINT_FIELDS`: load, creepages, friction,
        position).
    geometry_points : sequence of ndarray
        The contact-geometry row of each point at its wheelset's shift,
        from which the patch is built.
    params : DamageParameters
    assumptions : ModelAssumptions
    grade_factor : float
        The WLRM damage function's rail-grade factor.

    Returns
    -------
    list of dict
        Per point: T-gamma [N], FI_surf, WLRM damage, worn area [mm^2], the
        wear depth per strip [mm] at the strips' positions on the rail
        profile [mm], each strip's load over the most loaded strip's, crack
        depth growth [mm] and the contact angle [rad].
    """
    if not points:
        return []
    hardness = hardness_pa(scenario.hardness_HB)
    fields = _PointColumns(points)
    solve = (_hertz_patches if (scenario.normal, scenario.tangential) == ("hertz", "fastsim")
             else _patches_one_by_one)
    wear = solve(scenario, fields, geometry_points, hardness, params)
    angle = fields["contact_angle_rad"]
    # Lubrication scales every wear coefficient of the map alike.
    factor = np.array([_wear_factor(scenario, delta, params, assumptions) for delta in angle])
    area = wear.area_mm2 * factor
    # Strip centres on the rail profile's lateral axis [mm].
    rail_y = fields["rail_contact_y_mm"][:, None] + wear.strip_y_m * 1e3 * np.cos(angle)[:, None]
    depth = wear.depth_m * 1e3 * factor[:, None]
    tgammas = tgamma(wear.Fx, wear.Fy, fields["xi"], fields["eta"])
    fis = fi_surf(wear.Fx, wear.Fy, fields["normal_force_N"], wear.a, wear.b,
                  hardness_HB=scenario.hardness_HB, params=params)
    damage = wlrm_damage(tgammas, params, grade_factor=grade_factor)
    cracks = crack_depth_mm(fatigue_crack_growth_mm(energy_index_N(tgammas, params), "EI",
                                                    params), params=params)
    # Each strip's share of the patch's most loaded strip [-].
    return [{"wear_area_mm2": float(area[n]), "rail_y_mm": rail_y[n], "depth_mm": depth[n],
             "load_share": wear.load_share[n], "contact_angle_rad": float(angle[n]),
             "tgamma_N": float(tgammas[n]), "fi_surf": float(fis[n]), "di": float(damage[n]),
             "crack_depth_mm": float(cracks[n])} for n in range(len(points))]


class _PointColumns:
    """The curving solver's point records as columns: ``fields[name]`` is an array
    over the points, ``fields.rows()`` the records as dicts."""

    def __init__(self, points):
        self.values = np.array(points, dtype=float).reshape(len(points), len(POINT_FIELDS))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, POINT_FIELDS.index(name)]

    def rows(self):
        return [dict(zip(POINT_FIELDS, row)) for row in self.values]


@njit(cache=True)
def _lay_on_grid(grid0_mm, grid_step_mm, y_mm, depth_mm, load_share, depth_weights,
                 share_weights, depth_out, share_out):
    """Add each row's strip values, interpolated onto the uniform grid, to the sums.

    Row ``n`` adds ``depth_weights[n]`` times its depth and
    ``share_weights[n]`` times its load share, both linear between its
    strips (``y_mm[n]``, sorted here if they are not increasing) and zero
    outside them, at every grid point ``grid0_mm + k grid_step_mm``.
    """
    size = depth_out.size
    for n in range(y_mm.shape[0]):
        order = np.argsort(y_mm[n], kind="mergesort")
        y, depth, share = y_mm[n][order], depth_mm[n][order], load_share[n][order]
        first = max(0, int(math.ceil((y[0] - grid0_mm) / grid_step_mm)))
        last = min(size - 1, int(math.floor((y[-1] - grid0_mm) / grid_step_mm)))
        j = 0
        for k in range(first, last + 1):
            x = grid0_mm + k * grid_step_mm
            if x < y[0] or x > y[-1]:
                continue
            while j < y.size - 2 and y[j + 1] < x:
                j += 1
            span = y[j + 1] - y[j]
            t = (x - y[j]) / span if span > 0.0 else 0.0
            depth_out[k] += depth_weights[n] * (depth[j] + t * (depth[j + 1] - depth[j]))
            share_out[k] += share_weights[n] * (share[j] + t * (share[j + 1] - share[j]))


class RailDamage:
    """One rail's damage per axle passage, summed over wheel states, offsets and axles.

    Each patch is added with its weight: the probability of its wheel state
    and offset node, divided by the number of axles of the bogie, so that
    the sums are expectations per axle passage.  Wear depth and crack growth
    are kept across the head on :data:`RAIL_GRID_MM`: a patch lays its
    per-strip wear depth at its strips' positions, and its crack growth
    across its strips in proportion to each strip's load over the most
    loaded one's (a crack grows only in passages that load it, and most
    under the patch's centre).  Worn area and damage index are expectations
    wherever they land.
    """

    def __init__(self):
        self.depth_mm = np.zeros_like(RAIL_GRID_MM)
        self.crack_growth_mm = np.zeros_like(RAIL_GRID_MM)
        self.wear_area_mm2 = 0.0
        self.damage_index = 0.0

    def add(self, patch: dict, weight: float) -> None:
        """Add one :func:`patches_damage` record with its weight."""
        self.add_all([patch], [weight])

    def add_all(self, patches: list[dict], weights) -> None:
        """Add :func:`patches_damage` records, each with its weight.

        Each patch's strip values are interpolated linearly onto
        :data:`RAIL_GRID_MM` (zero outside its strips) in one compiled call.
        """
        if not patches:
            return
        y_mm = np.array([p["rail_y_mm"] for p in patches])
        if y_mm.ndim != 2 or y_mm.shape[1] < 2:
            raise ValueError("rail damage: every patch needs the same number (>= 2) of strips")
        weights = np.asarray(weights, dtype=float)
        _lay_on_grid(RAIL_GRID_MM[0], RAIL_GRID_MM[1] - RAIL_GRID_MM[0],
                     y_mm, np.array([p["depth_mm"] for p in patches]),
                     np.array([p["load_share"] for p in patches]),
                     weights, weights * np.array([p["crack_depth_mm"] for p in patches]),
                     self.depth_mm, self.crack_growth_mm)
        self.wear_area_mm2 += float(np.dot(weights, [p["wear_area_mm2"] for p in patches]))
        self.damage_index += float(np.dot(weights, [p["di"] for p in patches]))

    def crack_site(self) -> tuple[float, float, float]:
        """Where the cracks grow, their growth and the wear depth they see, per passage.

        Returns
        -------
        (y_mm, crack_growth_mm, wear_depth_mm) : tuple of float
            The fastest crack growth across the head; the wear depth
            averaged over the head with the crack growth as the weight (the
            wear the growing cracks see), and the growth-weighted mean
            position.  Where no crack grows: the deepest wear and its place.
        """
        growth, depth = self.crack_growth_mm, self.depth_mm
        total = float(growth.sum())
        if total <= 0.0:
            k = int(np.argmax(depth))
            return float(RAIL_GRID_MM[k]), 0.0, float(depth[k])
        return (float(np.dot(growth, RAIL_GRID_MM) / total), float(growth.max()),
                float(np.dot(growth, depth) / total))

    def results(self, scenario, prefix: str) -> dict:
        """Per-axle-passage and per-MGT results (see the module notes).

        Parameters
        ----------
        scenario : highfi.scenario.Scenario
        prefix : str
            Prefix of the result names (``""`` for the high rail, ``"low_"``).
        """
        site_y, growth, wear = self.crack_site()
        passage = PassageDamage(wear_depth_mm=wear, wear_area_mm2=self.wear_area_mm2,
                                crack_depth_growth_mm=growth, damage_index=self.damage_index)
        rates = traffic_rates({scenario.vehicle: passage},
                              [(scenario.vehicle, 1.0, scenario.axle_load_kN / GRAVITY_M_PER_S2)])
        return {
            f"{prefix}wear_area_mm2": passage.wear_area_mm2,
            f"{prefix}wear_depth_max_mm": float(self.depth_mm.max()),
            f"{prefix}di_per_axle": passage.damage_index,
            f"{prefix}crack_growth_mm_per_MGT": rates.crack_depth_growth_mm_per_MGT,
            f"{prefix}natural_wear_mm_per_MGT": rates.wear_depth_mm_per_MGT,
            f"{prefix}magic_wear_rate_mm_per_MGT": rates.magic_wear_rate_mm_per_MGT,
            f"{prefix}artificial_removal_mm_per_MGT": rates.artificial_removal_mm_per_MGT,
            f"{prefix}wear_area_mm2_per_MGT": rates.wear_area_mm2_per_MGT,
            f"{prefix}di_per_MGT": rates.di_per_MGT,
            f"{prefix}MGT_to_initiation": rates.MGT_to_initiation,
            f"{prefix}critical_y_mm": site_y,
        }


def wheel_results(patches, assumptions: ModelAssumptions) -> tuple[float, float, bool]:
    """T-gamma [N] (sum), FI_surf (maximum) and flange contact of one wheel's patches."""
    if not patches:
        return 0.0, np.nan, False
    return (float(sum(p["tgamma_N"] for p in patches)),
            float(max(p["fi_surf"] for p in patches)),
            bool(any(p["contact_angle_rad"] > assumptions.flange_angle_rad for p in patches)))
