"""Latin hypercube samples of a parameter space.

One Latin hypercube dimension per sampled parameter (:attr:`Space.dimensions`),
drawn by ``scipy.stats.qmc.LatinHypercube`` with its centred-discrepancy
optimisation (``optimization="random-cd"``: coordinate swaps that keep one
point per bin) from a seeded generator, so a (spec, n, seed) triple always
gives the same scenarios.

- A range maps its coordinate ``u`` linearly or logarithmically onto
  ``[low, high]``: one sample in each of the ``n`` bins of its scale.
- A categorical parameter with ``m`` values gives bin ``j`` the value
  ``floor(j m / n)``: every value gets ``floor(n / m)`` or ``ceil(n / m)``
  samples (exactly ``n / m`` when ``m`` divides ``n``).
- Under the cant-deficiency constraint the deficiency is the dimension in
  place of the speed; rows whose deficiency would put the speed outside its
  range are repaired by :func:`highfi.doe.stratify.stratified_assignment`,
  and the speed is derived.  Every other dimension, radius and cant
  included, keeps its one sample per bin unchanged, and so does the
  deficiency whenever the drawn curves allow it (the report says).
"""

from __future__ import annotations

import operator

import numpy as np
import pandas as pd
import scipy

from highfi.doe.constraints import DEFICIENCY_COLUMN
from highfi.doe.columns import ID_COLUMN
from highfi.doe.space import Choice, Fixed, Range, Space
from highfi.doe.stratify import stratified_assignment

#: The sampler and its options, as recorded in a dataset's provenance.
SAMPLER = {"name": "scipy.stats.qmc.LatinHypercube", "optimization": "random-cd",
           "scramble": True, "strength": 1}


def sample(space: Space, n: int, seed: int) -> pd.DataFrame:
    """``n`` scenarios of ``space``: a Latin hypercube, seeded.

    Parameters
    ----------
    space : Space
        From :func:`highfi.doe.load_space`.
    n : int
        Number of scenarios, >= 1.
    seed : int
        Seed of the sampler, >= 0.

    Returns
    -------
    pandas.DataFrame
        ``scenario_id`` (0 .. n-1), one column per parameter in the
        simulator's column order (units in the names; fixed parameters
        repeated), then the derived ``cant_deficiency_mm`` [mm] if the spec
        has the constraint.
    """
    return sample_with_report(space, n, seed)[0]


def sample_with_report(space: Space, n: int, seed: int,
                       optimize: bool = True) -> tuple[pd.DataFrame, dict]:
    """:func:`sample` and what the constraint repair did (see :mod:`highfi.doe.stratify`).

    The report is ``{}`` without a constraint, else ``{"method": ..., "rows": n,
    "kept": ..., "moved": ..., "unstratified": ...}``.  ``optimize=False``
    skips the centred-discrepancy optimisation (still one sample per bin of
    every dimension): the candidate pools of adaptive sampling, where
    thousands of rows would take SciPy's optimisation minutes.
    """
    n = check_count(n, "n", 1)
    seed = check_count(seed, "seed", 0)
    dimensions = space.dimensions
    u = unit_sample(len(dimensions), n, seed, optimize)
    coordinates = {dim.name: u[:, k] for k, dim in enumerate(dimensions)}
    columns = {ID_COLUMN: np.arange(n, dtype=np.int64)}
    for name, parameter in space.parameters.items():
        if isinstance(parameter, Fixed):
            columns[name] = np.full(n, parameter.value,
                                    dtype=object if parameter.unit is None else float)
        elif isinstance(parameter, Choice):
            columns[name] = choice_values(parameter, coordinates[name])
        elif space.constraint is None or name != space.constraint.speed:
            columns[name] = parameter.from_unit(coordinates[name])
    report = {}
    if space.constraint is not None:
        report = _apply_cant_deficiency(space, coordinates[DEFICIENCY_COLUMN], columns)
    frame = pd.DataFrame(columns)
    order = [ID_COLUMN, *space.parameters, *space.derived]
    return frame[order], report


def unit_sample(d: int, n: int, seed: int, optimize: bool = True) -> np.ndarray:
    """The raw design: ``n`` points of a ``d``-dimensional (optimised) LHS in [0, 1)^d."""
    from scipy.stats import qmc  # imported here: worker processes never sample, and
    # scipy.stats takes most of a second to import
    sampler = qmc.LatinHypercube(d, scramble=SAMPLER["scramble"], strength=SAMPLER["strength"],
                                 optimization=SAMPLER["optimization"] if optimize else None,
                                 seed=seed)
    return sampler.random(n)


def choice_values(choice: Choice, u) -> np.ndarray:
    """Categorical values of LHS coordinates ``u``: bin ``j`` of ``n`` gets value ``j m // n``."""
    n = len(u)
    bins = np.minimum((np.asarray(u) * n).astype(np.int64), n - 1)
    return np.asarray(choice.values, dtype=object)[bins * len(choice.values) // n]


def sampler_record() -> dict:
    """:data:`SAMPLER` with the SciPy version that draws it."""
    return {**SAMPLER, "scipy": scipy.__version__}


def _apply_cant_deficiency(space: Space, u, columns: dict) -> dict:
    """Repair the deficiency coordinates, then derive deficiency and speed columns."""
    constraint = space.constraint
    dim = space.deficiency_dimension()
    speed: Range = space.parameters[constraint.speed]
    radius, cant = columns[constraint.radius], columns[constraint.cant]
    low, high = constraint.deficiency_bounds(radius, cant, speed.low, speed.high)
    repaired, report = stratified_assignment(
        u, np.clip(dim.to_unit(low), 0.0, 1.0), np.clip(dim.to_unit(high), 0.0, 1.0))
    deficiency = np.clip(dim.from_unit(repaired), low, high)
    columns[DEFICIENCY_COLUMN] = deficiency
    columns[constraint.speed] = np.clip(constraint.speed_kmh(radius, cant, deficiency),
                                        speed.low, speed.high)
    return {"method": "cant deficiency sampled in place of speed; infeasible rows moved "
                      "to free bins (highfi.doe.stratify)", **report}


def check_count(value, name: str, minimum: int) -> int:
    """``value`` as an int >= ``minimum``; a one-line ValueError naming ``name`` otherwise."""
    try:
        number = operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}") from None
    if isinstance(value, bool) or number < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return number
