"""Contact patches of a wheelset at one lateral shift: normal contact and FASTSIM per point.

This assembles the chain for one wheelset position: the contact-geometry
table gives each contact point's angle, radius, curvatures and the profiles'
separation across the patch; the normal load gives the patch, Hertz's
ellipse from the curvatures or the non-Hertzian patch from the separation
(:func:`contact_patch`, which :func:`highfi.simulate` uses too); the
creepages of a freely rolling wheelset with yaw angle ``psi`` give FASTSIM's
tangential forces.

The wheelset turns freely, at the spin where the longitudinal creep forces
exert no net torque on the axle, unless a spin is given.  Loads, creepages
and forces are those of the curving solver's per-wheel kernel
(:func:`highfi.curving.wheel_contact_forces`), in its frames: per contact x
forward and y along the contact plane towards that wheel's field side; a
positive curve radius turns to the right, making the left rail the high rail.
A wheelset state therefore gives here the same points as in the equilibrium.

References
----------
.. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
   doi:10.1017/CBO9781139171731.
.. [2] J. Piotrowski, W. Kik, "A simplified model of wheel/rail contact
   mechanics for non-Hertzian problems and its application in rail vehicle
   dynamic simulations", Vehicle System Dynamics 46 (2008) 27-48,
   doi:10.1080/00423110701586444.
.. [3] J.J. Kalker, "A fast algorithm for the simplified theory of rolling
   contact", Vehicle System Dynamics 11 (1982) 1-13,
   doi:10.1080/00423118208968684.
.. [4] J.J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*,
   Kluwer Academic Publishers, Dordrecht, 1990, doi:10.1007/978-94-015-7889-9.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from highfi.inputs import INPUTS
from highfi.curving import (POINT_FIELDS, CurvingParameters, contact_work, creepages,
                            curving_parameters, wheel_contact_forces)
from highfi.constants import (STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS_PA,
                              TAPE_CIRCLE_FROM_FLANGE_BACK_MM)
from highfi.fastsim import FastsimResult, fastsim, fastsim_on_strips
from highfi.geometry import FIELDS, SEPARATION_COLUMN, SIDES, ContactGeometry
from highfi.halfspace import exact_rolling, exact_rolling_on_strips
from highfi.hertz import (HERTZ_TABLE, HERTZ_TABLE_STEP, combined_modulus, hertz_kernel,
                          relative_curvatures)
from highfi.nonhertz import SEPARATION_STEP_MM, nonhertzian_patch

__all__ = ["wheelset_contacts", "contact_patch", "check_models"]

_E_STAR = combined_modulus()
#: Largest grid (cells per strip and strips) of the exact tangential solver.
EXACT_CELLS = 20



def check_models(normal: str, tangential: str) -> None:
    """Raise a one-line ValueError for an unknown normal or tangential model."""
    INPUTS["normal"].check(normal)
    INPUTS["tangential"].check(tangential)


def contact_patch(point: np.ndarray, normal_force_N: float, friction: float, xi: float,
                  eta: float, phi: float, normal: str = "hertz", nx: int = 40, ny: int = 40,
                  bound: str = "elliptic", tangential: str = "fastsim"
                  ) -> tuple[FastsimResult, dict]:
    """Normal and tangential solution of one loaded contact point.

    Parameters
    ----------
    point : ndarray
        One contact point of a contact-geometry row (:data:`highfi.geometry.FIELDS`
        and, for ``normal="non-hertzian"``, the separation samples), as from
        :meth:`ContactGeometry.interpolate`.
    normal_force_N, friction : float
        Normal force [N] and coefficient of friction.
    xi, eta, phi : float
        Creepages [-, -, 1/m].
    normal : {"hertz", "non-hertzian"}
        Normal-contact model (:data:`highfi.inputs.NORMAL_MODELS`).
    nx, ny : int
        FASTSIM grid (cells per strip, strips).  The exact solver uses at
        most :data:`EXACT_CELLS` of each, whatever is asked: its cost grows
        with the square of the cells.
    bound : {"elliptic", "parabolic"}
        Pressure of the traction bound.
    tangential : {"fastsim", "exact"}
        Tangential-contact model (:data:`highfi.inputs.TANGENTIAL_MODELS`).

    Returns
    -------
    (FastsimResult, dict)
        The tangential solution with the per-cell fields, and the patch:
        ``a_mm``, ``b_mm`` (for a non-Hertzian patch the ellipse of the same
        area and width), ``p0_MPa`` (peak pressure), ``patch_width_mm``,
        ``patch_centre_mm`` (pressure centre along the contact plane from the
        contact point), ``normal_converged`` (False where the non-Hertzian
        force iteration missed its tolerance, or where the separation window
        held no patch around its minimum and Hertz's ellipse stands in).

    Raises
    ------
    ValueError
        For ``normal="non-hertzian"`` on a point without separation samples.

    References
    ----------
    .. [1] K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985,
       doi:10.1017/CBO9781139171731.
    .. [2] J. Piotrowski, W. Kik, "A simplified model of wheel/rail contact
       mechanics for non-Hertzian problems and its application in rail vehicle
       dynamic simulations", Vehicle System Dynamics 46 (2008) 27-48,
       doi:10.1080/00423110701586444.
    .. [3] J.J. Kalker, "A fast algorithm for the simplified theory of rolling
       contact", Vehicle System Dynamics 11 (1982) 1-13,
       doi:10.1080/00423118208968684.
    .. [4] J.J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*,
       Kluwer Academic Publishers, Dordrecht, 1990, doi:10.1007/978-94-015-7889-9.

    Examples
    --------
    A 1:40 cone on the 300 mm crown of UIC60: the curvatures are constant
    across the patch, so Hertz's ellipse and the non-Hertzian patch agree:

    >>> import numpy as np
    >>> from highfi.geometry import contact_geometry
    >>> from highfi.profiles import Profile, standard
    >>> y = np.linspace(-69.0, 60.0, 1291)
    >>> cone = Profile(y, -y / 40.0, "wheel", "cone 1:40")
    >>> table = contact_geometry(cone, standard("UIC60"), shifts_mm=np.arange(-4, 4.001, 0.1))
    >>> point = table.interpolate(0.0)[0, 0]
    >>> hertz = contact_patch(point, 50e3, 0.3, 0.0, -2e-3, 0.0)[1]
    >>> other = contact_patch(point, 50e3, 0.3, 0.0, -2e-3, 0.0, normal="non-hertzian")[1]
    >>> [round(hertz[k], 1) for k in ("a_mm", "b_mm", "p0_MPa")]
    [5.7, 4.3, 973.9]
    >>> [round(other[k], 1) for k in ("a_mm", "b_mm", "p0_MPa")]
    [5.7, 4.3, 973.5]
    """
    check_models(normal, tangential)
    if tangential == "exact":
        nx, ny = min(nx, EXACT_CELLS), min(ny, EXACT_CELLS)
    values = dict(zip(FIELDS, point[:len(FIELDS)]))
    A, B, _ = relative_curvatures(values["contact_angle_rad"], values["rolling_radius_m"],
                                  values["curvature_wheel_per_m"],
                                  values["curvature_rail_per_m"])
    patch = None
    if normal == "non-hertzian":
        if len(point) <= SEPARATION_COLUMN:
            raise ValueError("the non-Hertzian patch needs the separation samples: build the "
                             "contact table with contact_geometry(..., separation=True)")
        separation_m = np.asarray(point[SEPARATION_COLUMN:], dtype=float) * 1e-3
        patch = nonhertzian_patch(separation_m, SEPARATION_STEP_MM * 1e-3, float(A),
                                  normal_force_N, ny=ny)
    if patch is None or not patch.area > 0.0:
        # Hertz: the model asked for, or the fallback where the separation
        # window holds no patch (its minimum at the window's edge).
        # The tabulated Hertz solution of the curving solver, so that both give one answer.
        a, b, p0, _ = hertz_kernel(float(A), float(B), normal_force_N, _E_STAR, HERTZ_TABLE,
                                   HERTZ_TABLE_STEP)
        solver = exact_rolling if tangential == "exact" else fastsim
        result = solver(a, b, normal_force_N, friction, xi, eta, phi, nx=nx, ny=ny, bound=bound)
        return result, {"a_mm": a * 1e3, "b_mm": b * 1e3, "p0_MPa": p0 / 1e6,
                        "patch_width_mm": 2e3 * b, "patch_centre_mm": 0.0,
                        "normal_converged": patch is None}
    solver = exact_rolling_on_strips if tangential == "exact" else fastsim_on_strips
    result = solver(patch, friction, xi, eta, phi, nx=nx, bound=bound)
    return result, {"a_mm": result.a * 1e3, "b_mm": result.b * 1e3, "p0_MPa": patch.p0 / 1e6,
                    "patch_width_mm": patch.width * 1e3, "patch_centre_mm": patch.centre * 1e3,
                    "normal_converged": patch.converged}


def wheelset_contacts(geometry: ContactGeometry, shift_mm: float, wheel_load_N,
                      friction: float, yaw_rad: float = 0.0, radius_m: float = math.inf,
                      nx: int = 40, ny: int = 40, normal: str = "hertz",
                      tangential: str = "fastsim", spin: float | None = None) -> pd.DataFrame:
    """Geometry, normal patch and FASTSIM forces at every contact point of a wheelset.

    The loads and creep forces come from the curving solver's own per-wheel
    kernel (:func:`highfi.curving.wheel_contact_forces`), so that a wheelset
    state gives here exactly the points the equilibrium iterations see: each
    wheel's vertical load is shared between its points by their elastic
    approach (Hertz's load-approach law; a second point within the table's
    gap tolerance takes load once the approach closes its gap), and the
    vertical component of the lateral creep force enters that balance.

    Parameters
    ----------
    geometry : ContactGeometry
        Table from :func:`highfi.geometry.contact_geometry`.
    shift_mm : float
        Lateral shift of the wheelset [mm] (positive towards the left rail).
    wheel_load_N : float or (float, float)
        Vertical load of each wheel on its rail, or of the (left, right)
        wheels [N], > 0.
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
        Normal-contact model of the reported patches (:data:`highfi.inputs.NORMAL_MODELS`,
        :func:`contact_patch`); the loads are shared by Hertz's law in both.
    tangential : {"fastsim", "exact"}
        Tangential-contact model of the reported patches (:data:`highfi.inputs.TANGENTIAL_MODELS`);
        the loads and the spin come from FASTSIM in both.
    spin : float, optional
        Spin of the wheelset ``w`` (angular speed ``(V / r0)(1 + w)``); by
        default the one at which the creep forces exert no torque on the axle.

    Returns
    -------
    DataFrame
        One row per present contact point with the geometry columns, ``loaded``,
        ``normal_force_N``, ``a_mm``, ``b_mm``, ``p0_MPa``, ``patch_width_mm``,
        ``conformal``, the creepages ``xi``, ``eta``, ``phi_per_m``, the forces
        ``Fx_N``, ``Fy_N``, ``Mz_Nm`` on the wheel in the contact frame (zero for
        an unloaded point), ``slip_fraction`` and the wheelset's ``spin``.

    References
    ----------
    .. [1] J.J. Kalker, "A fast algorithm for the simplified theory of rolling
       contact", Vehicle System Dynamics 11 (1982) 1-13,
       doi:10.1080/00423118208968684.
    .. [2] J.J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*,
       Kluwer Academic Publishers, Dordrecht, 1990, doi:10.1007/978-94-015-7889-9.

    Examples
    --------
    A wheelset of 1:40 cones, centred, at 2 mrad angle of attack: the lateral
    creep forces of both wheels act the same way across the track (each in
    its wheel's frame, y towards that wheel's field side, hence the opposite
    signs), and the freely turning axle carries no longitudinal force:

    >>> import numpy as np
    >>> from highfi.geometry import contact_geometry
    >>> from highfi.profiles import Profile, standard
    >>> y = np.linspace(-69.0, 60.0, 1291)
    >>> cone = Profile(y, -y / 40.0, "wheel", "cone 1:40")
    >>> table = contact_geometry(cone, standard("UIC60"), shifts_mm=np.arange(-4, 4.001, 0.1))
    >>> frame = wheelset_contacts(table, 0.0, 50e3, 0.3, yaw_rad=2e-3)
    >>> list(frame.side), [round(f / 1e3, 1) for f in frame.Fy_N]
    (['left', 'right'], [11.7, -10.4])
    >>> [round(abs(f)) for f in frame.Fx_N]
    [0, 0]
    """
    check_models(normal, tangential)
    loads = np.broadcast_to(np.asarray(wheel_load_N, dtype=float), (2,))
    if not np.all(np.isfinite(loads) & (loads > 0)):
        raise ValueError(f"wheel_load_N must be positive, got {wheel_load_N!r}")
    friction = INPUTS["friction"].check(friction)
    if not (radius_m > 0):
        raise ValueError(f"radius_m must be positive (inf for straight track), got {radius_m!r}")
    row = geometry.interpolate(shift_mm)
    # The per-wheel kernel reads none of the bogie's parameters, left at zero.
    P = curving_parameters({
        **dict.fromkeys(CurvingParameters._fields, 0.0),
        "r0_m": geometry.track["wheel_radius_m"],
        "curvature_per_m": 0.0 if math.isinf(radius_m) else 1.0 / radius_m,
        "mu_top": friction, "mu_gauge": friction,
        "wheel_offset_mm": 0.5 * geometry.track["back_to_back_mm"]
        + TAPE_CIRCLE_FROM_FLANGE_BACK_MM,
        "e_star_Pa": _E_STAR, "G_Pa": STEEL_SHEAR_MODULUS_PA, "nu": STEEL_POISSON_RATIO})
    work = contact_work(nx, ny)
    out = np.zeros((2, 2, len(POINT_FIELDS)))

    def axle_torque(w):
        torque = 0.0
        for s, sign in enumerate((1.0, -1.0)):
            torque += wheel_contact_forces(P, row[s], sign, shift_mm * 1e-3, float(yaw_rad),
                                           float(w), float(loads[s]), work, out[s])[2]
        return torque

    if spin is None:
        # The longitudinal creepages, and with them the torque, fall as the spin rises.
        lo, hi = -0.05, 0.05
        spin = brentq(axle_torque, lo, hi, xtol=1e-14) if axle_torque(lo) * axle_torque(hi) < 0 \
            else 0.0
    axle_torque(spin)
    records = []
    for s, side in enumerate(SIDES):
        for k in range(2):
            if row[s, k, 0] <= 0:
                continue
            values = dict(zip(FIELDS[1:], row[s, k, 1:len(FIELDS)]))
            point = dict(zip(POINT_FIELDS, out[s, k]))
            loaded = point["loaded"] > 0
            conformal = relative_curvatures(values["contact_angle_rad"],
                                            values["rolling_radius_m"],
                                            values["curvature_wheel_per_m"],
                                            values["curvature_rail_per_m"])[2]
            record = {"side": side, "point": k, **values, "loaded": bool(loaded),
                      "normal_force_N": point["normal_force_N"], "conformal": bool(conformal),
                      "spin": float(spin)}
            if loaded:
                result, patch = contact_patch(row[s, k], point["normal_force_N"], point["mu"],
                                              point["xi"], point["eta"], point["phi_per_m"],
                                              normal=normal, nx=nx, ny=ny, bound="parabolic",
                                              tangential=tangential)
                record.update(xi=point["xi"], eta=point["eta"], phi_per_m=point["phi_per_m"],
                              a_mm=patch["a_mm"], b_mm=patch["b_mm"], p0_MPa=patch["p0_MPa"],
                              patch_width_mm=patch["patch_width_mm"], Fx_N=result.Fx,
                              Fy_N=result.Fy, Mz_Nm=result.Mz,
                              slip_fraction=result.slip_fraction)
            else:
                lateral = (P.wheel_offset_mm + values["wheel_contact_y_mm"]) * 1e-3
                xi, eta, phi = creepages(1.0 if s == 0 else -1.0, shift_mm * 1e-3, yaw_rad, spin,
                                         values["rolling_radius_m"], P.r0_m,
                                         lateral, values["contact_angle_rad"],
                                         P.curvature_per_m)
                record.update(xi=xi, eta=eta, phi_per_m=phi, a_mm=np.nan, b_mm=np.nan,
                              p0_MPa=np.nan, patch_width_mm=np.nan, Fx_N=0.0, Fy_N=0.0,
                              Mz_Nm=0.0, slip_fraction=np.nan)
            records.append(record)
    return pd.DataFrame.from_records(records)
