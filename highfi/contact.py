"""Contact patches of a wheelset at one lateral shift: normal contact and FASTSIM per point.

This assembles the chain for one wheelset position: the contact-geometry
table gives each contact point's angle, radius, curvatures and the profiles'
separation across the patch; the normal load gives the patch, Hertz's
ellipse from the curvatures or the non-Hertzian patch from the separation
(:func:`contact_patch`, which :func:`highfi.simulate` uses too); the
creepages of a freely rolling wheelset with yaw angle ``psi`` give FASTSIM's
tangential forces.

The wheelset turns freely at ``omega = V / r_ref``: ``r_ref`` is solved so
that the longitudinal creep forces exert no net torque on the axle.  Creepages and forces use the frames and formulas of
:mod:`highfi.curving` (:func:`highfi.curving.creepages`): per contact x
forward and y along the contact plane towards that wheel's field side; a
positive curve radius turns to the right, making the left rail the high rail.

Only the carrying point (zero gap) of each wheel is loaded here, with the
normal force that balances the vertical wheel load, ``N = Q / cos(delta)``;
sharing the load between two points is the curving solver's task.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from highfi.conditions import NORMAL_MODELS, TANGENTIAL_MODELS
from highfi.curving import creepages
from highfi.fastsim import FastsimResult, fastsim, fastsim_on_strips
from highfi.geometry import FIELDS, SEPARATION_COLUMN, SIDES, ContactGeometry
from highfi.hertz import (HERTZ_TABLE, HERTZ_TABLE_STEP, combined_modulus, hertz_kernel,
                          relative_curvatures)
from highfi.nonhertz import SEPARATION_STEP_MM, nonhertzian_patch
from highfi.profiles import TAPE_CIRCLE_FROM_FLANGE_BACK_MM

__all__ = ["wheelset_contacts", "contact_patch", "NORMAL_MODELS", "TANGENTIAL_MODELS"]

_E_STAR = combined_modulus()



def check_models(normal: str, tangential: str) -> None:
    """Raise a one-line ValueError for an unknown normal or tangential model."""
    if normal not in NORMAL_MODELS:
        raise ValueError(f"normal must be one of {', '.join(NORMAL_MODELS)}, got {normal!r}")
    if tangential not in TANGENTIAL_MODELS:
        raise ValueError(f"tangential must be one of {', '.join(TANGENTIAL_MODELS)}, "
                         f"got {tangential!r}")


def contact_patch(point: np.ndarray, normal_force_N: float, friction: float, xi: float,
                  eta: float, phi: float, normal: str = "hertz", nx: int = 40, ny: int = 40,
                  bound: str = "elliptic") -> tuple[FastsimResult, dict]:
    """Normal and tangential solution of one loaded contact point.

    Parameters
    ----------
    point : ndarray
        One contact point of a contact-geometry row (:data:`highfi.geometry.FIELDS`
        and the separation samples), as from :meth:`ContactGeometry.interpolate`.
    normal_force_N, friction : float
        Normal force [N] and coefficient of friction.
    xi, eta, phi : float
        Creepages [-, -, 1/m].
    normal : {"hertz", "non-hertzian"}
        Normal-contact model (:data:`NORMAL_MODELS`).
    nx, ny : int
        FASTSIM grid (cells per strip, strips).
    bound : {"elliptic", "parabolic"}
        Pressure of FASTSIM's traction bound.

    Returns
    -------
    (FastsimResult, dict)
        The tangential solution with the per-cell fields, and the patch:
        ``a_mm``, ``b_mm`` (for a non-Hertzian patch the ellipse of the same
        area and width), ``p0_MPa`` (peak pressure), ``patch_width_mm``,
        ``patch_centre_mm`` (pressure centre along the contact plane from the
        contact point), ``normal_converged``.
    """
    values = dict(zip(FIELDS, point[:len(FIELDS)]))
    A, B, _ = relative_curvatures(values["contact_angle_rad"], values["rolling_radius_m"],
                                  values["curvature_wheel_per_m"],
                                  values["curvature_rail_per_m"])
    if normal == "hertz":
        # The tabulated Hertz solution of the curving solver, so that both give one answer.
        a, b, p0, _ = hertz_kernel(float(A), float(B), normal_force_N, _E_STAR, HERTZ_TABLE,
                                   HERTZ_TABLE_STEP)
        result = fastsim(a, b, normal_force_N, friction, xi, eta, phi, nx=nx, ny=ny, bound=bound)
        return result, {"a_mm": a * 1e3, "b_mm": b * 1e3, "p0_MPa": p0 / 1e6,
                        "patch_width_mm": 2e3 * b, "patch_centre_mm": 0.0,
                        "normal_converged": True}
    if normal != "non-hertzian":
        raise ValueError(f"normal must be one of {', '.join(NORMAL_MODELS)}, got {normal!r}")
    separation_m = np.asarray(point[SEPARATION_COLUMN:], dtype=float) * 1e-3
    patch = nonhertzian_patch(separation_m, SEPARATION_STEP_MM * 1e-3, float(A), normal_force_N,
                              ny=ny)
    result = fastsim_on_strips(patch, friction, xi, eta, phi, nx=nx, bound=bound)
    return result, {"a_mm": result.a * 1e3, "b_mm": result.b * 1e3, "p0_MPa": patch.p0 / 1e6,
                    "patch_width_mm": patch.width * 1e3, "patch_centre_mm": patch.centre * 1e3,
                    "normal_converged": patch.converged}


def wheelset_contacts(geometry: ContactGeometry, shift_mm: float, wheel_load_N: float,
                      friction: float, yaw_rad: float = 0.0, radius_m: float = math.inf,
                      nx: int = 40, ny: int = 40, normal: str = "hertz",
                      tangential: str = "fastsim") -> pd.DataFrame:
    """Geometry, Hertz patch and FASTSIM forces at every contact point.

    Parameters
    ----------
    geometry : ContactGeometry
        Table from :func:`highfi.geometry.contact_geometry`.
    shift_mm : float
        Lateral shift of the wheelset [mm] (positive towards the left rail).
    wheel_load_N : float
        Vertical load of each wheel on its rail [N], > 0.
    friction : float
        Coefficient of friction, in (0, 1].
    yaw_rad : float
        Yaw angle of the wheelset (angle of attack) [rad].
    radius_m : float
        Curve radius [m], ``inf`` for straight track; positive curves to the
        right, so that the left rail is the high rail.
    nx, ny : int
        FASTSIM grid.
    normal : {"hertz", "non-hertzian"}
        Normal-contact model (:data:`NORMAL_MODELS`, :func:`contact_patch`).
    tangential : {"fastsim"}
        Tangential-contact model (:data:`TANGENTIAL_MODELS`).

    Returns
    -------
    DataFrame
        One row per present contact point with the geometry columns, ``loaded``,
        ``normal_force_N``, ``a_mm``, ``b_mm``, ``p0_MPa``, ``patch_width_mm``,
        ``conformal``, the creepages ``xi``, ``eta``, ``phi_per_m`` and the
        forces ``Fx_N``, ``Fy_N``, ``Mz_Nm`` (zero for an unloaded second
        point), ``slip_fraction``.
    """
    check_models(normal, tangential)
    if not (math.isfinite(wheel_load_N) and wheel_load_N > 0):
        raise ValueError(f"wheel_load_N must be positive, got {wheel_load_N!r}")
    if not (0 < friction <= 1):
        raise ValueError(f"friction must lie in (0, 1], got {friction!r}")
    if not (radius_m > 0):
        raise ValueError(f"radius_m must be positive (inf for straight track), got {radius_m!r}")
    row = geometry.interpolate(shift_mm)
    wheel_offset_mm = 0.5 * geometry.track["back_to_back_mm"] + TAPE_CIRCLE_FROM_FLANGE_BACK_MM
    r0 = geometry.track["wheel_radius_m"]
    curvature = 0.0 if math.isinf(radius_m) else 1.0 / radius_m
    points = []
    for side_index, side in enumerate(SIDES):
        sign = 1.0 if side_index == 0 else -1.0
        gaps = np.where(row[side_index, :, 0] > 0, row[side_index, :, FIELDS.index("gap_mm")],
                        np.inf)
        for point in range(2):
            if row[side_index, point, 0] <= 0:
                continue
            values = dict(zip(FIELDS[1:], row[side_index, point, 1:len(FIELDS)]))
            delta = values["contact_angle_rad"]
            r = values["rolling_radius_m"]
            loaded = point == int(np.argmin(gaps))
            N = wheel_load_N / math.cos(delta) if loaded else 0.0
            conformal = relative_curvatures(delta, r, values["curvature_wheel_per_m"],
                                            values["curvature_rail_per_m"])[2]
            points.append(dict(side=side, point=point, sign=sign, values=values, loaded=loaded,
                               N=N, conformal=bool(conformal), row=row[side_index, point],
                               lateral_m=(wheel_offset_mm + values["wheel_contact_y_mm"]) * 1e-3))

    def point_creepages(p, r_ref):
        # The spin w of the curving solver: Omega = (V / r0)(1 + w) = V / r_ref.
        return creepages(p["sign"], shift_mm * 1e-3, yaw_rad, r0 / r_ref - 1.0,
                         p["values"]["rolling_radius_m"], r0, p["lateral_m"],
                         p["values"]["contact_angle_rad"], curvature)

    def solve(p, r_ref):
        xi, eta, phi = point_creepages(p, r_ref)
        return contact_patch(p["row"], p["N"], friction, xi, eta, phi, normal=normal, nx=nx,
                             ny=ny, bound="parabolic")

    def axle_torque(r_ref):
        return sum(solve(p, r_ref)[0].Fx * p["values"]["rolling_radius_m"]
                   for p in points if p["loaded"])

    radii = [p["values"]["rolling_radius_m"] for p in points if p["loaded"]]
    # The creepages xi fall monotonically with r_ref, the torque with them.
    lo, hi = 0.9 * min(radii), 1.1 * max(radii)
    r_ref = brentq(axle_torque, lo, hi, xtol=1e-12) if axle_torque(lo) * axle_torque(hi) < 0 \
        else float(np.mean(radii))
    records = []
    for p in points:
        record = {"side": p["side"], "point": p["point"], **p["values"], "loaded": p["loaded"],
                  "normal_force_N": p["N"], "conformal": p["conformal"]}
        xi, eta, phi = point_creepages(p, r_ref)
        record.update(xi=xi, eta=eta, phi_per_m=phi)
        if p["loaded"]:
            result, patch = solve(p, r_ref)
            record.update(a_mm=patch["a_mm"], b_mm=patch["b_mm"], p0_MPa=patch["p0_MPa"],
                          patch_width_mm=patch["patch_width_mm"], Fx_N=result.Fx,
                          Fy_N=result.Fy, Mz_Nm=result.Mz, slip_fraction=result.slip_fraction)
        else:
            record.update(a_mm=np.nan, b_mm=np.nan, p0_MPa=np.nan, patch_width_mm=np.nan,
                          Fx_N=0.0, Fy_N=0.0, Mz_Nm=0.0, slip_fraction=np.nan)
        records.append(record)
    return pd.DataFrame.from_records(records)
