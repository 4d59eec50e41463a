"""Fit calibratable parameters to measurements: bounded least squares in log space.

The unknowns are the :data:`planner.retrain.calibration.FITTABLE` values
chosen, each in its search box (factors of 1/10 to 10 on the starting value
for scale-like parameters, absolute bounds otherwise), inside the ranges
:class:`highfi.damage.DamageParameters` allows.  The surrogate is asked once
(:func:`planner.retrain.calibration.base_arrays`); every evaluation only
rescales its answers, so a fit takes well under a second.

Because a crack either grows or is worn off (``max(0, G - W)``) and
initiates only where the damage index is positive, the cost has flat parts;
a coarse grid over the search box picks the starts of
:func:`scipy.optimize.least_squares` (trust-region reflective): its
:data:`_LEAST_SQUARES_STARTS` best points, the best result kept.

The searches get the cost's Jacobian by central differences with steps of a
fixed share of each parameter's box (:data:`_JACOBIAN_STEP`).
``least_squares``' own finite differences take steps relative to the
value: a factor of 1 is searched at ``log 1 = 0``, where the grid's middle
point lies at about 4e-16, so that its step was about 4e-22 and the
parameter's derivative came out zero.  A search started there never moved
that parameter; on the refit test of ``tests/test_retrain.py`` the wear
scale stayed at 1 through the refitted surrogate while a scale of 1.2
gave a cost 20 % lower.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from planner.retrain.calibration import FITTABLE, Calibration, Observations, curve_rates, residuals

__all__ = ["FitResult", "fit_calibration", "rms_error"]

#: Grid points, best first, that each start a least-squares search.
_LEAST_SQUARES_STARTS = 5
#: Finite-difference step of the Jacobian, as a share of each parameter's box
#: (in the fitted coordinate: the logarithm for scale-like parameters).
_JACOBIAN_STEP = 1e-6


@dataclass
class FitResult:
    """Outcome of :func:`fit_calibration`.

    Attributes
    ----------
    calibration : Calibration
    start, values : dict
        Fitted names -> starting and fitted values.
    train_error : float
        RMS log residual on the fitting data.
    success : bool
    message : str
    evaluations : int
    """

    calibration: Calibration
    start: dict
    values: dict
    train_error: float
    success: bool
    message: str
    evaluations: int


def rms_error(base: dict, obs: Observations, calibration: Calibration) -> float:
    """Root-mean-square log residual of ``obs`` under ``calibration`` (NaN for no data)."""
    r = residuals(curve_rates(base, calibration), obs)
    return float(np.sqrt(np.mean(r ** 2))) if r.size else math.nan


def _box(name: str, start: float) -> tuple[str, float, float]:
    transform, lo, hi = FITTABLE[name]
    if transform == "log":
        return transform, math.log(start * lo), math.log(start * hi)
    return transform, lo, hi


def fit_calibration(base: dict, obs: Observations, start: Calibration, names,
                    grid_points: int | None = None) -> FitResult:
    """Fit ``names`` of the calibration to the observations.

    Parameters
    ----------
    base : dict
        :func:`planner.retrain.calibration.base_arrays` of ``obs``.
    obs : Observations
        The fitting (training) measurements.
    start : Calibration
        Starting values; names not fitted keep theirs.
    names : sequence of str
        :data:`FITTABLE` names to fit.
    grid_points : int, optional
        Points per parameter of the starting grid; default 9 for up to three
        parameters, 5 for more.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        No measurements, or an unknown name.
    """
    names = tuple(names)
    unknown = [n for n in names if n not in FITTABLE]
    if unknown:
        raise ValueError(f"cannot calibrate {', '.join(unknown)}; calibratable: "
                         f"{', '.join(FITTABLE)}")
    if obs.size == 0:
        raise ValueError("no usable measurements to fit (need wear series or crack depths "
                         "since the last grinding)")
    start_values = start.values(names)
    boxes = [_box(n, start_values[n]) for n in names]
    lower = np.array([b[1] for b in boxes])
    upper = np.array([b[2] for b in boxes])
    # The WLRM threshold must stay below the peak's T-gamma.
    if "wlrm_threshold_N" in names:
        i = names.index("wlrm_threshold_N")
        upper[i] = min(upper[i], 0.99 * start.parameters.wlrm_peak_N)

    def calibration_of(x):
        values = {n: (math.exp(v) if b[0] == "log" else v) for n, v, b in zip(names, x, boxes)}
        return start.with_values(values)

    def cost(x):
        return residuals(curve_rates(base, calibration_of(x)), obs)

    span = upper - lower
    steps = _JACOBIAN_STEP * span

    def jacobian(x):
        # Central differences, one-sided at the box's faces (the cost is not
        # defined outside it for every parameter).
        columns = []
        for j, step in enumerate(steps):
            up, down = x.copy(), x.copy()
            up[j], down[j] = min(x[j] + step, upper[j]), max(x[j] - step, lower[j])
            columns.append((cost(up) - cost(down)) / (up[j] - down[j]))
        return np.column_stack(columns)

    points = grid_points or (9 if len(names) <= 3 else 5)
    axes = [np.linspace(lo, hi, points) for lo, hi in zip(lower, upper)]
    x0 = np.array([math.log(start_values[n]) if b[0] == "log" else start_values[n]
                   for n, b in zip(names, boxes)])
    starts = [np.clip(x0, lower, upper)] + [np.array(x) for x in itertools.product(*axes)]
    start_costs = np.array([np.sum(cost(x) ** 2) for x in starts])
    evaluations = len(starts)
    best, best_cost, solution = None, math.inf, None
    # Least squares from the best grid points: the crack depth's flat parts can hold
    # a single search in a local minimum where the grid's best point lies on the
    # wrong side.
    for k in np.argsort(start_costs, kind="stable")[:_LEAST_SQUARES_STARTS]:
        inside = np.clip(starts[k], lower + 1e-9 * span, upper - 1e-9 * span)
        found = least_squares(cost, inside, jac=jacobian, bounds=(lower, upper), method="trf",
                              x_scale=np.maximum(span / 10.0, 1e-12), xtol=1e-12, ftol=1e-12,
                              gtol=1e-12, max_nfev=2000)
        evaluations += int(found.nfev) + 2 * len(names) * int(found.njev)
        for x, value in ((found.x, float(np.sum(found.fun ** 2))), (starts[k], start_costs[k])):
            if value < best_cost:
                best, best_cost, solution = x, value, found
    calibration = calibration_of(best)
    return FitResult(calibration=calibration, start=start_values,
                     values=calibration.values(names),
                     train_error=rms_error(base, obs, calibration), success=bool(solution.success),
                     message=str(solution.message), evaluations=evaluations)
