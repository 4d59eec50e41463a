"""The profile update of a rail wear loop: smoothing a wear-depth distribution and removing it.

The KTH method of wear evolution ([1]_, for the rail [2]_) alternates
simulations on a fixed profile with profile updates: the wear depth
accumulated across the rail head over a traffic step is smoothed over the
contact scale, to remove the noise of the discrete contact positions, and
is then removed from the rail profile.  This module does that update:

* :func:`smoothed_wear_depth`: a moving average (or a Gaussian of the same
  variance) of a depth distribution that conserves its area exactly and
  stays non-negative;
* :func:`remove_wear`: the worn rail, the surface moved into the material
  along its normal by the depth, on a single-valued grid, with the worn area
  and depth accumulated in its metadata.

The depth's lateral coordinate
------------------------------
The simulator accumulates wear depth on
:data:`highfi.rail_damage.RAIL_GRID_MM` at the contact points'
``rail_contact_y_mm`` (plus each strip's offset in the contact plane times
the cosine of the contact angle).  That coordinate is ``y`` of the rail
profile the contact-geometry tables are built from,
``highfi.geometry.prepared_profile(rail, highfi.scenario_geometry.PROFILE_STEP_MM,
highfi.constants.RAIL_INCLINATION_RAD)``: the rail's own right-side profile
coordinate (mm, positive towards the field side, the same for the high and
the low rail) after inclination to 1:40 and resampling on the 0.1 mm grid.
The inclination (:meth:`~highfi.profiles.Profile.inclined`) rotates about
the top-of-rail point and the resampling keeps the lateral origin, so for
the shipped UIC60, whose file already carries the 1:40 inclination, it is
the file's ``y``; for a rail file at another inclination (the shipped
measured rails are upright) it is the rotated ``y``, which differs from
the file's by about 0.025 mm per mm below the top of rail (0.35 mm at the
gauge-measuring depth of 14 mm).  Remove the depth from that prepared
rail.  The contact angle of every contact point of a simulation equals
``-atan`` of that rail's slope at ``rail_contact_y_mm``, on the crown as on
the gauge face.

References
----------
.. [1] T. Jendel, "Prediction of wheel profile wear: comparisons with field
   measurements", Wear 253 (2002) 89-99, doi:10.1016/S0043-1648(02)00087-X.
.. [2] R. Enblom, M. Berg, "Proposed procedure and trial simulation of rail
   profile evolution due to uniform wear", Proceedings of the Institution of
   Mechanical Engineers, Part F: Journal of Rail and Rapid Transit 222
   (2008) 15-25.

Examples
--------
>>> import numpy as np
>>> from highfi.profiles import standard
>>> from highfi.profiles.wear_removal import remove_wear, smoothed_wear_depth
>>> rail = standard("UIC60").resampled()
>>> y = np.arange(-60.0, 60.001, 0.5)
>>> depth = smoothed_wear_depth(y, np.where(np.abs(y) <= 10.0, 0.05, 0.0), 4.0)
>>> worn = remove_wear(rail, y, depth)
>>> step = worn.metadata["wear_step"]
>>> round(step["area_mm2"], 3), round(step["depth_integral_mm2"], 3), round(float(worn.z.min()), 3)
(1.026, 1.026, 0.05)
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.special import ndtr

from highfi.constants import GAUGE_MEASURING_DEPTH_MM
from highfi.profiles.gauge import gauge_point_y_mm
from highfi.profiles.profile import DEFAULT_STEP_MM, MAX_CROWN_WEAR_MM, RAIL, Profile
from highfi.profiles.smoothing import facing_surface

__all__ = ["SMOOTHING_KERNELS", "smoothed_wear_depth", "remove_wear"]

#: Kernels of :func:`smoothed_wear_depth`.
SMOOTHING_KERNELS = ("moving_average", "gaussian")
#: Arc-length spacing of the densified surface that is offset [mm], at most.
_DENSE_SPACING_MM = 0.05
#: Source columns of the smoothing matrix built at a time (bounds its memory).
_SMOOTHING_BLOCK = 2048


def _depth_arrays(func: str, y_mm, depth_mm) -> tuple[np.ndarray, np.ndarray]:
    """Validate a depth distribution; return it as float arrays or raise a one-line ValueError."""
    try:
        y = np.asarray(y_mm, dtype=float)
        depth = np.asarray(depth_mm, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{func}: y_mm and depth_mm must be arrays of numbers") from None
    if y.ndim != 1 or depth.ndim != 1 or y.size != depth.size:
        raise ValueError(f"{func}: y_mm and depth_mm must be 1-D arrays of equal length, "
                         f"got shapes {y.shape} and {depth.shape}")
    if y.size < 2:
        raise ValueError(f"{func}: y_mm and depth_mm need at least 2 points, got {y.size}")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(depth))):
        raise ValueError(f"{func}: y_mm and depth_mm must be finite (no NaN or inf)")
    if not np.all(np.diff(y) > 0):
        raise ValueError(f"{func}: y_mm must be strictly increasing")
    if depth.min() < 0:
        raise ValueError(f"{func}: depth_mm must be >= 0 (wear only removes material), "
                         f"got a minimum of {depth.min():g} mm")
    return y, depth


def smoothed_wear_depth(y_mm, depth_mm, length_mm: float,
                        kernel: str = "moving_average") -> np.ndarray:
    """Smooth a wear-depth distribution over a length, conserving its area exactly.

    Each sample's share of the worn area, ``q_j * depth_j`` with ``q_j`` the
    length of its cell (half-way to its neighbours, so that the sum is the
    trapezoidal rule), is spread over the cells ``[e_i, e_i+1]`` of the grid
    with the kernel centred on it: the fraction landing in cell ``i`` is the
    kernel's mass over that cell.  The fractions are normalised over the
    grid, so the area the kernel would carry beyond the grid's ends stays
    on it.  The result is the spread area over each cell's length: on a
    uniform grid and away from its ends, the moving average of the depth
    over ``length_mm``.

    Parameters
    ----------
    y_mm : array_like, shape (n,)
        Lateral positions, strictly increasing [mm]; any spacing.
    depth_mm : array_like, shape (n,)
        Wear depth at those positions, ``>= 0`` [mm].
    length_mm : float
        Smoothing length [mm], ``>= 0``: the full width of the moving average
        or, for ``kernel="gaussian"``, ``sqrt(12)`` standard deviations (the
        Gaussian with the moving average's variance, ``length_mm**2 / 12``).
        The KTH method smooths the accumulated wear before each update
        (see the module's references); a length of the order of the contact patch's width (a
        few mm) removes the scatter of the discrete contact positions
        without flattening the worn shape.  0 returns the depth unchanged.
    kernel : {"moving_average", "gaussian"}
        The smoothing kernel.

    Returns
    -------
    ndarray, shape (n,)
        Smoothed depth [mm], non-negative, with
        ``np.trapezoid(result, y_mm) == np.trapezoid(depth_mm, y_mm)`` to
        rounding.

    Raises
    ------
    ValueError
        For arrays of different shapes, fewer than 2 points, NaN or inf, a
        ``y_mm`` that does not increase, a negative depth, a negative or
        non-finite ``length_mm`` or an unknown kernel.

    Notes
    -----
    The cost is ``O(n**2)`` (built in blocks of columns): fine for the
    simulator's 241-point :data:`highfi.rail_damage.RAIL_GRID_MM`.

    Examples
    --------
    A spike of 1 mm on a 0.5 mm grid spread over 2 mm keeps its 0.5 mm^2:

    >>> import numpy as np
    >>> y = np.arange(-5.0, 5.001, 0.5)
    >>> spike = np.where(y == 0.0, 1.0, 0.0)
    >>> smooth = smoothed_wear_depth(y, spike, 2.0)
    >>> smooth[8:13].round(3).tolist()
    [0.125, 0.25, 0.25, 0.25, 0.125]
    >>> round(float(np.trapezoid(smooth, y)), 12)
    0.5
    """
    y, depth = _depth_arrays("smoothed_wear_depth", y_mm, depth_mm)
    if not (isinstance(length_mm, (int, float, np.number)) and math.isfinite(length_mm)
            and length_mm >= 0):
        raise ValueError(f"smoothed_wear_depth: length_mm must be finite and >= 0, "
                         f"got {length_mm!r}")
    if kernel not in SMOOTHING_KERNELS:
        raise ValueError(f"smoothed_wear_depth: kernel must be one of {SMOOTHING_KERNELS}, "
                         f"got {kernel!r}")
    if length_mm == 0 or not np.any(depth > 0):
        return depth.copy()
    edges = np.concatenate([[y[0]], 0.5 * (y[:-1] + y[1:]), [y[-1]]])
    cells = np.diff(edges)
    mass = cells * depth
    spread = np.zeros_like(y)
    for start in range(0, y.size, _SMOOTHING_BLOCK):
        source = slice(start, start + _SMOOTHING_BLOCK)
        with np.errstate(over="ignore"):  # a length of 1e-300 mm: every x is +-inf, clipped
            x = (edges[:, None] - y[None, source]) / length_mm
        if kernel == "moving_average":
            cdf = np.clip(x + 0.5, 0.0, 1.0)
        else:
            cdf = ndtr(math.sqrt(12.0) * x)
        fractions = np.diff(cdf, axis=0)
        fractions /= fractions.sum(axis=0)
        spread += fractions @ mass[source]
    return np.maximum(spread / cells, 0.0)


def _default_step_mm(profile: Profile) -> float:
    """The step of the profile's uniform increasing ``y`` grid, else :data:`DEFAULT_STEP_MM`.

    A resampled profile's recorded step is used as it is; another uniform
    grid's step is rounded to 12 significant digits (0.1, not 0.1 + 1e-17).
    """
    steps = np.diff(profile.y)
    step = float(np.mean(steps))
    if not (step > 0 and np.allclose(steps, step, rtol=1e-6, atol=1e-9)):
        return DEFAULT_STEP_MM
    recorded = profile.metadata.get("resampling", {}).get("step_mm")
    if recorded is not None and math.isclose(recorded, step, rel_tol=1e-6):
        return float(recorded)
    return float(f"{step:.12g}")


def _densified(y: np.ndarray, z: np.ndarray, spacing_mm: float):
    """The polyline with points inserted so that no segment is longer than ``spacing_mm``.

    Returns the points and their arc length; the original points are kept.
    """
    segment = np.hypot(np.diff(y), np.diff(z))
    keep = np.concatenate([[True], segment > 0])
    y, z, segment = y[keep], z[keep], segment[segment > 0]
    counts = np.maximum(np.ceil(segment / spacing_mm).astype(int), 1)
    start = np.repeat(np.arange(segment.size), counts)
    t = (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) \
        / np.repeat(counts, counts)
    dense_y = np.concatenate([y[start] + t * (y[start + 1] - y[start]), y[-1:]])
    dense_z = np.concatenate([z[start] + t * (z[start + 1] - z[start]), z[-1:]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(dense_y), np.diff(dense_z)))])
    return dense_y, dense_z, s


def _polygon_area(y: np.ndarray, z: np.ndarray) -> float:
    """Area of the closed polygon through the points (shoelace formula) [mm^2]."""
    return 0.5 * abs(float(np.dot(y, np.roll(z, -1)) - np.dot(z, np.roll(y, -1))))


def _accumulated_depth(previous, y: np.ndarray, depth: np.ndarray):
    """Add ``depth`` on ``y`` to a previous step's accumulated distribution (zero outside)."""
    if not previous:
        return y, depth
    y_old = np.asarray(previous["y_mm"], dtype=float)
    d_old = np.asarray(previous["depth_mm"], dtype=float)
    if y_old.shape == y.shape and np.array_equal(y_old, y):
        return y, d_old + depth
    grid = np.union1d(y_old, y)
    return grid, (np.interp(grid, y_old, d_old, left=0.0, right=0.0)
                  + np.interp(grid, y, depth, left=0.0, right=0.0))


def _read_only(values: np.ndarray) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


def remove_wear(rail: Profile, y_mm, depth_mm, *, step_mm: float | None = None,
                inclination_rad: float | None = None) -> Profile:
    """Return the rail with a wear depth removed from its surface along the normal.

    1. The rail's facing surface (the one a wheel sees: the minimum ``z``
       per ``y``, :func:`~highfi.profiles.smoothing.facing_surface`) is
       taken on the grid ``y = k * step_mm``; a rail already on that grid
       (a resampled or prepared rail) is used point for point.
    2. That surface is densified to points at most 0.05 mm apart along the
       arc, and each point moves into the material along the surface
       normal by the depth there, ``depth_mm`` interpolated linearly at the
       point's ``y`` on the grid ``y_mm`` (zero outside it).  With the unit
       tangent ``(t_y, t_z)`` from the negative- to the positive-``y`` end
       the outward normal is ``(t_z, -t_y)``, so a point ``(y, z)`` moves to
       ``(y - d t_z, z + d t_y)``: down on the crown, towards the field side
       on the gauge face.  Archard's depth is measured along the normal as
       this is (:mod:`highfi.damage.archard`).
    3. The moved polyline's facing surface is sampled on the same grid,
       over the original's lateral extent: grid points at an end that the
       moved surface no longer reaches (a worn end face moves inwards) take
       the depth of the moved end point, so the extent is kept from step to
       step.  It is intersected with the original material
       (``z = max(z_new, z_old)``), so material is only removed.

    The result is a function of ``y`` on a uniform grid, without loops or
    lips, for depths up to several mm (a smooth offset cannot fold on the
    convex head; see the notes for concave surfaces).

    Parameters
    ----------
    rail : Profile
        The rail in the frame of ``y_mm``.  For the simulator's wear depth
        that is the prepared rail,
        ``highfi.geometry.prepared_profile(rail, 0.1, RAIL_INCLINATION_RAD)``
        (see :mod:`highfi.profiles.wear_removal`), or the result of an
        earlier call on it.
    y_mm : array_like, shape (n,)
        Lateral grid of the depth in the rail's ``y`` coordinate, strictly
        increasing [mm], e.g. :data:`highfi.rail_damage.RAIL_GRID_MM`.
    depth_mm : array_like, shape (n,)
        Wear depth along the surface normal, ``>= 0`` and below 20 mm [mm],
        e.g. :func:`smoothed_wear_depth` of a traffic step's accumulated
        depth.  Where it does not vanish at the ends of the rail profile
        the ends are filled as in step 3, and the area between the two
        profiles there differs from the area the surface swept.
    step_mm : float, optional
        Grid step of the result [mm]; by default the rail's own step when
        it lies on a uniform grid, else
        :data:`~highfi.profiles.profile.DEFAULT_STEP_MM` (0.1 mm).
    inclination_rad : float, optional
        Inclination of the frame ``y_mm`` is given in (the simulator's:
        :data:`highfi.constants.RAIL_INCLINATION_RAD`).  When given, the
        rail must carry it (``rail.inclination_rad``), a guard against
        removing the depth in the frame of another inclination.

    Returns
    -------
    Profile
        The worn rail: same name, kind, inclination and lateral origin, on
        the grid ``k * step_mm`` (metadata ``resampling`` kept from the
        input).  Where no point of the rail is worn the coordinates are
        returned unchanged.  Metadata, accumulated over calls:
        ``worn_area_mm2`` (the cross-section area the surface swept as it
        moved, between the old surface and the moved one; where the depth
        vanishes at the ends, the area between the old and the new
        profile; summed), ``wear_depth_mm`` (``{"y_mm", "depth_mm"}``,
        the summed depth distributions, on the union of their grids),
        ``wear_depth_max_mm`` (its maximum), ``wear_steps``,
        ``gauge_point_shift_mm`` (the lateral move of the gauge point of
        :func:`highfi.profiles.gauge_point_y_mm`,
        :data:`~highfi.constants.GAUGE_MEASURING_DEPTH_MM` below the top of
        rail, summed); and for this call ``wear_step``: ``area_mm2``,
        ``depth_integral_mm2`` (the integral of the depth along the old
        surface) and ``depth_max_mm``.

    Raises
    ------
    ValueError
        For a profile that is not a rail, an invalid depth distribution
        (as :func:`smoothed_wear_depth`), a depth of 20 mm or more, a
        non-positive ``step_mm`` or a rail at another inclination than
        ``inclination_rad``.

    Notes
    -----
    Area.  Moving a surface of curvature ``kappa`` (convex positive) by
    ``d`` along its normal removes ``integral (d - kappa d**2 / 2) ds``:
    the integral of the depth along the surface to first order.  The
    relative difference is ``kappa d / 2``, 0.2 % for 1 mm on the 300 mm
    crown, 0.4 % for 0.1 mm on the 13 mm gauge corner; a wear loop's steps
    remove a few tenths of a mm at most.

    Vertical reference.  The result is NOT re-zeroed: its top of rail lies
    at ``z`` = the depth removed there, the rail's original ``z = 0`` being
    the track's top-of-rail height, unlike
    :meth:`~highfi.profiles.Profile.with_crown_wear` (the parametric crown
    wear of ``Scenario.rail_wear_mm``, which re-zeroes).  The contact
    geometry (:func:`highfi.geometry.contact_geometry`) uses the rail's
    ``z`` as it is and lowers the wheelset until it touches, so a common
    vertical wear of both rails changes nothing in it, but a different wear
    of the left and the right rail changes the cross level and the
    wheelset's roll, which re-zeroing each rail would hide.
    :func:`highfi.geometry.prepared_profile` passes a rail that already has
    the inclination and the grid step through unchanged, so the worn
    prepared rail keeps its level there; :meth:`Profile.inclined` (and
    with it ``prepared_profile`` for a rail at another inclination) and
    ``with_crown_wear`` re-zero through
    :func:`~highfi.profiles.profile.canonical_origin`.

    Lateral reference.  ``y`` is not shifted: the worn rail keeps the
    lateral origin, as a rail whose foot is fastened does.  But
    :func:`~highfi.geometry.contact_geometry` places each rail so that its
    gauge point lies at half the gauge; gauge-face wear moves that point
    by ``gauge_point_shift_mm`` towards the field side, so a table of the
    worn rails with the nominal gauge moves them back towards the track
    centre.  To keep the rails in place pass
    ``gauge_mm = nominal + left shift + right shift``.

    Limits.  A concave part of the surface with a radius below the depth
    would make the offset fold (a swallowtail); its upper branch is kept
    and the material under it is not removed.  The rail head's running
    surface is convex.  Parts of the rail hidden from above (undercuts,
    folds of a measured profile) are dropped by the facing surface.

    Examples
    --------
    A uniform 0.3 mm over a 300 mm crown moves it to a 299.7 mm circle with
    the same centre (at the ends, which move 0.03 mm inwards, the grid keeps
    its extent) and removes ``d L - d**2 / 2`` per radian the surface turns,
    ``1 - d / (2 R)`` of the depth's integral along the arc:

    >>> import numpy as np
    >>> y = np.round(np.arange(-30.0, 30.001, 0.1), 10)
    >>> crown = Profile(y, 300.0 - np.sqrt(300.0**2 - y**2), "rail", "R300")
    >>> grid = np.arange(-40.0, 40.001, 0.5)
    >>> worn = remove_wear(crown, grid, np.full(grid.size, 0.3))
    >>> inner = 300.0 - np.sqrt(299.7**2 - worn.y**2)
    >>> bool(np.allclose(worn.z[1:-1], inner[1:-1], atol=1e-5)), round(float(worn.z.min()), 6)
    (True, 0.3)
    >>> step = worn.metadata["wear_step"]
    >>> round(step["area_mm2"] / step["depth_integral_mm2"], 5), round(1 - 0.3 / 600.0, 5)
    (0.9995, 0.9995)
    """
    if not isinstance(rail, Profile):
        raise ValueError(f"remove_wear: rail must be a Profile, got {type(rail).__name__}")
    if rail.kind != RAIL:
        raise ValueError(f"remove_wear: profile {rail.name!r} is a {rail.kind}, not a rail")
    y, depth = _depth_arrays("remove_wear", y_mm, depth_mm)
    if depth.max() >= MAX_CROWN_WEAR_MM:
        raise ValueError(f"remove_wear: depth_mm must be below {MAX_CROWN_WEAR_MM:g} mm, "
                         f"got a maximum of {depth.max():g} mm")
    step = _default_step_mm(rail) if step_mm is None else step_mm
    if not (isinstance(step, (int, float, np.number)) and math.isfinite(step) and step > 0):
        raise ValueError(f"remove_wear: step_mm must be positive, got {step_mm!r}")
    if inclination_rad is not None and not math.isclose(
            rail.inclination_rad, inclination_rad, rel_tol=0.0, abs_tol=1e-12):
        raise ValueError(f"remove_wear: the depth is in the frame of inclination "
                         f"{inclination_rad:.6g} rad but rail {rail.name!r} is at "
                         f"{rail.inclination_rad:.6g} rad; pass the prepared (inclined) rail")

    # 1. The facing surface on the grid k * step (the rail itself when it lies on it).
    base_y, base_z = facing_surface(rail.y, rail.z, step, keep_min=True)
    if base_y.size == rail.y.size and np.allclose(base_y, rail.y, rtol=0.0, atol=1e-9):
        base_y, base_z = rail.y, rail.z  # exactly the rail's points, not rounded copies
    # 2. Densify and move along the normal.
    dense_y, dense_z, s = _densified(base_y, base_z, min(_DENSE_SPACING_MM, 0.5 * step))
    d = np.interp(dense_y, y, depth, left=0.0, right=0.0)
    if not np.any(d > 0):
        return replace(rail, metadata=_worn_metadata(rail.metadata, y, depth, 0.0, 0.0, 0.0))
    ty, tz = np.gradient(dense_y, s), np.gradient(dense_z, s)
    norm = np.hypot(ty, tz)
    ty, tz = ty / norm, tz / norm
    moved_y, moved_z = dense_y - d * tz, dense_z + d * ty
    # 3. Its facing surface on the original grid (grid points it no longer reaches at
    # the depth of the moved end points), intersected with the original material.
    new_y, new_z = facing_surface(moved_y, moved_z, step, keep_min=True)
    k_base = np.rint(base_y / step)
    new_z = np.interp(k_base, np.rint(new_y / step), new_z, left=moved_z[0], right=moved_z[-1])
    new_z = np.maximum(new_z, base_z)
    new_y = base_y

    # The area swept by the rail's surface: the old surface out, the moved one back.
    area = _polygon_area(np.concatenate([dense_y, moved_y[::-1]]),
                         np.concatenate([dense_z, moved_z[::-1]]))
    integral = float(np.trapezoid(d, s))
    step_max = float(d.max())
    shift = _gauge_point_y_mm(new_y, new_z) - _gauge_point_y_mm(base_y, base_z)
    metadata = _worn_metadata(rail.metadata, y, depth, area, integral, step_max, shift)
    return replace(rail, y=new_y, z=new_z, metadata=metadata)


def _gauge_point_y_mm(y: np.ndarray, z: np.ndarray) -> float:
    """The gauge point of :func:`highfi.profiles.gauge_point_y_mm` on a surface grid [mm]."""
    return gauge_point_y_mm(Profile(y, z, RAIL, "surface"), GAUGE_MEASURING_DEPTH_MM)


def _worn_metadata(previous: dict, y: np.ndarray, depth: np.ndarray, area: float,
                   integral: float, step_max: float, shift: float = 0.0) -> dict:
    """The metadata of a worn rail: this step's values and the sums over steps."""
    grid, total = _accumulated_depth(previous.get("wear_depth_mm"), y, depth)
    return {
        **previous,
        "worn_area_mm2": previous.get("worn_area_mm2", 0.0) + area,
        "wear_depth_mm": {"y_mm": _read_only(grid), "depth_mm": _read_only(total)},
        "wear_depth_max_mm": float(total.max()),
        "wear_steps": previous.get("wear_steps", 0) + 1,
        "gauge_point_shift_mm": previous.get("gauge_point_shift_mm", 0.0) + shift,
        "wear_step": {"area_mm2": area, "depth_integral_mm2": integral,
                      "depth_max_mm": step_max},
    }
