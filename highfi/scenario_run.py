"""One scenario on given rails: equilibria, offsets, patches and damage of every wheel state.

:func:`simulate_on_rails` is the work of :func:`highfi.simulate` once the
scenario's rails are known (the design rail with its crown wear, or a pair
passed in, such as the run-in or evolved rails of :mod:`highfi.run_in` and
:mod:`highfi.evolution`).  For each wheel state of the scenario's
population (:mod:`highfi.wheel_population`) it takes the contact-geometry
table (:mod:`highfi.scenario_geometry`), solves the bogie's quasi-static
curving (:mod:`highfi.curving`, parameters from :mod:`highfi.curving_inputs`),
moves the wheelsets to each offset of the contact scatter
(:mod:`highfi.scatter`, :mod:`highfi.curving.offsets`), recomputes every
loaded contact patch there and applies the damage models
(:mod:`highfi.rail_damage`), weighted by the probability of the wheel state
and the offset.  The results are described in :mod:`highfi.simulation`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from highfi.assumptions import ModelAssumptions
from highfi.constants import GRAVITY_M_PER_S2, TRACK_BASE_M
from highfi.curving import (CONVERGED_RESIDUAL, POINT_FIELDS, contact_work, geometry_table,
                            solve_curving)
from highfi.curving.offsets import (OFFSET_TOLERANCE, flange_limits_mm, offset_unknowns,
                                    solve_offset_state)
from highfi.curving_inputs import scenario_curving_parameters
from highfi.damage import DamageParameters, wlrm_grade_factor
from highfi.profiles import Profile
from highfi.rail_damage import RailDamage, patches_damage, wheel_results
from highfi.scatter import offset_bin_samples, offset_nodes
from highfi.scatter_shape import SAMPLES_PER_BIN, curve_offsets_mm, reference_conicity
from highfi.scenario import Scenario, ScenarioResult
from highfi.scenario_geometry import scenario_geometry
from highfi.user_vehicle import scenario_bogie
from highfi.wheel_population import wheel_states

__all__ = ["simulate_on_rails", "patch_records"]


def _y_over_q(points, high_load: float) -> float:
    """Lateral over vertical force of the leading high-rail wheel (track frame, +Y outwards)."""
    n_i, d_i, fy_i = (POINT_FIELDS.index(name) for name in
                      ("normal_force_N", "contact_angle_rad", "Fy_N"))
    lateral = sum(-points[0, 0, k, n_i] * math.sin(points[0, 0, k, d_i])
                  + points[0, 0, k, fy_i] * math.cos(points[0, 0, k, d_i])
                  for k in range(2) if points[0, 0, k, 0] > 0)
    return float(-lateral / high_load)


class _Run:
    """What the wheel states of one scenario share while they are simulated."""

    def __init__(self, scenario, params, assumptions, rails, keep_patches=False, vehicle=None):
        self.scenario, self.params, self.assumptions, self.rails = (scenario, params,
                                                                    assumptions, rails)
        # Every patch record with its rail and weight, when asked (patch_records).
        self.patches = [] if keep_patches else None
        self.vehicle = scenario_bogie(scenario, vehicle)
        self.parameters = scenario_curving_parameters(scenario, assumptions, vehicle)
        self.grade_factor = float(wlrm_grade_factor(scenario.hardness_HB, params=params))
        self.straight_offsets_mm, self.node_weights = offset_nodes(
            scenario.lateral_sigma_mm, int(assumptions.scatter_nodes))
        self.conicity = (reference_conicity(scenario.vehicle, scenario.lateral_sigma_mm)
                         if assumptions.scatter_follows_curve and scenario.lateral_sigma_mm > 0
                         else None)
        self.bin_samples_mm = (None if self.conicity is None else offset_bin_samples(
            scenario.lateral_sigma_mm, int(assumptions.scatter_nodes), SAMPLES_PER_BIN))
        self.high_load = 0.5 * scenario.axle_load_kN * 1e3 * (
            1 + 2 * scenario.lateral_acceleration_m_per_s2 * self.vehicle.cg_height_m
            / (GRAVITY_M_PER_S2 * TRACK_BASE_M))
        self.work = contact_work(20, 20)
        self.resteer = bool(assumptions.scatter_resteers)
        self.rail_damage = (RailDamage(), RailDamage())
        self.equilibria, self.nodes = [], []
        self.elapsed = dict.fromkeys(("geometry", "equilibrium", "damage"), 0.0)

    def add_wheel_state(self, wheel) -> None:
        """Equilibrium, offset states and damage of one wheel state, added to the sums."""
        t0 = time.perf_counter()
        geometry = scenario_geometry(self.scenario, self.vehicle.wheel_radius_m, wheel,
                                     self.rails)
        t1 = time.perf_counter()
        # The wheel states solved before, where found, start this one if its own starts fail.
        found = [e["state"] for e in self.equilibria if e["residual"] < CONVERGED_RESIDUAL]
        X, points, iterations, residual = solve_curving(self.parameters, geometry,
                                                        neighbour_states=found)
        self.equilibria.append({"wheel": wheel, "state": X, "points": points.copy(),
                                "iterations": iterations, "residual": residual})
        t2 = time.perf_counter()
        table = geometry_table(geometry)
        limits = flange_limits_mm(geometry, self.assumptions.flange_angle_rad)
        offsets_mm = (self.straight_offsets_mm if self.conicity is None else curve_offsets_mm(
            geometry, X[0] * 1e3, self.bin_samples_mm, self.conicity,
            self.assumptions.scatter_stretch_max))
        computed, starts, node_states = {}, {}, []
        size = offset_unknowns(self.resteer)[0].size
        jacobians = {side: np.full((size, size), np.nan) for side in (-1.0, 0.0, 1.0)}
        # From the centre outwards, each offset started from its inner
        # neighbour's state and Jacobian.
        for n in np.argsort(np.abs(offsets_mm), kind="stable"):
            offset = offsets_mm[n]
            shifts = tuple(round(float(min(max(y + offset, min(limits[0], y)),
                                           max(limits[1], y))), 9)
                           for y in (X[0] * 1e3, X[3] * 1e3))
            if shifts not in computed:
                side = float(np.sign(offset))
                computed[shifts] = self._offset_state(geometry, table, X, starts.get(side, X),
                                                      jacobians[side], offset, limits)
                starts[side] = computed[shifts]["state"]
            node_states.append((n, computed[shifts]))
        self._offsets_damage(wheel, list(computed.values()))
        added = ([], []), ([], [])  # per rail: the patches and their weights
        for n, offset_state in node_states:
            patches, summary = offset_state["patches"], offset_state["summary"]
            weight = wheel.weight * self.node_weights[n]
            self.nodes.append({**summary, "offset_mm": float(offsets_mm[n]),
                               "weight": weight})
            for i in range(2):
                for s in range(2):
                    for patch in patches[i][s]:
                        added[s][0].append(patch)
                        added[s][1].append(0.5 * weight)
                        if self.patches is not None:
                            self.patches.append({**patch, "rail": ("high", "low")[s],
                                                 "weight": 0.5 * weight})
        for damage, (patches, weights) in zip(self.rail_damage, added):
            damage.add_all(patches, weights)
        t3 = time.perf_counter()
        for stage, (a, b) in zip(self.elapsed, ((t0, t1), (t1, t2), (t2, t3))):
            self.elapsed[stage] += (b - a) * 1e3

    def _offset_state(self, geometry, table, X, start, jacobian, offset_mm, limits) -> dict:
        """The equilibrium at one offset: state, loaded points and their geometry rows."""
        points = np.zeros((2, 2, 2, len(POINT_FIELDS)))
        state, worst = solve_offset_state(X, start, offset_mm * 1e-3, limits[0] * 1e-3,
                                          limits[1] * 1e-3, self.parameters, table, self.work,
                                          points, jacobian, self.resteer)
        shifts = geometry.shifts_mm
        rows = [geometry.interpolate(min(max(state[3 * i] * 1e3, shifts[0]), shifts[-1]))
                for i in range(2)]
        loaded = [(i, s, k) for i in range(2) for s in range(2) for k in range(2)
                  if points[i, s, k, 0] > 0]
        return {"state": state, "worst": worst, "points": points, "loaded": loaded,
                "geometry_points": [rows[i][s, k] for i, s, k in loaded]}

    def _offsets_damage(self, wheel, offset_states) -> None:
        """The patches and wheel results of a wheel state's offset states.

        One :func:`patches_damage` call for every loaded point of them all
        (each point's patch and damage are its own: the batch only saves the
        per-call work); each state gets ``patches`` (per axle and rail, its
        records) and ``summary`` (its wheel results).
        """
        records = iter(patches_damage(
            self.scenario, [o["points"][where] for o in offset_states for where in o["loaded"]],
            [row for o in offset_states for row in o["geometry_points"]], self.params,
            self.assumptions, self.grade_factor))
        for o in offset_states:
            patches = [[[], []], [[], []]]
            for i, s, _ in o["loaded"]:
                patches[i][s].append(next(records))
            worst = float(o["worst"])
            summary = {"wheel": wheel.label, "shift_mm": float(o["state"][0] * 1e3),
                       "angle_of_attack_mrad": float(o["state"][1] * 1e3),
                       "residual": worst, "converged": worst < OFFSET_TOLERANCE,
                       "y_over_q": _y_over_q(o["points"], self.high_load)}
            for i, axle in enumerate(("", "trailing_")):
                for s, rail in enumerate(("", "low_")):
                    tgamma, fi, flange = wheel_results(patches[i][s], self.assumptions)
                    summary.update({f"{rail}{axle}tgamma_N": tgamma, f"{rail}{axle}fi_surf": fi,
                                    f"{rail}{axle}flange_contact": flange})
            o["patches"], o["summary"] = patches, summary

    def values(self) -> dict:
        """The result record (see the module notes)."""
        nodes, equilibria = self.nodes, self.equilibria
        weights = np.array([n["weight"] for n in nodes])
        wheel_weights = np.array([e["wheel"].weight for e in equilibria])
        values = {}
        for i, prefix in ((0, ""), (1, "trailing_")):
            values[f"{prefix}angle_of_attack_mrad"] = float(
                np.dot(wheel_weights, [e["state"][3 * i + 1] for e in equilibria]) * 1e3)
            values[f"{prefix}lateral_shift_mm"] = float(
                np.dot(wheel_weights, [e["state"][3 * i] for e in equilibria]) * 1e3)
            for rail in ("", "low_"):
                name = f"{rail}{prefix}"
                values[f"{name}tgamma_N"] = _weighted(nodes, f"{name}tgamma_N", weights)
                values[f"{name}fi_surf"] = _weighted(nodes, f"{name}fi_surf", weights)
                values[f"{name}flange_contact"] = bool(
                    _weighted(nodes, f"{name}flange_contact", weights) >= 0.5)
        values["flange_contact_share"] = _weighted(nodes, "flange_contact", weights)
        values["y_over_q"] = _weighted(nodes, "y_over_q", weights)
        values["y_over_q_max"] = float(max(n["y_over_q"] for n in nodes))
        for s, prefix in ((0, ""), (1, "low_")):
            values.update(self.rail_damage[s].results(self.scenario, prefix))
        return values


def _weighted(records, name, weights) -> float:
    """Weighted mean of ``name`` over the records, NaN values left out."""
    values = np.array([r[name] for r in records], dtype=float)
    present = np.isfinite(values)
    if not present.any():
        return math.nan
    return float(np.sum(values[present] * weights[present]) / np.sum(weights[present]))


def _run(scenario, params, assumptions, wheel_mix, rails, keep_patches=False,
         vehicle=None) -> _Run:
    """Every wheel state of the scenario's population, simulated into one :class:`_Run`."""
    run = _Run(scenario, params, assumptions, rails, keep_patches, vehicle)
    for wheel in wheel_states(scenario.vehicle, scenario.wheel_profile,
                              scenario.wheel_population, wheel_mix):
        run.add_wheel_state(wheel)
    return run


def patch_records(scenario: Scenario, params: DamageParameters | None = None,
                  assumptions: ModelAssumptions | None = None) -> list[dict]:
    """Every loaded contact patch of a scenario, as the rails' damage sums receive them.

    For calibrations that need the damage per patch (the crack-growth law's,
    ``benchmarks/bench_crack_calibration.py``): one record per patch of
    every wheel state, offset and axle, with :func:`highfi.rail_damage.patches_damage`'s
    fields, the ``rail`` (``high`` or ``low``) it loads and its ``weight`` (its
    share of an axle passage in the rail's expectations), on the
    scenario's design rail with its crown wear (the run-in table's rails for
    ``rail_state="run_in"``); ``run_in_own`` is refused.
    """
    if scenario.rail_state == "run_in_own":
        raise ValueError("patch_records: rail_state run_in_own is not supported (its rails "
                         "are evolved by highfi.simulate); use run_in or new")
    return _run(scenario, params or DamageParameters(), assumptions or ModelAssumptions(),
                None, None, keep_patches=True).patches


def simulate_on_rails(scenario: Scenario, params: DamageParameters,
                      assumptions: ModelAssumptions, wheel_mix: dict[str, float] | None,
                      rails: tuple[Profile, Profile] | None, vehicle=None) -> ScenarioResult:
    """Simulate ``scenario`` on ``rails`` (None: its design rail with its crown wear).

    The arguments are those of :func:`highfi.simulate`, checked there.
    """
    start = time.perf_counter()
    run = _run(scenario, params, assumptions, wheel_mix, rails, vehicle=vehicle)
    values = run.values()
    residual = max(e["residual"] for e in run.equilibria)
    converged = residual < CONVERGED_RESIDUAL and all(n["converged"] for n in run.nodes)
    run.elapsed["damage"] += (time.perf_counter() - start) * 1e3 - sum(run.elapsed.values())
    return ScenarioResult(scenario=scenario, values=values, converged=converged,
                          residual=residual,
                          iterations=sum(e["iterations"] for e in run.equilibria),
                          timing_ms=run.elapsed, equilibria=run.equilibria,
                          node_records=sorted(run.nodes, key=lambda n: n["offset_mm"]),
                          wear_depth_mm={"high": run.rail_damage[0].depth_mm,
                                         "low": run.rail_damage[1].depth_mm})
