"""Wheel-rail contact geometry of a wheelset on a track.

For each lateral shift of the wheelset the module finds the roll angle at
which both wheels touch their rails (rigid profiles), the contact point on
each side and, where the gap function has a second local minimum within the
elastic approach, the second (two-point, flange) contact.  The results are
tabulated on a fine grid of shifts for the curving solver, which interpolates.

Coordinates
-----------
Track frame: ``Y`` lateral in mm, positive towards the LEFT rail; ``Z``
vertical in mm, positive downward; origin at the track centre at top-of-rail
height.  A positive lateral shift moves the wheelset towards the left rail,
bringing the left wheel's flange towards the left rail's gauge face.  A
positive roll angle lifts the left wheel.

Each side uses its own profile coordinates (see :mod:`highfi.profiles`):
``y`` positive towards the field side, ``z`` downward.  The left side maps
``y`` to ``+Y``, the right side to ``-Y``, so one right-side profile serves
both sides as its mirror image.

Placement: the rails are inclined to ``rail_inclination_rad`` and placed so
that their gauge points (on the gauge face, ``gauge_depth_mm`` below the top
of rail) lie at ``Y = +-gauge_mm / 2``.  The wheels' flange backs lie at
``+-back_to_back_mm / 2``; their tape circles (70 mm from the flange back)
have the nominal rolling radius ``wheel_radius_m``.

Method
------
The gap is measured vertically: for every wheel point the distance down to
the rail surface at the same ``Y``.  Its minimum is where both surfaces have
parallel tangents, the exact contact condition of two rigid profiles in the
plane.  For a given roll angle the wheelset drops until the smaller of the
two sides' minimum gaps closes; the roll angle at which both sides close at
once (the minimum gaps are equal) is found by safeguarded secant steps, as
the gap difference rises monotonically with the roll.  The secant steps
evaluate only the wheel points whose gap at the previous shift lay within
1 mm of their side's lowest; the gaps of every point at the roll found then
confirm it, or, where the contact has jumped to a point outside that set,
the steps are repeated on every point.  The contact point is refined
between grid points by a parabola through the gap minimum.

Per contact point the table holds the rolling radius, the contact angle
(positive where the rail surface rises towards the field side, as on the
gauge face), the lateral positions on rail and wheel (profile coordinates)
and both profiles' curvatures there.

References
----------
.. [1] EN 13715, *Railway applications: wheelsets and bogies, wheels, tread
   profile* (the S1002 wheel and its tape circle), CEN.
.. [2] EN 13674-1, *Railway applications: track, rail, part 1: Vignole
   railway rails 46 kg/m and above* (UIC60, now 60E1), CEN.
.. [3] EN 13848-1, *Railway applications: track, track geometry quality,
   part 1: characterisation of track geometry* (the gauge, measured 14 mm
   below the top of rail), CEN.
.. [4] EN 15302, *Railway applications: method for determining the
   equivalent conicity*, CEN.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numba import njit

from highfi.constants import (BACK_TO_BACK_MM, GAUGE_MEASURING_DEPTH_MM, NOMINAL_WHEEL_RADIUS_M,
                              RAIL_INCLINATION_RAD, TAPE_CIRCLE_FROM_FLANGE_BACK_MM,
                              TRACK_GAUGE_MM)
from highfi.nonhertz import NO_SURFACE_MM, SEPARATION_POINTS, SEPARATION_STEP_MM
from highfi.profiles import RAIL, WHEEL, Profile, gauge_point_y_mm

__all__ = ["ContactGeometry", "contact_geometry", "contact_table", "TRACK_DEFAULTS",
           "SIDES", "FIELDS", "SEPARATION_COLUMN"]

#: Nominal track and wheelset dimensions (EN 13715 / EN 13674 standard values).
TRACK_DEFAULTS = {
    "gauge_mm": TRACK_GAUGE_MM,
    "gauge_depth_mm": GAUGE_MEASURING_DEPTH_MM,
    "back_to_back_mm": BACK_TO_BACK_MM,
    "wheel_radius_m": NOMINAL_WHEEL_RADIUS_M,
    "rail_inclination_rad": RAIL_INCLINATION_RAD,
    "max_gap_mm": 0.1,
    "min_separation_mm": 2.0,
    "step_mm": 0.1,
}

SIDES = ("left", "right")
#: Quantities stored per shift, side and contact point, in this order.
FIELDS = ("present", "gap_mm", "contact_angle_rad", "rolling_radius_m",
          "rail_contact_y_mm", "wheel_contact_y_mm", "curvature_wheel_per_m",
          "curvature_rail_per_m")
_PRESENT, _GAP, _ANGLE, _RADIUS, _RAIL_Y, _WHEEL_Y, _K_WHEEL, _K_RAIL = range(len(FIELDS))
#: Column of ``ContactGeometry.values`` where each point's separation samples
#: begin: after :data:`FIELDS`, :data:`highfi.nonhertz.SEPARATION_POINTS`
#: samples of the undeformed separation normal to the contact plane [mm] at
#: ``s = (k - n//2) * SEPARATION_STEP_MM`` along it (the non-Hertzian patch).
SEPARATION_COLUMN = len(FIELDS)

#: Two contact points of neighbouring grid shifts are the same point when their
#: positions on the wheel differ by less than this [mm].
MATCH_TOLERANCE_MM = 1.0
#: Gap by which a point present at only one of two neighbouring grid shifts
#: opens between them [mm]: more than any elastic approach.
FADE_GAP_MM = 0.5
#: Where a candidate point of :func:`blend_rows` comes from: both rows, or one.
_IN_BOTH, _ONLY_A, _ONLY_B = 0, 1, 2
# Roll angles searched [rad]; a wheelset on its rails rolls by a few mrad.
_ROLL_LIMIT = 0.05
_ROLL_ITERATIONS = 80
_ROLL_TOLERANCE_MM = 1e-10
# A second minimum must be the lowest gap within this half-window [grid points].
_LOCAL_MIN_WINDOW = 10
# The roll at a shift is solved on the wheel points whose gap at the previous
# shift lay within this of that side's minimum [mm], then checked on all of
# them: between neighbouring shifts of the table (0.1 mm) a gap moves by a
# fraction of a millimetre.
_CANDIDATE_GAP_MM = 1.0


@dataclass(frozen=True)
class ContactGeometry:
    """Contact-geometry table of one wheelset on one track.

    Attributes
    ----------
    shifts_mm : ndarray, shape (n,)
        Lateral shifts of the wheelset, uniform grid [mm].
    roll_rad : ndarray, shape (n,)
        Roll angle of the wheelset at each shift [rad].
    values : ndarray, shape (n, 2, 2, F)
        Per shift, side (0 left, 1 right) and contact point (0 tread side,
        1 second point towards the flange) the quantities named in
        :data:`FIELDS`, then, in a table built with separations, the
        separation samples (:data:`SEPARATION_COLUMN`; ``F = len(FIELDS) +
        SEPARATION_POINTS``, else ``len(FIELDS)``); absent points have
        ``present = 0`` and NaN elsewhere.
    track : dict
        The track and wheelset dimensions used.
    wheel_names, rail_names : tuple of str
        Profile names, left then right.
    """

    shifts_mm: np.ndarray
    roll_rad: np.ndarray
    values: np.ndarray
    track: dict
    wheel_names: tuple
    rail_names: tuple

    @property
    def has_separation(self) -> bool:
        """Whether the table holds the separation samples of the non-Hertzian patch."""
        return self.values.shape[-1] > SEPARATION_COLUMN

    def field(self, name: str) -> np.ndarray:
        """One quantity of :data:`FIELDS` for every shift, side and point, shape (n, 2, 2)."""
        return self.values[..., FIELDS.index(name)]

    def to_frame(self) -> pd.DataFrame:
        """One row per shift, side and present contact point."""
        n = self.shifts_mm.size
        shift, side, point = np.meshgrid(np.arange(n), np.arange(2), np.arange(2), indexing="ij")
        present = self.field("present") > 0
        frame = pd.DataFrame({
            "lateral_shift_mm": self.shifts_mm[shift[present]],
            "side": np.array(SIDES)[side[present]],
            "point": point[present],
            "roll_rad": self.roll_rad[shift[present]],
        })
        for index, name in enumerate(FIELDS[1:], start=1):
            frame[name] = self.values[..., index][present]
        return frame

    def interpolate(self, shift_mm: float) -> np.ndarray:
        """Interpolation of the table at one shift, shape ``values.shape[1:]``.

        See :func:`interpolate_row`; shifts outside the table raise ValueError.
        """
        if not self.shifts_mm[0] <= shift_mm <= self.shifts_mm[-1]:
            raise ValueError(f"shift {shift_mm} mm outside the contact table "
                             f"[{self.shifts_mm[0]}, {self.shifts_mm[-1]}] mm")
        out = np.empty(self.values.shape[1:])
        interpolate_row(self.values, self.shifts_mm[0], self.shifts_mm[1] - self.shifts_mm[0],
                        float(shift_mm), out)
        return out

    def interpolate_roll(self, shift_mm: float) -> float:
        """Roll angle of the wheelset at one shift [rad], linear between grid shifts."""
        return float(np.interp(shift_mm, self.shifts_mm, self.roll_rad))

    def carrying_point(self, name: str) -> np.ndarray:
        """One quantity of :data:`FIELDS` at the carrying (zero-gap) point of each side.

        Returns shape (n, 2): per shift, left and right.
        """
        gap = np.where(self.field("present") > 0, self.field("gap_mm"), np.inf)
        carrying = np.argmin(gap, axis=2)
        return np.take_along_axis(self.field(name), carrying[..., None], axis=2)[..., 0]

    def rolling_radius_difference(self) -> np.ndarray:
        """``r_left - r_right`` at the carrying (zero-gap) point of each side [m]."""
        r = self.carrying_point("rolling_radius_m")
        return r[:, 0] - r[:, 1]

    def contact_angle_difference(self) -> np.ndarray:
        """``delta_left - delta_right`` at the carrying point of each side [rad]."""
        d = self.carrying_point("contact_angle_rad")
        return d[:, 0] - d[:, 1]

    def equivalent_conicity(self, amplitude_mm: float = 3.0) -> float:
        """Equivalent conicity for a kinematic oscillation of amplitude ``amplitude_mm``.

        Harmonic linearisation of the rolling-radius difference, as in the
        EN 15302 approach: the conicity of the linear wheelset whose
        ``delta_r = 2 lambda y`` does the same work over one cycle
        ``y = y_hat sin(t)``:
        ``lambda = 1 / (2 pi y_hat) * integral_0^2pi delta_r(y_hat sin t) sin t dt``.
        EN 15302 quotes the value at ``y_hat = 3 mm``.

        References
        ----------
        .. [1] EN 15302, *Railway applications: method for determining the
       equivalent conicity*, European Committee for Standardization (CEN).

        Examples
        --------
        New S1002 wheels on new UIC60 rails inclined 1:40:

        >>> import numpy as np
        >>> from highfi.profiles import standard
        >>> table = contact_geometry(standard("S1002"), standard("UIC60"),
        ...                          shifts_mm=np.arange(-4, 4.001, 0.1))
        >>> round(table.equivalent_conicity(3.0), 3)
        0.186
        """
        largest = min(-self.shifts_mm[0], self.shifts_mm[-1])
        if not 0 < amplitude_mm <= largest:
            raise ValueError(f"amplitude_mm must lie in (0, {largest}] mm, got {amplitude_mm}")
        t = np.linspace(0.0, 2.0 * np.pi, 721)
        delta_r = np.interp(amplitude_mm * np.sin(t), self.shifts_mm,
                            self.rolling_radius_difference())
        integral = np.trapezoid(delta_r * np.sin(t), t)
        return float(integral / (2.0 * np.pi * amplitude_mm * 1e-3))


@njit(cache=True)
def blend_rows(row_a, row_b, t, out):
    """Blend the contact points of two table rows (shape (2, 2, F)) with weight ``t`` on ``b``.

    The points of the two rows are matched by their position on the wheel
    (within :data:`MATCH_TOLERANCE_MM`), not by their label, and matched
    points are interpolated linearly.  A point found in only one row keeps
    its geometry while its gap opens linearly by :data:`FADE_GAP_MM`
    towards the row where it is absent, so the load it carries fades out
    continuously and a contact jump becomes a short two-point transition.
    The points of one row open alike, keeping the differences of their
    gaps (opening each to the same gap instead loaded a point that its own
    row leaves unloaded, such as the tread beside a flange-root contact).
    Where the two rows hold more than two points between them, the contact
    migrates along the wheel through them (:func:`_migrate`); the
    tread-side point comes first, as in the table.
    """
    nf = row_a.shape[2]
    candidates = np.empty((4, nf))
    origin = np.empty(4, dtype=np.int64)
    for s in range(2):
        count = 0
        used = np.zeros(2, dtype=np.bool_)
        for p in range(2):
            if row_a[s, p, 0] <= 0:
                continue
            best = -1
            best_distance = MATCH_TOLERANCE_MM
            for q in range(2):
                if row_b[s, q, 0] > 0 and not used[q]:
                    d = abs(row_b[s, q, _WHEEL_Y] - row_a[s, p, _WHEEL_Y])
                    if d < best_distance:
                        best = q
                        best_distance = d
            if best >= 0:
                used[best] = True
                origin[count] = _IN_BOTH
                for f in range(nf):
                    candidates[count, f] = (1.0 - t) * row_a[s, p, f] + t * row_b[s, best, f]
            else:
                origin[count] = _ONLY_A
                candidates[count, :] = row_a[s, p, :]
                candidates[count, _GAP] += t * FADE_GAP_MM
            count += 1
        for q in range(2):
            if row_b[s, q, 0] > 0 and not used[q]:
                origin[count] = _ONLY_B
                candidates[count, :] = row_b[s, q, :]
                candidates[count, _GAP] += (1.0 - t) * FADE_GAP_MM
                count += 1
        if count > 2:
            count = _migrate(candidates, origin, count, t)
        first = 1 if count == 2 and candidates[1, _WHEEL_Y] > candidates[0, _WHEEL_Y] else 0
        for p in range(count):
            out[s, p, :] = candidates[(first + p) % count, :]
        for p in range(count, 2):
            out[s, p, 0] = 0.0
            for f in range(1, nf):
                out[s, p, f] = np.nan


@njit(cache=True)
def _mean_wheel_y(candidates, origin, count, kind):
    """Mean position on the wheel [mm] of the candidates from ``kind``."""
    total = 0.0
    n = 0
    for c in range(count):
        if origin[c] == kind:
            total += candidates[c, _WHEEL_Y]
            n += 1
    return total / n


@njit(cache=True)
def _slide(candidates, origin, both, t):
    """Keep the point of both rows and one point sliding from row a's own to row b's.

    Where each row holds a point of its own on the same side of the point
    they share, the two are one contact that moved farther along the wheel
    than :data:`MATCH_TOLERANCE_MM` between the grid shifts (a tread contact
    on a crown-worn head): it is interpolated, its fades taken off; returns 2.
    """
    a = 0
    b = 0
    for c in range(3):
        if origin[c] == _ONLY_A:
            a = c
        elif origin[c] == _ONLY_B:
            b = c
    sliding = (1.0 - t) * candidates[a, :] + t * candidates[b, :]
    sliding[_GAP] = ((1.0 - t) * (candidates[a, _GAP] - t * FADE_GAP_MM)
                     + t * (candidates[b, _GAP] - (1.0 - t) * FADE_GAP_MM))
    candidates[0, :] = candidates[both, :]
    candidates[1, :] = sliding
    return 2


@njit(cache=True)
def _migrate(candidates, origin, count, t):
    """The two points kept of three or four between two rows (in place); returns 2.

    The candidates are put in the order the contact takes along the wheel:
    the points of row ``a`` only, the farther from row ``b``'s first, a
    point of both rows, then the points of row ``b`` only, the nearer to
    row ``a``'s first.  Of ``n`` candidates, ``P[j]`` and ``P[j + 1]`` are
    kept for ``t`` in ``[j, j + 1] / (n - 1)``; each point is opened, on top
    of its fade, towards the ends of the time it is kept, linearly from the
    middle of its time to its ends (not at ``t = 0`` or 1, where it stands
    in its row), until it stands :data:`FADE_GAP_MM` above the other kept
    point.  A point therefore carries no load when it is exchanged, and the
    forces stay continuous while the contact jumps (the tread, the flange
    root and the flank of a thin flange; across a crown-worn head).  Of
    three, where rows ``a`` and ``b`` each hold one of their own on the
    same side of the point they share, the two are one sliding contact
    instead (:func:`_slide`).
    """
    n = count
    # More than two points between two rows of at most two each: both rows
    # hold a point of their own.
    a_y = _mean_wheel_y(candidates, origin, n, _ONLY_A)
    b_y = _mean_wheel_y(candidates, origin, n, _ONLY_B)
    if n == 3:
        both = 0
        for c in range(n):
            if origin[c] == _IN_BOTH:
                both = c
        m_y = candidates[both, _WHEEL_Y]
        if origin[both] == _IN_BOTH and (a_y - m_y) * (b_y - m_y) > 0.0:
            return _slide(candidates, origin, both, t)
    key = np.empty(n)
    for c in range(n):
        if origin[c] == _ONLY_A:   # first, the farther from row b first
            key[c] = -1e6 - abs(candidates[c, _WHEEL_Y] - b_y)
        elif origin[c] == _IN_BOTH:
            key[c] = 0.0
        else:                      # last, the nearer to row a first
            key[c] = 1e6 + abs(candidates[c, _WHEEL_Y] - a_y)
    order = np.argsort(key)
    h = 1.0 / (n - 1)
    j = min(int(t / h), n - 2)
    kept = np.empty((2, candidates.shape[1]))
    for m in range(2):
        kept[m, :] = candidates[order[j + m], :]
    base = (kept[0, _GAP], kept[1, _GAP])
    for m in range(2):
        centre = (j + m) * h
        weight = 0.0
        if t < centre and centre - h > 1e-12:
            weight = min(1.0, (centre - t) / h)
        elif t > centre and centre + h < 1.0 - 1e-12:
            weight = min(1.0, (t - centre) / h)
        # Opened to FADE_GAP_MM above the other kept point where it is exchanged.
        kept[m, _GAP] += weight * (FADE_GAP_MM + max(0.0, base[1 - m] - base[m]))
    candidates[:2, :] = kept
    return 2


@njit(cache=True)
def interpolate_row(values, shift0_mm, step_mm, shift_mm, out):
    """Interpolate the table ``values`` (shape (n, 2, 2, F)) at ``shift_mm`` into ``out``.

    The two neighbouring grid shifts are blended by :func:`blend_rows`.
    """
    n = values.shape[0]
    pos = (shift_mm - shift0_mm) / step_mm
    i = int(np.floor(pos))
    if i < 0:
        i = 0
    if i > n - 2:
        i = n - 2
    blend_rows(values[i], values[i + 1], pos - i, out)


@njit(cache=True)
def _blend_tables(values_a, values_b, t, out):
    for n in range(values_a.shape[0]):
        blend_rows(values_a[n], values_b[n], t, out[n])


def blend_geometries(a: ContactGeometry, b: ContactGeometry, t: float) -> ContactGeometry:
    """A table between two tables of the same shifts, weight ``t`` in [0, 1] on ``b``.

    Used to interpolate between rail states (e.g. crown-wear levels): each
    shift's contact points are blended as by :func:`blend_rows`.
    """
    if not np.array_equal(a.shifts_mm, b.shifts_mm):
        raise ValueError("blend_geometries: the tables must have the same shifts")
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"blend_geometries: t must lie in [0, 1], got {t}")
    values = np.empty_like(a.values)
    _blend_tables(a.values, b.values, float(t), values)
    return ContactGeometry(shifts_mm=a.shifts_mm, roll_rad=(1 - t) * a.roll_rad + t * b.roll_rad,
                           values=values, track=a.track, wheel_names=a.wheel_names,
                           rail_names=a.rail_names)


@njit(cache=True)
def _point_gap(shift_mm, c, s, sign, k, wheel_y, wheel_z, rail_y0, rail_step, rail_z,
               wheel_offset_mm, rail_offset_mm, radius_mm):
    """Vertical gap [mm] from wheel point ``k`` of one side down to its rail, and the
    point's lateral position in the rail's profile coordinates [mm]; both NaN where
    the point lies beyond the rail profile.  ``c``, ``s``: cosine and sine of the roll.
    """
    # Wheel point relative to the axle centre: lateral sign*(offset + y), down radius + z.
    yw = sign * (wheel_offset_mm + wheel_y[k])
    zw = radius_mm + wheel_z[k]
    Y = shift_mm + c * yw + s * zw
    Z = -s * yw + c * zw
    u = sign * Y - rail_offset_mm  # rail profile coordinate
    pos = (u - rail_y0) / rail_step
    i = int(np.floor(pos))
    if i < 0 or i >= rail_z.size - 1:
        return np.nan, np.nan
    t = pos - i
    return (1.0 - t) * rail_z[i] + t * rail_z[i + 1] - Z, u


@njit(cache=True)
def _side_gaps(shift_mm, roll, sign, wheel_y, wheel_z, rail_y0, rail_step, rail_z,
               wheel_offset_mm, rail_offset_mm, radius_mm, gaps, rail_pos):
    """Vertical gaps from the wheel points of one side down to its rail.

    The wheelset axle is at height 0 (the caller subtracts the common drop).
    ``gaps`` and ``rail_pos`` receive, per wheel point, the gap [mm] and the
    point's lateral position in the rail's profile coordinates [mm] (NaN
    where the wheel point lies beyond the rail profile).
    """
    c = np.cos(roll)
    s = np.sin(roll)
    for k in range(wheel_y.size):
        gaps[k], rail_pos[k] = _point_gap(shift_mm, c, s, sign, k, wheel_y, wheel_z, rail_y0,
                                          rail_step, rail_z, wheel_offset_mm, rail_offset_mm,
                                          radius_mm)


@njit(cache=True)
def _candidate_min_gap(shift_mm, roll, sign, candidates, count, wheel_y, wheel_z, rail_y0,
                       rail_step, rail_z, wheel_offset_mm, rail_offset_mm, radius_mm):
    """Smallest gap of one side over the wheel points ``candidates[:count]`` [mm]:
    the gaps of :func:`_side_gaps`, not stored."""
    c = np.cos(roll)
    s = np.sin(roll)
    best = np.inf
    for m in range(count):
        gap = _point_gap(shift_mm, c, s, sign, candidates[m], wheel_y, wheel_z, rail_y0,
                         rail_step, rail_z, wheel_offset_mm, rail_offset_mm, radius_mm)[0]
        if gap < best:
            best = gap
    return best


@njit(cache=True)
def _select_candidates(gaps, margin_mm, candidates):
    """Indices of the finite gaps within ``margin_mm`` of the smallest into ``candidates``;
    returns how many."""
    low = _nan_argmin(gaps)[1]
    count = 0
    for k in range(gaps.size):
        if gaps[k] <= low + margin_mm:
            candidates[count] = k
            count += 1
    return count


@njit(cache=True)
def _all_candidates(candidates):
    """Every wheel point into ``candidates``; returns how many."""
    for k in range(candidates.size):
        candidates[k] = k
    return candidates.size


@njit(cache=True)
def _nan_argmin(values):
    best = np.inf
    index = -1
    for k in range(values.size):
        if values[k] < best:
            best = values[k]
            index = k
    return index, best


@njit(cache=True)
def _roll_mismatch(shift_mm, roll, args_left, args_right, gaps_l, pos_l, gaps_r, pos_r):
    """Left minus right minimum gap at a roll angle [mm]; rises with the roll.

    Evaluates every wheel point and leaves the gaps in the arrays."""
    _side_gaps(shift_mm, roll, 1.0, *args_left, gaps_l, pos_l)
    _side_gaps(shift_mm, roll, -1.0, *args_right, gaps_r, pos_r)
    return _nan_argmin(gaps_l)[1] - _nan_argmin(gaps_r)[1]


@njit(cache=True)
def _candidate_mismatch(shift_mm, roll, args_left, args_right, cand_l, count_l, cand_r,
                        count_r):
    """:func:`_roll_mismatch` over the candidate wheel points only [mm]."""
    return (_candidate_min_gap(shift_mm, roll, 1.0, cand_l, count_l, *args_left)
            - _candidate_min_gap(shift_mm, roll, -1.0, cand_r, count_r, *args_right))


@njit(cache=True)
def _secant_roll(shift_mm, guess, args_left, args_right, cand_l, count_l, cand_r, count_r):
    """Roll angle at which the candidate points of both wheels touch [rad].

    Lifting the left wheel (roll > 0) opens the left gap and closes the right
    one, so the gap mismatch rises with the roll: secant steps from
    ``guess``, kept inside a bracket that bisection shrinks whenever a secant
    step would leave it.
    """
    lo = -_ROLL_LIMIT
    hi = _ROLL_LIMIT
    x0 = guess
    f0 = _candidate_mismatch(shift_mm, x0, args_left, args_right, cand_l, count_l, cand_r,
                             count_r)
    x1 = guess + 1e-5
    for _ in range(_ROLL_ITERATIONS):
        if f0 < 0.0:
            lo = max(lo, x0)
        else:
            hi = min(hi, x0)
        f1 = _candidate_mismatch(shift_mm, x1, args_left, args_right, cand_l, count_l,
                                 cand_r, count_r)
        if abs(f1) < _ROLL_TOLERANCE_MM or hi - lo < 1e-13:
            break
        if f1 < 0.0:
            lo = max(lo, x1)
        else:
            hi = min(hi, x1)
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0) if f1 != f0 else 0.5 * (lo + hi)
        if not lo < x2 < hi:
            x2 = 0.5 * (lo + hi)
        x0, f0 = x1, f1
        x1 = x2
    return x1


@njit(cache=True)
def _solve_roll(shift_mm, guess, args_left, args_right, gaps_l, pos_l, gaps_r, pos_r,
                cand_l, cand_r, counts):
    """Roll angle at which both wheels touch; returns (roll, common minimum gap).

    The secant steps (:func:`_secant_roll`) run on the candidate points
    ``cand_l[:counts[0]]`` and ``cand_r[:counts[1]]``; the gaps of every
    point at the roll found then confirm it (each side's smallest gap is a
    candidate's), or the steps are repeated on every point.  The gap arrays
    are left holding every point's gap at the roll returned, and the
    candidates are replaced by those of this shift.
    """
    roll = _secant_roll(shift_mm, guess, args_left, args_right, cand_l, counts[0], cand_r,
                        counts[1])
    mismatch = _roll_mismatch(shift_mm, roll, args_left, args_right, gaps_l, pos_l, gaps_r, pos_r)
    if not abs(mismatch) < _ROLL_TOLERANCE_MM and counts[0] + counts[1] < gaps_l.size + gaps_r.size:
        counts[0] = _all_candidates(cand_l)
        counts[1] = _all_candidates(cand_r)
        roll = _secant_roll(shift_mm, guess, args_left, args_right, cand_l, counts[0], cand_r,
                            counts[1])
        _roll_mismatch(shift_mm, roll, args_left, args_right, gaps_l, pos_l, gaps_r, pos_r)
    counts[0] = _select_candidates(gaps_l, _CANDIDATE_GAP_MM, cand_l)
    counts[1] = _select_candidates(gaps_r, _CANDIDATE_GAP_MM, cand_r)
    return roll, min(_nan_argmin(gaps_l)[1], _nan_argmin(gaps_r)[1])


@njit(cache=True)
def _is_local_minimum(gaps, k):
    if not np.isfinite(gaps[k]):
        return False
    for d in range(1, _LOCAL_MIN_WINDOW + 1):
        for j in (k - d, k + d):
            if 0 <= j < gaps.size and np.isfinite(gaps[j]) and gaps[j] < gaps[k]:
                return False
    return True


@njit(cache=True)
def _refine(gaps, k):
    """Sub-grid offset (in grid points) and gap of the parabola through k-1, k, k+1."""
    if k <= 0 or k >= gaps.size - 1 or not (np.isfinite(gaps[k - 1]) and np.isfinite(gaps[k + 1])):
        return 0.0, gaps[k]
    g0 = gaps[k - 1]
    g1 = gaps[k]
    g2 = gaps[k + 1]
    curv = g0 - 2.0 * g1 + g2
    if curv <= 0.0:
        return 0.0, g1
    offset = 0.5 * (g0 - g2) / curv
    if offset > 0.5:
        offset = 0.5
    if offset < -0.5:
        offset = -0.5
    return offset, g1 - 0.25 * (g0 - g2) * offset


@njit(cache=True)
def _lerp(values, k, offset):
    j = k + 1 if offset >= 0 else k - 1
    if j < 0 or j >= values.size:
        return values[k]
    return values[k] + abs(offset) * (values[j] - values[k])


@njit(cache=True)
def _interp_uniform(y0, step, values, u):
    pos = (u - y0) / step
    i = int(np.floor(pos))
    if i < 0:
        i = 0
    if i > values.size - 2:
        i = values.size - 2
    t = pos - i
    return (1.0 - t) * values[i] + t * values[i + 1]


@njit(cache=True)
def _store_point(out, k, gaps, rail_pos, common, wheel_y, wheel_z, wheel_kappa, rail_y0,
                 rail_step, rail_slope, rail_kappa, radius_mm):
    offset, gap = _refine(gaps, k)
    u = _lerp(rail_pos, k, offset)
    out[_PRESENT] = 1.0
    out[_GAP] = max(gap - common, 0.0)
    out[_ANGLE] = -np.arctan(_interp_uniform(rail_y0, rail_step, rail_slope, u))
    out[_RADIUS] = (radius_mm + _lerp(wheel_z, k, offset)) * 1e-3
    out[_RAIL_Y] = u
    out[_WHEEL_Y] = _lerp(wheel_y, k, offset)
    out[_K_WHEEL] = _lerp(wheel_kappa, k, offset)
    out[_K_RAIL] = _interp_uniform(rail_y0, rail_step, rail_kappa, u)
    if out.size > SEPARATION_COLUMN:
        _store_separation(out, k, u, gap, gaps, rail_pos, np.cos(out[_ANGLE]))


@njit(cache=True)
def _store_separation(out, k, u_contact, gap_contact, gaps, rail_pos, cos_d):
    """Separation across the patch, normal to the contact plane, into ``out[SEPARATION_COLUMN:]``.

    The vertical gap ``g`` at a lateral distance ``dY`` from the contact
    point becomes the normal separation ``(g - g_c) cos(delta)`` at
    ``s = dY / cos(delta)`` along the contact plane (exact to second order
    for surfaces tangent at the contact point).  The wheel points are
    ordered by their rail coordinate, so one walk, from ``k`` down to the
    first sample and on upwards, finds each sample's neighbours; beyond
    either profile the separation is :data:`highfi.nonhertz.NO_SURFACE_MM`.
    """
    n = gaps.size
    half = SEPARATION_POINTS // 2
    i = k
    for j in range(SEPARATION_POINTS):
        u = u_contact + (j - half) * SEPARATION_STEP_MM * cos_d
        while i > 0 and np.isfinite(rail_pos[i]) and rail_pos[i] > u:
            i -= 1
        while i < n - 2 and np.isfinite(rail_pos[i + 1]) and rail_pos[i + 1] < u:
            i += 1
        value = NO_SURFACE_MM
        if np.isfinite(rail_pos[i]) and np.isfinite(rail_pos[i + 1]) \
                and rail_pos[i] <= u <= rail_pos[i + 1] and rail_pos[i + 1] > rail_pos[i]:
            t = (u - rail_pos[i]) / (rail_pos[i + 1] - rail_pos[i])
            g = (1.0 - t) * gaps[i] + t * gaps[i + 1]
            if np.isfinite(g):
                value = max((g - gap_contact) * cos_d, 0.0)
        out[SEPARATION_COLUMN + j] = value


@njit(cache=True)
def _side_points(out, gaps, rail_pos, common, max_gap, min_sep_points, wheel_y, wheel_z,
                 wheel_kappa, rail_y0, rail_step, rail_slope, rail_kappa, radius_mm):
    """Fill the contact points of one side (out shape (2, F)) from its gap function."""
    for p in range(2):
        out[p, _PRESENT] = 0.0
        for f in range(1, out.shape[1]):
            out[p, f] = np.nan
    first, g_first = _nan_argmin(gaps)
    if first < 0:
        return
    second = -1
    g_second = np.inf
    for k in range(gaps.size):
        if abs(k - first) >= min_sep_points and gaps[k] - g_first <= max_gap \
                and gaps[k] < g_second and _is_local_minimum(gaps, k):
            second = k
            g_second = gaps[k]
    # Point 0 lies on the tread side (larger wheel y), point 1 towards the flange.
    if second >= 0 and wheel_y[second] > wheel_y[first]:
        first, second = second, first
    _store_point(out[0], first, gaps, rail_pos, common, wheel_y, wheel_z, wheel_kappa,
                 rail_y0, rail_step, rail_slope, rail_kappa, radius_mm)
    if second >= 0:
        _store_point(out[1], second, gaps, rail_pos, common, wheel_y, wheel_z, wheel_kappa,
                     rail_y0, rail_step, rail_slope, rail_kappa, radius_mm)


@njit(cache=True)
def _table_kernel(shifts_mm, wheel_left, wheel_right, rail_left, rail_right, offsets,
                  radius_mm, max_gap, min_sep_points, roll_out, values):
    """Contact geometry for every shift; see :func:`contact_geometry`."""
    wy_l, wz_l, wk_l = wheel_left
    wy_r, wz_r, wk_r = wheel_right
    ry0_l, rstep_l, rz_l, rs_l, rk_l = rail_left
    ry0_r, rstep_r, rz_r, rs_r, rk_r = rail_right
    wheel_offset, rail_offset_l, rail_offset_r = offsets
    gaps_l = np.empty(wy_l.size)
    pos_l = np.empty(wy_l.size)
    gaps_r = np.empty(wy_r.size)
    pos_r = np.empty(wy_r.size)
    args_l = (wy_l, wz_l, ry0_l, rstep_l, rz_l, wheel_offset, rail_offset_l, radius_mm)
    args_r = (wy_r, wz_r, ry0_r, rstep_r, rz_r, wheel_offset, rail_offset_r, radius_mm)
    # Every wheel point is a candidate at the first shift.
    cand_l = np.empty(wy_l.size, dtype=np.int64)
    cand_r = np.empty(wy_r.size, dtype=np.int64)
    counts = np.array([_all_candidates(cand_l), _all_candidates(cand_r)])
    for n in range(shifts_mm.size):
        # The roll extrapolated from the two previous shifts.
        guess = 2.0 * roll_out[n - 1] - roll_out[n - 2] if n > 1 else (roll_out[0] if n else 0.0)
        roll, common = _solve_roll(shifts_mm[n], guess, args_l, args_r, gaps_l, pos_l, gaps_r,
                                   pos_r, cand_l, cand_r, counts)
        roll_out[n] = roll
        _side_points(values[n, 0], gaps_l, pos_l, common, max_gap, min_sep_points, wy_l, wz_l,
                     wk_l, ry0_l, rstep_l, rs_l, rk_l, radius_mm)
        _side_points(values[n, 1], gaps_r, pos_r, common, max_gap, min_sep_points, wy_r, wz_r,
                     wk_r, ry0_r, rstep_r, rs_r, rk_r, radius_mm)


def prepared_profile(profile: Profile, step_mm: float, inclination_rad: float | None = None):
    """The profile inclined (rails, when ``inclination_rad`` is given) and resampled.

    A profile already in that state (from an earlier call, possibly worn
    since with :meth:`~highfi.profiles.Profile.with_crown_wear`, which keeps
    the grid) is used as it is, so callers can prepare a profile once.  Other
    preparations are cached per profile object (the last
    :data:`_PREPARED_CACHE_SIZE`).
    """
    already_inclined = inclination_rad is None or profile.inclination_rad == inclination_rad
    if already_inclined and profile.metadata.get("resampling", {}).get("step_mm") == step_mm:
        return profile
    key = (id(profile), step_mm, inclination_rad)
    cached = _PREPARED.get(key)
    if cached is None or cached[0] is not profile:
        inclined = profile if already_inclined else profile.inclined(inclination_rad)
        cached = (profile, inclined.resampled(step_mm=step_mm))
        _PREPARED[key] = cached
        while len(_PREPARED) > _PREPARED_CACHE_SIZE:
            _PREPARED.pop(next(iter(_PREPARED)))
    return cached[1]


# Prepared profiles by (id(profile), step, inclination); the profile is kept
# alongside so that its id cannot be reused while the entry lives.
_PREPARED: dict = {}
_PREPARED_CACHE_SIZE = 32


def _pair(value, kind):
    """(left, right) profiles from one profile or a pair."""
    pair = (value, value) if isinstance(value, Profile) else tuple(value)
    if len(pair) != 2 or not all(isinstance(p, Profile) for p in pair):
        raise ValueError(f"expected a {kind} Profile or a (left, right) pair of them")
    for profile in pair:
        if profile.kind != kind:
            raise ValueError(f"profile {profile.name!r} is a {profile.kind}, expected a {kind}")
    return pair


def _check_track(track):
    unknown = set(track) - set(TRACK_DEFAULTS)
    if unknown:
        raise ValueError(f"unknown track parameter(s) {sorted(unknown)}; "
                         f"known: {sorted(TRACK_DEFAULTS)}")
    merged = {**TRACK_DEFAULTS, **track}
    limits = {
        "gauge_mm": (1000.0, 1700.0), "gauge_depth_mm": (5.0, 25.0),
        "back_to_back_mm": (900.0, 1600.0), "wheel_radius_m": (0.2, 0.7),
        "rail_inclination_rad": (-0.1, 0.1), "max_gap_mm": (0.0, 2.0),
        "min_separation_mm": (0.1, 50.0), "step_mm": (0.01, 1.0),
    }
    for name, (lo, hi) in limits.items():
        value = merged[name]
        if not (isinstance(value, (int, float)) and lo <= value <= hi):
            raise ValueError(f"{name} must lie in [{lo}, {hi}], got {value!r}")
    return merged


def contact_geometry(wheel, rail, shifts_mm=None, *, separation: bool = True,
                     **track) -> ContactGeometry:
    """Tabulate the contact geometry of a wheelset over its lateral shift.

    Parameters
    ----------
    wheel : Profile or (Profile, Profile)
        Wheel profile, used on both sides (mirrored on the left), or the
        (left, right) pair.
    rail : Profile or (Profile, Profile)
        Rail profile or (left, right) pair, in its own inclination; it is
        brought to ``rail_inclination_rad`` first.
    shifts_mm : array_like, optional
        Uniform, increasing grid of lateral shifts [mm]; default -12 to
        12 mm in 0.1 mm steps.
    separation : bool
        Whether to store each point's separation samples, which only the
        non-Hertzian patch (:mod:`highfi.nonhertz`) uses: they are 161 of
        the 169 numbers per point, so a table without them takes a
        twentieth of the memory and blends twenty times faster.
    **track
        Any of :data:`TRACK_DEFAULTS`: ``gauge_mm`` (1435), ``gauge_depth_mm``
        (14), ``back_to_back_mm`` (1360), ``wheel_radius_m`` (0.46),
        ``rail_inclination_rad`` (atan(1/40)), ``max_gap_mm`` (0.1: the
        elastic approach within which a second minimum of the gap counts as a
        second contact point), ``min_separation_mm`` (2: how far apart on the
        wheel two contact points must be), ``step_mm`` (0.1: the grid of the
        resampled profiles).

    Returns
    -------
    ContactGeometry

    References
    ----------
    .. [1] EN 13848-1, *Railway applications: track, track geometry quality,
       part 1: characterisation of track geometry*, CEN (gauge and its
       measuring depth).
    .. [2] EN 13715, *Railway applications: wheelsets and bogies, wheels, tread
       profile*, CEN (flange-back spacing and tape circle).

    Examples
    --------
    A 1:40 cone on the canted UIC60 touches the 300 mm crown where the slopes
    match; with the roll of the wheelset its equivalent conicity is
    ``lambda / (1 - lambda (r0 + R) / l)``, ``l`` the half distance between
    the contact points:

    >>> import numpy as np
    >>> from highfi.profiles import Profile, standard
    >>> y = np.linspace(-69.0, 60.0, 1291)
    >>> cone = Profile(y, -y / 40.0, "wheel", "cone 1:40")
    >>> table = contact_geometry(cone, standard("UIC60"), shifts_mm=np.arange(-4, 4.001, 0.1))
    >>> half_distance = 750.0 + float(table.field("wheel_contact_y_mm")[40, 0, 0])
    >>> expected = (1 / 40) / (1 - (1 / 40) * (460.0 + 300.0) / half_distance)
    >>> round(table.equivalent_conicity(3.0), 4), round(expected, 4)
    (0.0256, 0.0256)
    """
    params = _check_track(track)
    wheels = _pair(wheel, WHEEL)
    rails = _pair(rail, RAIL)
    if shifts_mm is None:
        shifts_mm = np.round(np.arange(-120, 121) * 0.1, 10)
    shifts_mm = np.asarray(shifts_mm, dtype=float)
    steps = np.diff(shifts_mm)
    if shifts_mm.ndim != 1 or shifts_mm.size < 2 or not np.all(np.isfinite(shifts_mm)) \
            or not (np.all(steps > 0) and np.allclose(steps, steps[0], rtol=1e-6)):
        raise ValueError("shifts_mm must be a uniform increasing grid of at least two shifts")
    step = params["step_mm"]
    wheel_data = []
    for profile in wheels:
        resampled = prepared_profile(profile, step)
        wheel_data.append((np.ascontiguousarray(resampled.y), np.ascontiguousarray(resampled.z),
                           np.ascontiguousarray(resampled.curvature_per_m())))
    rail_data = []
    rail_offsets = []
    for profile in rails:
        resampled = prepared_profile(profile, step, params["rail_inclination_rad"])
        y_gauge = gauge_point_y_mm(resampled, params["gauge_depth_mm"])
        # Profile coordinate u = sign*Y - offset puts the gauge point at |Y| = gauge/2.
        rail_offsets.append(0.5 * params["gauge_mm"] - y_gauge)
        rail_data.append((float(resampled.y[0]), float(resampled.y[1] - resampled.y[0]),
                          np.ascontiguousarray(resampled.z),
                          np.ascontiguousarray(resampled.slope()),
                          np.ascontiguousarray(resampled.curvature_per_m())))
    wheel_offset = 0.5 * params["back_to_back_mm"] + TAPE_CIRCLE_FROM_FLANGE_BACK_MM
    roll = np.empty(shifts_mm.size)
    values = np.empty((shifts_mm.size, 2, 2,
                       len(FIELDS) + (SEPARATION_POINTS if separation else 0)))
    _table_kernel(shifts_mm, wheel_data[0], wheel_data[1], rail_data[0], rail_data[1],
                  (wheel_offset, rail_offsets[0], rail_offsets[1]),
                  params["wheel_radius_m"] * 1e3, params["max_gap_mm"],
                  max(1, int(round(params["min_separation_mm"] / step))), roll, values)
    return ContactGeometry(shifts_mm=shifts_mm, roll_rad=roll, values=values, track=params,
                           wheel_names=tuple(p.name for p in wheels),
                           rail_names=tuple(p.name for p in rails))


def contact_table(wheel, rail, shifts_mm=None, **track) -> pd.DataFrame:
    """Contact-geometry table as a DataFrame, one row per shift, side and contact point.

    Columns: ``lateral_shift_mm``, ``side`` ("left"/"right"), ``point`` (0 on
    the tread side, 1 the second point towards the flange), ``roll_rad``,
    ``gap_mm`` (0 for a carrying point, the remaining gap for a second point
    within the elastic approach), ``contact_angle_rad``, ``rolling_radius_m``,
    ``rail_contact_y_mm``, ``wheel_contact_y_mm`` (profile coordinates, see
    :mod:`highfi.profiles`), ``curvature_wheel_per_m``,
    ``curvature_rail_per_m`` (convex positive).  Parameters as for
    :func:`contact_geometry`.
    """
    return contact_geometry(wheel, rail, shifts_mm, **track).to_frame()
