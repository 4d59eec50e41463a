"""The bogie's contacts at a lateral offset from its quasi-static equilibrium.

The contact scatter (:mod:`highfi.scatter`) moves both wheelsets of a bogie
laterally by an offset from their equilibrium positions relative to the
rails: the track irregularities, gauge variation and wheel tolerances that
cause it have wavelengths longer than the wheelbase, so the two wheelsets
share it.  At the offset position (:func:`offset_state`) each wheelset
keeps its equilibrium's yaw angle and only the torque balances are solved
again, for the spins (the default, ``ModelAssumptions.scatter_resteers =
0``); or, with ``scatter_resteers = 1``, the yaw-moment balances too, for
the yaw angles (the bogie re-steers quasi-statically at every offset).
The lateral force balance is released: the difference is the dynamic force
of the track that holds the wheelsets at the offset.

Why the yaws are held: a wheelset that wanders about its equilibrium is
moving, and its yaw follows its lateral velocity, not its shift.  In the
time-domain tier (:mod:`highfi.dynamics`, QN1) the leading wheelset's mean
angle of attack at a given shift to the rails stays at its equilibrium's
across the spread (freight wagon in R2500: 0.03-0.18 mrad over shifts of
-2.3 to +3.9 mm, equilibrium 0.11 mrad), while the quasi-statically
re-steered bogie yaws by 3.4 mrad at -1.3 mm and its T-gamma rises to
134 N against the tier's 11 N.  Held, the quasi-static T-gamma of 417
default-space scenarios lies x0.98 from the tier's in the median
(standard deviation of the log ratio 0.42; re-steered x1.64 and 1.33;
``benchmarks/bench_offset_yaw.py``).  The shift cannot pass flange contact
(:func:`flange_limits_mm`): an offset that would press the flange further
into the rail leaves the wheelset in flange contact, so the probability of
every larger offset is carried by the flange-contact state.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.optimize import root

from highfi.curving.model import residual
from highfi.curving.solver import jacobian
from highfi.geometry import FIELDS

__all__ = ["flange_limits_mm", "rolling_radius_difference_mm", "offset_unknowns",
           "offset_state", "solve_offset_state", "OFFSET_TOLERANCE"]

_GAP = FIELDS.index("gap_mm")
_ANGLE = FIELDS.index("contact_angle_rad")
_PRESENT = FIELDS.index("present")
_RADIUS = FIELDS.index("rolling_radius_m")
#: Largest scaled yaw-moment or torque residual of an offset state [-]
#: (the equilibrium's own tolerance, :data:`highfi.curving.CONVERGED_RESIDUAL`).
OFFSET_TOLERANCE = 1e-4
# The unknowns re-solved at an offset (indices into the state) and their
# largest steps [rad, -], as the equilibrium solver's: the spins alone where
# the yaws are held, the yaw and spin of each wheelset where the bogie re-steers.
_HELD = (np.array([2, 5]), np.array([3e-3, 3e-3]))
_RESTEERED = (np.array([1, 2, 4, 5]), np.array([4e-3, 3e-3, 4e-3, 3e-3]))
_ITERATIONS = 30
#: Sizes of the wheelsets' yaw angles [rad] that start the search for an
#: offset state off the branch through the equilibrium (:func:`_turned_starts`
#: gives them their signs; :func:`solve_offset_state`).
TURNED_YAW_STARTS_RAD = (5e-3, 10e-3, 20e-3)


def _carrying(values, side, column):
    """Field ``column`` of the side's carrying (smallest-gap) point at every table row."""
    gaps = np.where(values[:, side, :, _PRESENT] > 0.0, values[:, side, :, _GAP], np.inf)
    carrying = np.argmin(gaps, axis=1)
    return values[np.arange(values.shape[0]), side, carrying, column]


def rolling_radius_difference_mm(geometry) -> np.ndarray:
    """Rolling radius of the left wheel less the right's [mm] at every table row.

    Each wheel's radius at its carrying (smallest-gap) contact point; the
    left wheel (side 0) meets its rail at positive shifts, so the
    difference rises with the shift.

    Examples
    --------
    >>> from highfi.geometry import contact_geometry
    >>> from highfi.profiles import standard
    >>> table = contact_geometry(standard("S1002"), standard("UIC60"))
    >>> difference = rolling_radius_difference_mm(table)
    >>> zero = int(np.searchsorted(table.shifts_mm, 0.0))
    >>> float(abs(difference[zero])) < 1e-9, bool(difference[-1] > difference[0])
    (True, True)
    """
    values = geometry.values
    return (_carrying(values, 0, _RADIUS) - _carrying(values, 1, _RADIUS)) * 1e3


def flange_limits_mm(geometry, flange_angle_rad: float) -> tuple[float, float]:
    """Largest wheelset shifts [mm] each way before a wheel's flange carries.

    Parameters
    ----------
    geometry : highfi.geometry.ContactGeometry
        The wheelset's contact table (left wheel = side 0 meets its rail at
        positive shifts, the right wheel at negative ones).
    flange_angle_rad : float
        Contact angle above which a contact counts as flange contact
        (:class:`highfi.assumptions.ModelAssumptions`).

    Returns
    -------
    (low_mm, high_mm) : tuple of float
        The last tabulated shifts, negative and positive, before the
        carrying contact passes to the flange; the table's ends where a
        flange never carries within it.

    Examples
    --------
    S1002 on UIC60 inclined 1:40 at 1435 mm gauge: about 6.3 mm of flangeway
    clearance each way.

    >>> from highfi.geometry import contact_geometry
    >>> from highfi.profiles import standard
    >>> table = contact_geometry(standard("S1002"), standard("UIC60"))
    >>> flange_limits_mm(table, 0.6)
    (-6.2, 6.2)
    """
    shifts = geometry.shifts_mm
    zero = int(np.searchsorted(shifts, 0.0))
    # The first row on each side of zero whose carrying contact is on the flange.
    flange_high = np.nonzero(_carrying(geometry.values, 0, _ANGLE)[zero + 1:]
                             >= flange_angle_rad)[0]
    flange_low = np.nonzero(_carrying(geometry.values, 1, _ANGLE)[:zero][::-1]
                            >= flange_angle_rad)[0]
    high = float(shifts[zero + flange_high[0]]) if flange_high.size else float(shifts[-1])
    low = float(shifts[zero - flange_low[0]]) if flange_low.size else float(shifts[0])
    return low, high


def offset_unknowns(resteer: bool) -> tuple[np.ndarray, np.ndarray]:
    """The state's entries an offset state solves for, and their largest steps.

    Parameters
    ----------
    resteer : bool
        False: the spins alone (the yaws held at the equilibrium's); True:
        the yaw and spin of each wheelset (``ModelAssumptions.scatter_resteers``).

    Returns
    -------
    (unknowns, max_steps) : tuple of ndarray
        Indices into ``[y1, psi1, w1, y2, psi2, w2]``, and the largest
        Newton step of each [rad, -].

    Examples
    --------
    >>> [int(k) for k in offset_unknowns(False)[0]], [int(k) for k in offset_unknowns(True)[0]]
    ([2, 5], [1, 2, 4, 5])
    """
    return _RESTEERED if resteer else _HELD


@njit(cache=True)
def _worst(R, unknowns):
    worst = 0.0
    for k in unknowns:
        worst = max(worst, abs(R[k]))
    return worst


@njit(cache=True)
def offset_state(X_eq, X_start, offset_m, low_m, high_m, P, table, work, points, J, unknowns,
                 max_steps):
    """The state at a lateral offset from the equilibrium (see the module notes).

    Newton's method on the balances of ``unknowns`` (:func:`offset_unknowns`:
    the torque balances in the spins, or the yaw-moment and torque balances
    in the yaws and spins), the other entries the equilibrium's, started
    from a neighbouring offset's state and its last Jacobian, with a
    forward-difference Jacobian
    (the equilibrium solver's, :func:`highfi.curving.solver.jacobian`)
    evaluated afresh whenever a step fails to halve the residual, steps
    bounded as the equilibrium solver's and halved while the residual grows.

    Parameters
    ----------
    X_eq : ndarray, shape (6,)
        The equilibrium ``[y1, psi1, w1, y2, psi2, w2]`` [m, rad, -].
    X_start : ndarray, shape (6,)
        The state whose yaw angles and spins start the iterations.
    offset_m : float
        Lateral offset of both wheelsets [m].
    low_m, high_m : float
        Flange-contact limits of the shift [m] (:func:`flange_limits_mm`).
    P, table, work
        As for :func:`highfi.curving.model.residual`.
    points : ndarray, shape (2, 2, 2, len(POINT_FIELDS))
        Receives the contact points of the offset state.
    J : ndarray, shape (m, m)
        The Jacobian to start from, ``d R[unknowns] / d X[unknowns]`` (NaN in
        ``J[0, 0]``: none yet, one is evaluated); left holding the last
        Jacobian used, for the next offset outwards.
    unknowns, max_steps : ndarray, shape (m,)
        :func:`offset_unknowns`.

    Returns
    -------
    (X, worst) : tuple
        The offset state and its largest scaled residual of the balances
        solved (below :data:`OFFSET_TOLERANCE` when found).
    """
    m = unknowns.size
    X = X_eq.copy()
    for c in range(m):
        X[unknowns[c]] = X_start[unknowns[c]]
    for i in range(2):
        y = X_eq[3 * i]
        X[3 * i] = min(max(y + offset_m, min(low_m, y)), max(high_m, y))
    R = np.empty(6)
    R_trial = np.empty(6)
    rhs = np.empty(m)
    full = np.empty((6, 6))
    residual(X, P, table, work, points, R)
    worst = _worst(R, unknowns)
    fresh = not np.isnan(J[0, 0])
    for _ in range(_ITERATIONS):
        if worst < OFFSET_TOLERANCE:
            break
        if not fresh:
            # Only the columns of the unknowns' kind and after (1: yaws, 2: spins).
            jacobian(X, P, table, work, points, R, full, unknowns[0] % 3)
            for r in range(m):
                for c in range(m):
                    J[r, c] = full[unknowns[r], unknowns[c]]
            fresh = True
        for r in range(m):
            rhs[r] = -R[unknowns[r]]
        step = np.linalg.solve(J + 1e-12 * np.eye(m), rhs)
        scale = 1.0
        for c in range(m):
            scale = min(scale, max_steps[c] / max(abs(step[c]), 1e-300))
        X_start = X.copy()
        for _ in range(12):
            for c in range(m):
                X[unknowns[c]] = X_start[unknowns[c]] + scale * step[c]
            residual(X, P, table, work, points, R_trial)
            if _worst(R_trial, unknowns) < worst:
                break
            scale *= 0.5
        # Keep the Jacobian while it at least halves the residual.
        fresh = _worst(R_trial, unknowns) < 0.5 * worst
        R[:] = R_trial
        worst = _worst(R, unknowns)
    residual(X, P, table, work, points, R)
    return X, _worst(R, unknowns)


def _turned_starts(X_eq, offset_m):
    """The starts off the branch through the equilibrium (:func:`solve_offset_state`).

    The equilibrium's state with the yaw of each wheelset set to each of
    :data:`TURNED_YAW_STARTS_RAD`: both against the offset's sign first,
    then both with it, then one each way.
    """
    against = -np.sign(offset_m)
    for leading, trailing in ((against, against), (-against, -against), (against, -against),
                              (-against, against)):
        for yaw in TURNED_YAW_STARTS_RAD:
            start = X_eq.copy()
            start[1], start[4] = leading * yaw, trailing * yaw
            yield start


def solve_offset_state(X_eq, X_start, offset_m, low_m, high_m, P, table, work, points, J,
                       resteer=False):
    """:func:`offset_state`, and where its Newton iterations stall, other starts and methods.

    The branch of offset states through the equilibrium is followed first:
    Newton's method from the neighbouring offset's state, then, where it
    stalls, MINPACK's hybrid method and Levenberg-Marquardt
    (``scipy.optimize.root``, ``hybr`` and ``lm``), each started from the
    equilibrium's, the neighbouring offset's and Newton's last state.
    Newton's method with a reused Jacobian stalls on some offset states in
    flange contact (the yaw moment of the flange's creep forces changes
    steeply with yaw).

    Where the bogie re-steers (``resteer``) that branch can end (a fold:
    the yaw-moment and torque balances at the offset shift have no root
    near it, and the residual's minimum there is where their Jacobian is
    singular); the wheelsets then mostly turn past radial, away from the
    rail the offset moves them towards, as a wheelset does where its
    rolling-radius difference exceeds what rolling round the curve needs.
    Newton's method is then started from the equilibrium's spins and the
    yaws of :func:`_turned_starts`.  On 300 default-space scenarios (seed
    7, re-steered offsets), 25 had offset states stuck at a residual of
    1e-3 to 0.15 (95 states); least squares from 20 random starts found a
    root for every one of them, nearly all with both wheelsets turned
    against the offset (a few with one wheelset each way), and Newton's
    method from the first turned start (5 mrad) found 89 of them, from the
    second 4 more.  With the yaws held the spins alone are solved, and no
    such search is needed.

    The state with the smallest residual is kept.  The arguments and the
    result are :func:`offset_state`'s; ``resteer`` picks its unknowns
    (:func:`offset_unknowns`), ``J`` is their Jacobian.
    """
    unknowns, max_steps = offset_unknowns(resteer)
    X, worst = offset_state(X_eq, X_start, offset_m, low_m, high_m, P, table, work, points, J,
                            unknowns, max_steps)
    if worst < OFFSET_TOLERANCE:
        return X, worst
    R = np.empty(6)

    def balances(values):
        trial = X.copy()
        trial[unknowns] = values
        residual(trial, P, table, work, points, R)
        return R[unknowns].copy()

    best, best_worst = X[unknowns].copy(), worst
    for start in (X_eq[unknowns], X_start[unknowns], X[unknowns]):
        for method in ("hybr", "lm"):
            found = root(balances, start, method=method).x
            found_worst = float(np.max(np.abs(balances(found))))
            if found_worst < best_worst:
                best, best_worst = found, found_worst
        if best_worst < OFFSET_TOLERANCE:
            break
    X = X.copy()
    X[unknowns] = best
    if resteer and best_worst >= OFFSET_TOLERANCE:
        for start in _turned_starts(X_eq, offset_m):
            turned, turned_worst = offset_state(X_eq, start, offset_m, low_m, high_m, P, table,
                                                work, points, np.full((4, 4), np.nan), unknowns,
                                                max_steps)
            if turned_worst < best_worst:
                X, best_worst = turned, turned_worst
            if best_worst < OFFSET_TOLERANCE:
                break
    residual(X, P, table, work, points, R)  # the points of the state returned
    return X, _worst(R, unknowns)
