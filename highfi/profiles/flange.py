"""Flange dimensions of a wheel profile, and the same wheel with a thinner flange.

The three flange dimensions of EN 15313 [1]_ (the in-service limits of a
wheel) and EN 13715 [2]_ (the tread profiles), in mm:

* ``Sd``, flange thickness: the lateral distance from the flange back to the
  active (tread-facing) flange face, measured 10 mm above the tread datum;
* ``Sh``, flange height: the radial height of the flange tip above the tread
  datum;
* ``qR``, flange slope dimension: the lateral distance between the ``Sd``
  point and the point of the flange face 2 mm below (radially inside) the
  flange tip.

The tread datum is the tape circle, 70 mm from the flange back
(:data:`highfi.constants.TAPE_CIRCLE_FROM_FLANGE_BACK_MM`).  In the
package's wheel coordinates (:mod:`highfi.profiles.profile`) the tape circle
is ``y = 0, z = 0``, heights above it are ``z`` (``z`` grows with the radius)
and the flange back is the plane ``y = -70 mm``.  That plane is the
reference, whether or not the flange back face is among the points: it is
the flange back of the S1002 file (whose first point, commented out, lies on
it) and the ``X = 0`` reference of MiniProf wheel files, from which MiniProf
measures ``Sd``.  On the nominal S1002 this gives the ``Sd = 32.5 mm`` and
``Sh = 28 mm`` of EN 13715 and the ``qR`` of about 10.8 mm quoted for it.

:func:`with_flange_thickness` makes the thin-flange wheels of a wheel
population: the same tread with the flange face worn to a given ``Sd``.

References
----------
.. [1] EN 15313:2016, Railway applications - In-service wheelset operation
   requirements - In-service and off-vehicle wheelset maintenance (the
   dimensions ``Sd``, ``Sh``, ``qR`` and their limits, ``Sd >= 22 mm``
   for thin flanges).
.. [2] EN 13715:2020, Railway applications - Wheelsets and bogies - Wheels -
   Tread profile (profile S1002, flange thickness 32.5 mm, flange height
   28 mm; the tape circle 70 mm from the flange back).

Examples
--------
>>> from highfi.profiles import flange_dimensions, standard, with_flange_thickness
>>> s1002 = standard("S1002")
>>> {key: round(value, 1) for key, value in flange_dimensions(s1002).items()}
{'flange_thickness_mm': 32.5, 'flange_height_mm': 28.0, 'qr_mm': 10.8}
>>> worn = with_flange_thickness(s1002, 28.0)
>>> worn.name, round(flange_dimensions(worn)["flange_thickness_mm"], 3)
('S1002 Sd28', 28.0)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from highfi.constants import TAPE_CIRCLE_FROM_FLANGE_BACK_MM
from highfi.profiles.profile import WHEEL, Profile, canonical_origin

__all__ = ["SD_MEASURING_HEIGHT_MM", "QR_DEPTH_BELOW_TIP_MM", "MIN_FLANGE_THICKNESS_MM",
           "FACE_SHIFT_PEAK_HEIGHT_MM", "FACE_SHIFT_END_HEIGHT_MM", "flange_dimensions",
           "with_flange_thickness"]

#: Height above the tread datum (tape circle) at which ``Sd`` is measured [mm]
#: (EN 15313, EN 13715).
SD_MEASURING_HEIGHT_MM = 10.0
#: Radial depth below the flange tip of the second ``qR`` point [mm] (EN 15313).
QR_DEPTH_BELOW_TIP_MM = 2.0
#: Smallest flange thickness :func:`with_flange_thickness` makes [mm]: the
#: in-service limit of EN 15313 for thin flanges.
MIN_FLANGE_THICKNESS_MM = 22.0
#: Height above the tape circle of the flange-face point that
#: :func:`with_flange_thickness` moves furthest [mm] (a modelling choice).
FACE_SHIFT_PEAK_HEIGHT_MM = 5.0
#: Height above the tape circle where that shift has died out on the way from
#: the flange root to the tread [mm] (a modelling choice).
FACE_SHIFT_END_HEIGHT_MM = 1.0

#: Peak of the normalised compression density ``(1 - t**4)**2 / (32/45)`` (at ``t = 0``).
_RISE_PEAK = 45.0 / 32.0
#: Smallest local lateral scale factor of the flange face allowed (below: too sharp a tip).
_MIN_STRETCH = 0.1
#: Agreement of the thinned flange's ``Sd`` with the request [mm].
_SD_TOLERANCE_MM = 1e-6
_NAME_SUFFIX = re.compile(r" Sd\d+(\.\d+)?$")


@dataclass(frozen=True)
class _Flange:
    """A wheel in its upright axes and the points of its flange (mm)."""

    y: np.ndarray  # the profile's points, ordered from negative to positive y
    z: np.ndarray
    height: np.ndarray  # z above the tape circle
    tip: int  # index of the flange tip (highest point at y < 0)
    sh: float  # flange height
    sd_y: float  # y of the Sd point on the flange face
    qr_y: float  # y of the flange-face point 2 mm below the tip

    @property
    def thickness(self) -> float:
        return self.sd_y + TAPE_CIRCLE_FROM_FLANGE_BACK_MM


def flange_dimensions(profile: Profile) -> dict[str, float]:
    """Return the flange thickness ``Sd``, flange height ``Sh`` and ``qR`` of a wheel, in mm.

    Measured as EN 15313 [1]_ and EN 13715 [2]_ define them, in the wheel's
    own axes (an inclined wheel is turned back first):

    * ``Sd``: lateral distance from the flange back (the plane ``y = -70 mm``
      of the package's wheel coordinates) to the flange face at
      ``SD_MEASURING_HEIGHT_MM`` = 10 mm above the tape circle;
    * ``Sh``: height of the flange tip (the highest point at ``y < 0``) above
      the tape circle;
    * ``qR``: lateral distance between the ``Sd`` point and the flange-face
      point ``QR_DEPTH_BELOW_TIP_MM`` = 2 mm below the flange tip.

    The flange-face points are the first crossings of those heights along
    the profile curve from the flange tip towards the tread, linearly
    interpolated between the points.

    Parameters
    ----------
    profile : Profile
        A wheel profile reaching the tape circle ``y = 0``.

    Returns
    -------
    dict
        ``flange_thickness_mm`` (Sd), ``flange_height_mm`` (Sh) and
        ``qr_mm`` (qR), floats in mm.

    Raises
    ------
    ValueError
        For a rail profile, or a wheel without a flange (no tip at least
        12 mm above the tape circle, dropping 2 mm on its back side, with a
        face coming down to 10 mm before the tape circle).

    References
    ----------
    .. [1] EN 15313:2016, Railway applications - In-service wheelset
       operation requirements - In-service and off-vehicle wheelset
       maintenance.
    .. [2] EN 13715:2020, Railway applications - Wheelsets and bogies -
       Wheels - Tread profile.

    Examples
    --------
    The nominal S1002 (EN 13715: Sd 32.5 mm, Sh 28 mm, qR 10.8 mm) and a
    measured wheel:

    >>> from highfi.profiles import measured, standard
    >>> dims = flange_dimensions(standard("S1002"))
    >>> round(dims["flange_thickness_mm"], 2), round(dims["flange_height_mm"], 2)
    (32.5, 28.0)
    >>> round(dims["qr_mm"], 1)
    10.8
    >>> round(flange_dimensions(measured("Car7358_0001r"))["flange_thickness_mm"], 2)
    31.76
    """
    flange = _flange(profile, "flange_dimensions")
    return {"flange_thickness_mm": flange.thickness, "flange_height_mm": flange.sh,
            "qr_mm": flange.sd_y - flange.qr_y}


def with_flange_thickness(profile: Profile, thickness_mm: float) -> Profile:
    """Return the wheel with its flange face worn to the flange thickness ``thickness_mm``.

    The active (tread-facing) flange face is moved towards the flange back by
    a smooth lateral shift of its points, ``y -> y - A W(y)``, keeping each
    point's height ``z``:

    * ``W`` rises from 0 at the flange tip to 1 at the face point
      ``FACE_SHIFT_PEAK_HEIGHT_MM`` (5 mm) above the tape circle, with the
      density ``(1 - t**4)**2`` in the normalised distance ``t`` from the
      tip; the face between is compressed laterally, most near the tip;
    * ``W`` falls back to 0, as ``1 - (10u**3 - 15u**4 + 6u**5)``, where the
      face has come down to ``FACE_SHIFT_END_HEIGHT_MM`` (1 mm) above the
      tape circle, or at the tape circle if that comes first;
    * ``A`` is solved so that the ``Sd`` of the result
      (:func:`flange_dimensions`) is ``thickness_mm``; the ``Sd`` point itself
      moves by exactly the thinning.

    The shift is continuous with a continuous slope everywhere, and with a
    continuous curvature except at the flange tip (where the surface is
    level, so the slope stays continuous).  The flange tip, the flange back
    side and the tread from the end of the blend outwards (in any case from
    the tape circle to the field side) keep their points unchanged; ``Sh``
    is unchanged, ``qR`` shrinks (the face steepens, as a worn flange face
    does).  Points move only towards the flange back along a face that
    falls towards the tread, so material is only removed.  Where a measured
    face does not fall monotonically (saw-tooth measurement noise) the moved
    points are also clipped to the original surface, and points of the
    original are added where a straight segment would cut across one of its
    dips, so that no part of the result lies outside the original wheel.
    Tread hollowing and the wear of the flange root are not modelled
    separately.

    Parameters
    ----------
    profile : Profile
        A wheel with a flange (see :func:`flange_dimensions`).
    thickness_mm : float
        Wanted flange thickness ``Sd`` in mm, from
        ``MIN_FLANGE_THICKNESS_MM`` = 22 mm (the EN 15313 [1]_ limit for thin
        flanges) up to the profile's own ``Sd``.

    Returns
    -------
    Profile
        The worn wheel, named e.g. ``"S1002 Sd28"`` (a previous ``" Sd..."``
        suffix is replaced); ``metadata`` holds its ``flange_thickness_mm``,
        ``flange_height_mm`` and ``qr_mm`` as measured by
        :func:`flange_dimensions` (replacing any from a file header) and
        accumulates ``flange_thinning_mm``.  An inclined wheel is worn in its
        own axes and returned with its inclination.

    Raises
    ------
    ValueError
        For a rail or a wheel without a flange, a ``thickness_mm`` outside
        the allowed range, or a flange tip too narrow for the thinning.

    References
    ----------
    .. [1] EN 15313:2016, Railway applications - In-service wheelset
       operation requirements - In-service and off-vehicle wheelset
       maintenance.

    Examples
    --------
    >>> from highfi.profiles import standard
    >>> worn = with_flange_thickness(standard("S1002"), 26.5)
    >>> worn.name, round(worn.metadata["flange_thickness_mm"], 3)
    ('S1002 Sd26.5', 26.5)
    >>> round(worn.metadata["flange_height_mm"], 2), round(worn.metadata["qr_mm"], 2)
    (28.0, 7.4)
    >>> with_flange_thickness(standard("S1002"), 35.0)
    Traceback (most recent call last):
    ...
    ValueError: with_flange_thickness: thickness_mm must lie in [22, 32.50] mm for 'S1002', got 35.0
    """
    caller = "with_flange_thickness"
    flange = _flange(profile, caller)
    own = flange.thickness
    try:
        thickness_mm = float(thickness_mm)
    except (TypeError, ValueError):
        raise ValueError(f"{caller}: thickness_mm must be a number in mm, "
                         f"got {thickness_mm!r}") from None
    if own < MIN_FLANGE_THICKNESS_MM:
        raise ValueError(f"{caller}: {profile.name!r} has a flange thickness of {own:.2f} mm, "
                         f"below the {MIN_FLANGE_THICKNESS_MM:g} mm limit; cannot thin it")
    if not (math.isfinite(thickness_mm)
            and MIN_FLANGE_THICKNESS_MM <= thickness_mm <= own + _SD_TOLERANCE_MM):
        raise ValueError(f"{caller}: thickness_mm must lie in [{MIN_FLANGE_THICKNESS_MM:g}, "
                         f"{own:.2f}] mm for {profile.name!r}, got {thickness_mm}")
    y, z = _thinned(flange, thickness_mm, profile.name)
    worn = replace(profile, y=y, z=z, inclination_rad=0.0)
    if profile.inclination_rad != 0.0:
        worn = worn.inclined(profile.inclination_rad)
    thinning = profile.metadata.get("flange_thinning_mm", 0.0) + own - thickness_mm
    name = f"{_NAME_SUFFIX.sub('', profile.name)} Sd{thickness_mm:g}"
    metadata = {**profile.metadata, **flange_dimensions(worn), "flange_thinning_mm": thinning}
    return replace(worn, name=name, metadata=metadata)


def _flange(profile: Profile, caller: str) -> _Flange:
    """Find the flange of ``profile`` in its canonical, upright axes, else raise ValueError."""
    label = f"{caller}: profile {profile.name!r}"
    if profile.kind != WHEEL:
        raise ValueError(f"{label} is a {profile.kind}, not a wheel")
    upright = profile.inclined(0.0) if profile.inclination_rad != 0.0 else profile
    y, z = upright.y, upright.z
    if y[0] > y[-1]:
        y, z = y[::-1], z[::-1]
    try:
        datum = float(z[0] - canonical_origin(y, z, WHEEL)[1][0])
    except ValueError as error:
        raise ValueError(f"{label}: {error}") from None
    height = z - datum
    if not np.any(y < 0.0):
        raise ValueError(f"{label} has no flange: no points at y < 0")
    tip = int(np.argmax(np.where(y < 0.0, height, -np.inf)))
    sh = float(height[tip])
    lowest = SD_MEASURING_HEIGHT_MM + QR_DEPTH_BELOW_TIP_MM
    if sh < lowest:
        raise ValueError(f"{label} has no flange: its highest point at y < 0 is {sh:.2f} mm "
                         f"above the tape circle, a flange reaches at least {lowest:g} mm")
    if tip == 0 or height[:tip].min() > sh - QR_DEPTH_BELOW_TIP_MM:
        raise ValueError(f"{label} has no flange tip: the profile does not come down "
                         f"{QR_DEPTH_BELOW_TIP_MM:g} mm on the flange-back side of its "
                         f"highest point y = {y[tip]:.2f} mm")
    sd_y = _face_crossing(y, height, tip, SD_MEASURING_HEIGHT_MM)
    if sd_y is None or sd_y >= 0.0:
        raise ValueError(f"{label} has no flange face: the profile does not come down to "
                         f"{SD_MEASURING_HEIGHT_MM:g} mm above the tape circle between its "
                         f"flange tip and y = 0")
    qr_y = _face_crossing(y, height, tip, sh - QR_DEPTH_BELOW_TIP_MM)
    return _Flange(y, z, height, tip, sh, sd_y, qr_y)


def _face_crossing(y: np.ndarray, z: np.ndarray, start: int, height: float) -> float | None:
    """Return ``y`` where the curve first reaches ``z = height`` after point ``start``."""
    za, zb = z[start:-1], z[start + 1:]
    crossing = np.flatnonzero(((za - height) * (zb - height) <= 0.0) & (za != zb))
    if crossing.size == 0:
        return None
    i = start + int(crossing[0])
    t = (height - z[i]) / (z[i + 1] - z[i])
    return float(y[i] + t * (y[i + 1] - y[i]))


def _shift_weight(y: np.ndarray, tip_y: float, peak_y: float, end_y: float) -> np.ndarray:
    """Return the face-shift weight ``W(y)``: 0 at the tip, 1 at ``peak_y``, 0 from ``end_y``."""
    weight = np.zeros_like(y)
    rise = (y > tip_y) & (y <= peak_y)
    t = (y[rise] - tip_y) / (peak_y - tip_y)
    # integral of the density (1 - t^4)^2 = 1 - 2 t^4 + t^8, normalised by its integral 32/45
    weight[rise] = (t - 0.4 * t**5 + t**9 / 9.0) / (32.0 / 45.0)
    fall = (y > peak_y) & (y < end_y)
    u = (y[fall] - peak_y) / (end_y - peak_y)
    weight[fall] = 1.0 - u**3 * (10.0 - 15.0 * u + 6.0 * u**2)  # 1 - smootherstep
    return weight


def _thinned(flange: _Flange, thickness_mm: float, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Return the upright points of the flange worn to ``thickness_mm`` (Sd)."""
    y, z, height, tip = flange.y, flange.z, flange.height, flange.tip
    tip_y = float(y[tip])
    peak_y = _face_crossing(y, height, tip, FACE_SHIFT_PEAK_HEIGHT_MM)
    end_y = _face_crossing(y, height, tip, FACE_SHIFT_END_HEIGHT_MM)
    end_y = 0.0 if end_y is None else min(end_y, 0.0)
    if peak_y is None or not flange.sd_y < peak_y < end_y:
        raise ValueError(f"with_flange_thickness: profile {name!r}: its flange face does not "
                         f"come down to {FACE_SHIFT_PEAK_HEIGHT_MM:g} mm above the tape "
                         "circle before y = 0")
    # the face: the points after the tip up to the first one at or beyond end_y
    datum = float(z[0] - height[0])
    after = np.arange(y.size) > tip
    face = np.flatnonzero(after & (np.cumsum(after & (y >= end_y)) == 0))
    if face.size < 3:
        raise ValueError(f"with_flange_thickness: profile {name!r} has too few points on its "
                         f"flange face ({face.size}) to move it")
    weight = _shift_weight(y[face], tip_y, peak_y, end_y)
    sd_weight = float(_shift_weight(np.array([flange.sd_y]), tip_y, peak_y, end_y)[0])
    amplitude = (flange.thickness - thickness_mm) / sd_weight
    # the smallest lateral scale factor of the face, at the tip: 1 - A max(W')
    if 1.0 - amplitude * _RISE_PEAK / (peak_y - tip_y) < _MIN_STRETCH:
        raise ValueError(f"with_flange_thickness: the flange tip of {name!r} is too narrow to "
                         f"thin its flange to {thickness_mm:g} mm")

    def worn(amplitude: float) -> tuple[np.ndarray, np.ndarray, float]:
        face_y = y[face] - amplitude * weight
        face_z = np.minimum(z[face], _upper_envelope(y, z, face_y)[0])
        # the moved face with the tip before it and the unchanged point after it
        end = face[-1] + 1
        part_y, part_z = _kept_below(np.concatenate([[y[tip]], face_y, [y[end]]]),
                                     np.concatenate([[z[tip]], face_z, [z[end]]]), y, z)
        y_new = np.concatenate([y[:tip], part_y, y[end + 1:]])
        z_new = np.concatenate([z[:tip], part_z, z[end + 1:]])
        sd_y = _face_crossing(y_new, z_new - datum, tip, SD_MEASURING_HEIGHT_MM)
        return y_new, z_new, sd_y + TAPE_CIRCLE_FROM_FLANGE_BACK_MM

    y_new, z_new, sd = worn(amplitude)
    for _ in range(20):  # Newton steps with the slope -W(y_Sd)
        if abs(sd - thickness_mm) <= _SD_TOLERANCE_MM:
            break
        amplitude += (sd - thickness_mm) / sd_weight
        y_new, z_new, sd = worn(amplitude)
    return y_new, z_new


def _kept_below(part_y: np.ndarray, part_z: np.ndarray, y: np.ndarray,
                z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Insert points into the polyline ``part`` so that it nowhere rises above ``(y, z)``.

    ``part``'s points already lie on or below the upper envelope of ``(y, z)``;
    a straight segment of ``part`` can still pass above a point of ``(y, z)``
    where that dips (saw-tooth measurement noise).  Such points are inserted
    into the segment that passes above them, at the envelope's height.
    """
    for _ in range(10):
        inside = np.flatnonzero((y > part_y.min()) & (y < part_y.max()))
        above, segment, t = _upper_envelope(part_y, part_z, y[inside])
        below = _upper_envelope(y, z, y[inside])[0]
        bad = np.flatnonzero(above > below + 1e-12)
        if bad.size == 0:
            break
        order = np.lexsort((t[bad], segment[bad]))
        bad = bad[order]
        part_y = np.insert(part_y, segment[bad] + 1, y[inside][bad])
        part_z = np.insert(part_z, segment[bad] + 1, below[bad])
    return part_y, part_z


def _upper_envelope(y: np.ndarray, z: np.ndarray,
                    query: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the largest ``z`` of the polyline ``(y, z)`` at each ``query`` (``inf`` outside).

    Also returns, per query, the segment that gives it and the position ``t``
    in ``[0, 1]`` along that segment.
    """
    ya, yb, za, zb = y[:-1], y[1:], z[:-1], z[1:]
    q = query[:, None]
    inside = (np.minimum(ya, yb) <= q) & (q <= np.maximum(ya, yb))
    dy = yb - ya
    t = np.clip(np.divide(q - ya, dy, out=np.zeros((query.size, dy.size)), where=dy != 0),
                0.0, 1.0)
    values = np.where(inside, za + t * (zb - za), -np.inf)
    segment = values.argmax(axis=1)
    rows = np.arange(query.size)
    envelope = values[rows, segment]
    return np.where(np.isfinite(envelope), envelope, np.inf), segment, t[rows, segment]
