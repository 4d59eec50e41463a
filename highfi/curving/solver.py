"""The equilibrium solver of the quasi-static curving model (:mod:`highfi.curving.model`).

The six scaled residuals of :func:`highfi.curving.model.residual` (compiled)
are driven to zero by MINPACK's hybrid Powell method [1]_ [2]_
(``scipy.optimize.root(method="hybr")``, :func:`hybrid_powell`) with the
compiled forward-difference Jacobian (:func:`jacobian`), the unknowns scaled
by the largest physical steps.  Around it, in plain Python
(:func:`equilibrium`): when a cold start fails, restarts from a set of
wheelset positions, then continuation from straight track and, for stiff
suspensions, in the primary stiffness.  The result says whether it converged
(largest scaled residual below :data:`CONVERGED_RESIDUAL`) and the remaining
residual; nothing is returned as if it had converged when it did not.

Where the hybrid method misses an equilibrium through every start and path,
:func:`solve_curving` tries again with Levenberg-Marquardt [3]_ [4]_
(:func:`levenberg_marquardt`, compiled, steps bounded in physical units;
:data:`LOCAL_SOLVERS`).  ``benchmarks/bench_simulate.py`` measures the two
inside the same restarts and continuation: on 1000 samples of the default
space the hybrid method alone converged on 99.80 %, Levenberg-Marquardt
alone on 99.80 % and the two in turn on 99.90 %; with the three-evaluation
Jacobian (:func:`jacobian`) the hybrid method takes 1.27 times
Levenberg-Marquardt's median time and 0.77 of its mean, and ends at far
smaller residuals (median 2e-11 against 3e-9).

Where both miss, :func:`solve_curving` starts a trust-region least-squares
solver from the closest state with both wheelsets' yaw moved
(:func:`_turned_least_squares`): on 500 samples of the default space
(seed 7) it found the equilibrium of all three wheel states that the
restarts and paths had left at a residual of 7e-3 to 0.23.  With the
run-in table rebuilt on the offset states of :mod:`highfi.curving.offsets`
three commuter equilibria of those samples (R 195-235 m) stay unfound,
by it and by least squares from 30 random starts near the closest state.

Before the least squares, a wheel state of a fleet (:mod:`highfi.wheel_population`)
whose own starts and paths all fail starts each local solver from the
equilibria that the scenario's other wheel states converged on
(``neighbour_states``): a flange worn a millimetre thinner moves the
equilibrium by a millimetre or two, which the generic starts need not
reach.  On the run-in that ends at 5 MGT or 0.3 mm, 22 scenarios of
``reference_lhs_2000`` (seed 2) and 9 of ``reference_lhs_1000`` did not
converge without it, 16 and 6 with it (and the run-in table built with
it); the rest are lost equilibria of the commuter's measured wheel
``Car7358_0001r`` and of thin flanges in sharp curves, whose neighbours do
not lead to them.

References
----------
.. [1] M. J. D. Powell, "A hybrid method for nonlinear equations", in
   P. Rabinowitz (ed.), *Numerical Methods for Nonlinear Algebraic
   Equations*, Gordon and Breach, 1970, 87-114.
.. [2] J. J. Moré, B. S. Garbow, K. E. Hillstrom, *User Guide for
   MINPACK-1*, Argonne National Laboratory report ANL-80-74, 1980,
   doi:10.2172/6997568.
.. [3] K. Levenberg, "A method for the solution of certain non-linear
   problems in least squares", *Quarterly of Applied Mathematics* 2(2),
   164-168, 1944, doi:10.1090/qam/10666.
.. [4] D. W. Marquardt, "An algorithm for least-squares estimation of
   nonlinear parameters", *Journal of the Society for Industrial and Applied
   Mathematics* 11(2), 431-441, 1963, doi:10.1137/0111030.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.optimize import least_squares, root

from highfi.constants import TRACK_BASE_M
from highfi.curving.model import (POINT_FIELDS, CurvingParameters, contact_work, geometry_table,
                                  own_forces, residual, residual_scale, suspension_forces)

__all__ = ["CONVERGED_RESIDUAL", "LOCAL_SOLVERS", "solve_curving", "equilibrium",
           "hybrid_powell", "levenberg_marquardt", "jacobian", "initial_state"]

_TOLERANCE = 1e-7  # on the scaled residuals: where the iterations aim
#: Largest scaled residual (:func:`highfi.curving.model.residual`) of a
#: solution counted as converged [-].
CONVERGED_RESIDUAL = 1e-4
_MAX_ITERATIONS = 60
# Forward-difference steps and largest steps of y [m], psi [rad], w [-] per wheelset.
_FD_STEP = (1e-7, 1e-7, 1e-8, 1e-7, 1e-7, 1e-8)
_MAX_STEP = (1.5e-3, 4e-3, 3e-3, 1.5e-3, 4e-3, 3e-3)
# The hybrid method's scaling of the unknowns (per largest step) and its first
# trust-region radius in the scaled unknowns.
_HYBRID_SCALE = 1.0 / np.array(_MAX_STEP)
_HYBRID_FIRST_STEP = 0.3
_HYBRID_EVALUATIONS = 3  # residual evaluations allowed per iteration of the budget
#: Equivalent conicity [-] and largest lateral shift [m] of the first start.
_START_CONICITY = 0.15
_START_OFFSET_M = 6e-3
_EASY_STIFFNESS = 10e6  # N/m: start of the stiffness continuation
_CONTINUATION_STEPS = 8
# Restart positions [m] of the leading and the trailing wheelset, and the
# iterations each restart may take.
_START_SHIFTS = ((0.0, 3e-3, 6e-3), (-4e-3, 0.0, 4e-3))
_RESTART_ITERATIONS = 40
# Blended linearly and geometrically along a continuation path.
_LINEAR = ("curvature_per_m", "lateral_acc_m_per_s2", "torque_leading_Nm", "torque_trailing_Nm")
_GEOMETRIC = ("kx_N_per_m", "ky_N_per_m")
# Changes of both wheelsets' yaw [rad] that start the last search
# (:func:`_turned_least_squares`), tried in turn.
_TURNED_YAW_STEPS = (5e-3, -5e-3, 10e-3, -10e-3)


@njit(cache=True)
def jacobian(X, P, table, work, points, R, J, first_kind=0):
    """Forward-difference Jacobian of the residual at ``X`` into ``J``.

    A wheelset's own forces (:func:`highfi.curving.model.own_forces`)
    depend on its own state alone, so one evaluation with the same unknown
    of both wheelsets stepped gives two columns of them (three evaluations
    for six columns instead of six); the primary suspension's part
    (:func:`highfi.curving.model.suspension_forces`, affine and without
    contacts) is differenced column by column.

    Parameters
    ----------
    X : ndarray, shape (6,)
        State (unchanged on return).
    P, table, work, points
        As for :func:`highfi.curving.model.residual` (``points`` is overwritten).
    R : ndarray, shape (6,)
        The residuals at ``X``.
    J : ndarray, shape (6, 6)
        Receives ``dR_k / dX_j`` with the steps of ``_FD_STEP``.
    first_kind : int
        0 differences every unknown; 1 the yaws and spins alone (the
        shifts' columns are left zero), as :mod:`highfi.curving.offsets`
        needs.
    """
    n = X.size
    fd = np.array(_FD_STEP)
    X_trial = np.empty(n)
    base = np.empty(n)
    moved = np.empty(n)
    suspension_forces(X, P, base)
    own = np.empty(n)
    for k in range(n):
        own[k] = R[k] - base[k] / residual_scale(P, k)
    J[:, :] = 0.0
    for c in range(first_kind, 3):
        X_trial[:] = X
        X_trial[c] += fd[c]
        X_trial[c + 3] += fd[c + 3]
        for i in range(2):
            own_forces(i, X_trial, P, table, work, points, moved)
        for k in range(n):
            column = c if k < 3 else c + 3
            J[k, column] = (moved[k] / residual_scale(P, k) - own[k]) / fd[column]
    for j in range(n):
        if j % 3 < first_kind:
            continue
        X_trial[:] = X
        X_trial[j] += fd[j]
        suspension_forces(X_trial, P, moved)
        for k in range(n):
            J[k, j] += (moved[k] - base[k]) / residual_scale(P, k) / fd[j]


@njit(cache=True)
def _norm(R):
    return math.sqrt(np.sum(R * R))


@njit(cache=True)
def levenberg_marquardt(X, P, table, work, points, max_iterations):
    """Minimise the scaled residuals from ``X`` by Levenberg-Marquardt [1]_ [2]_.

    The damping is scaled by the diagonal of ``J^T J`` (Marquardt's
    variant), raised tenfold on a rejected step and cut by 0.3 on an accepted
    one; each step is shortened, direction kept, to at most ``_MAX_STEP`` in
    every unknown.  Stops when every scaled residual is below 1e-7, when no
    damping gives a decrease, or after ``max_iterations``.

    Parameters
    ----------
    X : ndarray, shape (6,)
        Start, updated in place to the last accepted iterate.
    P, table, work, points
        As for :func:`highfi.curving.model.residual`; ``points`` ends with
        the contact points of the final ``X``.
    max_iterations : int
        Largest number of Jacobian evaluations.

    Returns
    -------
    (iterations, worst) : tuple
        Iterations taken and the largest scaled residual at the final ``X``.

    References
    ----------
    .. [1] K. Levenberg, *Quarterly of Applied Mathematics* 2(2), 164-168,
       1944, doi:10.1090/qam/10666.
    .. [2] D. W. Marquardt, *SIAM Journal on Applied Mathematics* 11(2),
       431-441, 1963, doi:10.1137/0111030.
    """
    n = X.size
    R = np.empty(n)
    R_trial = np.empty(n)
    J = np.empty((n, n))
    X_trial = np.empty(n)
    max_step = np.array(_MAX_STEP)
    residual(X, P, table, work, points, R)
    damping = 1e-3
    iterations = 0
    for iterations in range(1, max_iterations + 1):  # noqa: B007 (the count is returned)
        if np.max(np.abs(R)) < _TOLERANCE:
            break
        jacobian(X, P, table, work, points, R, J)
        JtJ = J.T @ J
        JtR = J.T @ R
        accepted = False
        for _ in range(12):
            M = JtJ.copy()
            for k in range(n):
                M[k, k] += damping * max(JtJ[k, k], 1e-12)
            step = np.linalg.solve(M, -JtR)
            # Bound the step (trust region in physical units).
            scale = 1.0
            for k in range(n):
                if abs(step[k]) * scale > max_step[k]:
                    scale = max_step[k] / abs(step[k])
            for k in range(n):
                X_trial[k] = X[k] + scale * step[k]
            residual(X_trial, P, table, work, points, R_trial)
            if _norm(R_trial) < _norm(R):
                X[:] = X_trial
                R[:] = R_trial
                damping = max(damping * 0.3, 1e-9)
                accepted = True
                break
            damping *= 10.0
        if not accepted:
            break
    # Leave the points of the final state in ``points``.
    residual(X, P, table, work, points, R)
    return iterations, np.max(np.abs(R))


def hybrid_powell(X, P, table, work, points, max_iterations):
    """Solve the residual's equations from ``X`` by MINPACK's hybrid Powell method [1]_ [2]_.

    ``scipy.optimize.root(method="hybr")`` (MINPACK's ``hybrj``) on the
    compiled residual, with the compiled Jacobian (:func:`jacobian`) where
    the method asks for one and Broyden's rank-one updates in between; the
    unknowns are scaled by the largest steps of :func:`levenberg_marquardt`
    and the first trust region is 0.3 of such a step.  Stops at MINPACK's
    relative step tolerance (1.49e-8), when progress stalls, or after
    ``3 * max_iterations`` residual evaluations (a Levenberg-Marquardt
    iteration takes at least seven).

    Parameters
    ----------
    X : ndarray, shape (6,)
        Start, updated in place to the method's final iterate.
    P, table, work, points
        As for :func:`highfi.curving.model.residual`; ``points`` ends with
        the contact points of the final ``X``.
    max_iterations : int
        A third of the largest number of residual evaluations (the Jacobians
        not counted).

    Returns
    -------
    (evaluations, worst) : tuple
        Residual and Jacobian evaluations taken and the largest scaled
        residual at the final ``X``.

    References
    ----------
    .. [1] M. J. D. Powell, "A hybrid method for nonlinear equations", in
       P. Rabinowitz (ed.), *Numerical Methods for Nonlinear Algebraic
       Equations*, Gordon and Breach, 1970, 87-114.
    .. [2] J. J. Moré, B. S. Garbow, K. E. Hillstrom, *User Guide for
       MINPACK-1*, ANL-80-74, 1980, doi:10.2172/6997568.
    """
    R = np.empty(X.size)
    J = np.empty((X.size, X.size))
    last = np.full(X.size, np.nan)  # the state ``R`` belongs to

    def fun(x):
        residual(x, P, table, work, points, R)
        last[:] = x
        return R.copy()

    def jac(x):
        if not np.array_equal(x, last):
            fun(x)
        jacobian(x, P, table, work, points, R, J)
        return J.copy()

    solution = root(fun, X.copy(), jac=jac, method="hybr",
                    options={"maxfev": _HYBRID_EVALUATIONS * max_iterations, "diag": _HYBRID_SCALE,
                             "factor": _HYBRID_FIRST_STEP})
    X[:] = solution.x
    # Leave the points of the final state in ``points``.
    residual(X, P, table, work, points, R)
    return solution.nfev + solution.njev, float(np.max(np.abs(R)))


def initial_state(P: CurvingParameters) -> np.ndarray:
    """A starting state: the pure-rolling offset (capped) and a rigid bogie's yaw.

    The pure-rolling offset ``r0 (s / 2) / (lambda R)`` of a wheelset of
    conicity ``lambda`` (``_START_CONICITY``) on the track base ``s``, at
    most ``_START_OFFSET_M``.
    """
    curv = P.curvature_per_m
    offset = min(P.r0_m * (0.5 * TRACK_BASE_M) * abs(curv) / _START_CONICITY,
                 _START_OFFSET_M) * np.sign(curv)
    a = P.half_wheelbase_m
    return np.array([offset, a * curv, 0.0, offset, -a * curv, 0.0])


def _continuation(X, start, target, table, work, points, local):
    """Solve along a path of parameters from ``start`` to ``target``.

    Curvature, lateral acceleration and torques are blended linearly, the
    primary stiffnesses geometrically; each step starts from the previous
    solution (``X``, updated in place).  Returns (iterations, max|R|) of the
    path, the residual that of ``target``.
    """
    total = 0
    worst = math.inf
    for k in range(_CONTINUATION_STEPS + 1):
        lam = k / _CONTINUATION_STEPS
        blend = {name: (1.0 - lam) * getattr(start, name) + lam * getattr(target, name)
                 for name in _LINEAR}
        blend.update({name: getattr(start, name) ** (1.0 - lam) * getattr(target, name) ** lam
                      for name in _GEOMETRIC})
        iterations, worst = local(X, target._replace(**blend), table, work, points,
                                  _MAX_ITERATIONS)
        total += iterations
    return total, worst


def equilibrium(X0, P, table, work, points, local=levenberg_marquardt, neighbour_states=()):
    """Starts from several positions, then continuation paths if all fail.

    1. ``X0``, then each of ``neighbour_states``, then the leading wheelset
       on its tread, at mid flangeway and in flange contact, each with the
       trailing wheelset towards the low rail, centred or towards the high
       rail (``_START_SHIFTS``), yawed as a rigid bogie spanning those
       positions;
    2. from straight track (no curvature, unbalanced acceleration or torque)
       to the curve;
    3. from the curve with the primary stiffness capped at 10 MN/m to the
       actual stiffness, itself reached by path 2.

    Parameters
    ----------
    X0 : ndarray, shape (6,)
        First start (:func:`initial_state`).
    P, table, work, points
        As for :func:`highfi.curving.model.residual`; ``points`` ends with
        the contact points of the returned state.
    local : callable
        The local solver ``local(X, P, table, work, points, max_iterations)
        -> (iterations, worst)``, updating ``X`` in place:
        :func:`hybrid_powell` or :func:`levenberg_marquardt`.
    neighbour_states : sequence of ndarray, optional
        Equilibria of similar bogies (see :func:`solve_curving`).

    Returns
    -------
    (X, iterations, worst) : tuple
        The state, the iterations of every try together and the largest
        scaled residual (converged below :data:`CONVERGED_RESIDUAL`).
    """
    X = X0.copy()
    total, worst = local(X, P, table, work, points, _MAX_ITERATIONS)
    if worst < CONVERGED_RESIDUAL:
        return X, total, worst
    for start in neighbour_states:
        X[:] = start
        iterations, worst = local(X, P, table, work, points, _MAX_ITERATIONS)
        total += iterations
        if worst < CONVERGED_RESIDUAL:
            return X, total, worst
    a = P.half_wheelbase_m
    for y1 in _START_SHIFTS[0]:
        for y2 in _START_SHIFTS[1]:
            # Yaw as a rigid bogie spanning the two positions would take it.
            frame_yaw = (y1 - y2) / (2.0 * a)
            X[:] = X0
            wheelsets = X.reshape(2, 3)  # a row of STATE_FIELDS per wheelset
            wheelsets[:, 0] = y1, y2
            wheelsets[:, 1] = a * P.curvature_per_m + frame_yaw, -a * P.curvature_per_m + frame_yaw
            iterations, worst = local(X, P, table, work, points, _RESTART_ITERATIONS)
            total += iterations
            if worst < CONVERGED_RESIDUAL:
                return X, total, worst
    straight = P._replace(**dict.fromkeys(_LINEAR, 0.0))
    X[:] = 0.0
    iterations, worst = _continuation(X, straight, P, table, work, points, local)
    total += iterations
    if worst < CONVERGED_RESIDUAL or max(P.kx_N_per_m, P.ky_N_per_m) <= _EASY_STIFFNESS:
        return X, total, worst
    easy = {name: min(getattr(P, name), _EASY_STIFFNESS) for name in _GEOMETRIC}
    X[:] = 0.0
    iterations, worst = _continuation(X, straight._replace(**easy), P._replace(**easy), table,
                                      work, points, local)
    total += iterations
    iterations, worst = _continuation(X, P._replace(**easy), P, table, work, points, local)
    return X, total + iterations, worst


#: The local solvers :func:`solve_curving` tries in turn by default, each with
#: every start and path of :func:`equilibrium`: Levenberg-Marquardt, then the
#: hybrid method where it fails.  The other order, ``(hybrid_powell,
#: levenberg_marquardt)``, is faster on average (not in the median) and
#: converges as often (``benchmarks/bench_simulate.py``), but where a curve
#: has two equilibria (flange or gauge-corner contact that a small shift
#: loads or unloads) it lands on the other one in about 2 % of the default
#: design space.  The hybrid method after Levenberg-Marquardt only changes
#: the equilibria Levenberg-Marquardt did not find: with the wheel
#: population's measured wheels (the commuter's ``Car7358_0001r`` tread is
#: nearly cylindrical) it finds two of the three that LM missed on 20
#: scenarios of the default design space.
LOCAL_SOLVERS = (levenberg_marquardt, hybrid_powell)


def solve_curving(P: CurvingParameters, geometry, nx: int = 20, ny: int = 20,
                  local_solvers=None, neighbour_states=()):
    """Solve the quasi-static curving equilibrium of one bogie.

    :func:`equilibrium` with each of :data:`LOCAL_SOLVERS` in turn until one
    converges; where none does, each local solver from each of
    ``neighbour_states``, then :func:`_turned_least_squares`; when nothing
    converges, the state with the smallest residual.

    Parameters
    ----------
    P : CurvingParameters
        Model parameters (:func:`highfi.curving.model.curving_parameters`).
    geometry : highfi.geometry.ContactGeometry
        Contact table of the wheelset on the track.
    nx, ny : int
        FASTSIM grid used inside the equilibrium iterations.
    local_solvers : sequence of callables, optional
        The local solvers to try in turn (:data:`LOCAL_SOLVERS` when None).
    neighbour_states : sequence of ndarray, optional
        Converged equilibria of similar bogies (the scenario's other wheel
        states, :mod:`highfi.wheel_population`), started from where the
        first start fails, before the generic restarts and paths: a wheel
        worn a little further sits near its neighbour's equilibrium, which
        the generic starts may not reach, or may reach only after several
        tries, or on another branch where the curve has two equilibria.

    Returns
    -------
    (state, points, iterations, residual) : tuple
        ``state`` = [y1, psi1, w1, y2, psi2, w2] (m, rad, -); ``points`` shape
        (2 wheelsets, 2 sides, 2 points, len(POINT_FIELDS)) at that state; the
        iterations (local solvers' evaluations) of every try together and the
        largest scaled residual (converged below :data:`CONVERGED_RESIDUAL`).
    """
    table = geometry_table(geometry)
    work = contact_work(nx, ny)
    points = np.zeros((2, 2, 2, len(POINT_FIELDS)))
    total = 0
    best = None
    local_solvers = LOCAL_SOLVERS if local_solvers is None else tuple(local_solvers)
    for local in local_solvers:
        X, iterations, worst = equilibrium(initial_state(P), P, table, work, points, local,
                                           neighbour_states)
        total += iterations
        if best is None or worst < best[1]:
            best = X, worst, local
        if worst < CONVERGED_RESIDUAL:
            break
    X, worst, local = best
    if worst >= CONVERGED_RESIDUAL:
        X, worst, evaluations = _turned_least_squares(X, worst, P, table, work, points)
        total += evaluations
        # The points of the state returned, not of the last try.
        residual(X, P, table, work, points, np.empty(X.size))
    return X, points, int(total), float(worst)


def _turned_least_squares(X, worst, P, table, work, points):
    """The last search for an equilibrium the local solvers missed.

    A trust-region reflective least-squares solver
    (``scipy.optimize.least_squares``, the unknowns scaled by their largest
    steps) on the six scaled balances, started from ``X`` (the closest
    state found) with both wheelsets' yaw changed by each of
    ``_TURNED_YAW_STEPS`` in turn: from ``X`` itself it stalls where the
    local solvers did, and the equilibrium can lie a milliradian to ten of
    yaw away at nearly the same shifts.  Returns ``(state, worst,
    evaluations)``: the first state found below :data:`CONVERGED_RESIDUAL`,
    else the one with the smallest residual, and the residual evaluations
    taken.
    """
    R = np.empty(X.size)

    def balances(state):
        residual(state, P, table, work, points, R)
        return R.copy()

    best, best_worst, evaluations = X, worst, 0
    for yaw in _TURNED_YAW_STEPS:
        start = X.copy()
        start[[1, 4]] += yaw
        found = least_squares(balances, start, x_scale=np.array(_MAX_STEP), xtol=1e-15,
                              ftol=1e-15, gtol=1e-15, max_nfev=200)
        evaluations += found.nfev
        found_worst = float(np.max(np.abs(found.fun)))
        if found_worst < best_worst:
            best, best_worst = found.x, found_worst
        if best_worst < CONVERGED_RESIDUAL:
            break
    return best, best_worst, evaluations
