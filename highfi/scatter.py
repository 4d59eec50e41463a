"""Contact scatter: the distribution of lateral offsets between wheelset and rail.

A rail does not see one contact position per axle.  Gauge variation and
lateral alignment irregularities, flange-thickness and back-to-back
variation and the wheelsets' own lateral motion put each passage at a
different offset from the quasi-static position; the wear of many passages
lands across a band of the head instead of a line, and it is that band, not
one patch, that a measured rail profile shows.  :func:`highfi.simulate`
integrates every scenario's damage over the offsets of a normal
distribution with standard deviation ``lateral_sigma_mm`` (:func:`offset_nodes`),
the spread on straight track; in a curve each wheel state maps them onto
its rolling-radius difference (:mod:`highfi.scatter_shape`), which narrows
and skews them near the flange.

Quadrature
----------
The nodes are the midpoints in probability of ``n`` equally likely bins of
the normal distribution, ``z_k = Phi^-1((k + 1/2) / n)``, each of weight
``1/n``, scaled so that their variance is exactly ``sigma^2``.  Gauss-Hermite
nodes integrate polynomials exactly, but the damage of a wheelset against
its offset is not smooth (the contact jumps to the gauge corner at one
offset), and Gauss-Hermite's outer nodes carry weights of 1e-3 or less: with
equal weights every node counts and the wear band is sampled evenly.

Default size of the scatter
---------------------------
The default standard deviation of a scenario (``lateral_sigma_mm`` left
None) is its vehicle preset's and track quality class's in the shipped
scatter table (:func:`read_scatter_table`, ``highfi/data/scatter_table.json``):
the spread of the wheelsets' shift to the rails that the time-domain tier
shows on straight track with the class's irregularities
(:mod:`highfi.dynamics.scatter_calibration`, ``magicwear scatter-table``),
1.1-2.1 mm for the passenger preset from QN1 to QN3 and 1.8-3.0 mm for
freight.  The ``ideal`` class has none.  No published standard deviation
of the contact position exists to check these against; the running bands
of 20-40 mm seen on tangent and wide-curve crowns are what these offsets,
the jumps of the contact between a profile pair's contact points and the
wheel population have to produce together.

Examples
--------
>>> offsets, weights = offset_nodes(3.0, 5)
>>> [round(float(o), 2) for o in offsets]
[-4.39, -1.8, 0.0, 1.8, 4.39]
>>> float(weights.sum()), round(float(np.sqrt(np.sum(weights * offsets ** 2))), 6)
(1.0, 3.0)
>>> lateral_sigma_for("ideal", "freight")
0.0
>>> lateral_sigma_for("QN9", "freight")
Traceback (most recent call last):
...
ValueError: track_quality must be one of ideal, QN1, QN2, QN3, got 'QN9'
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.special import ndtri

from highfi.inputs import INPUTS

__all__ = ["SCATTER_TABLE_PATH", "read_scatter_table", "lateral_sigma_for", "offset_nodes",
           "offset_bin_samples"]

#: The shipped scatter table (``magicwear scatter-table`` builds it).
SCATTER_TABLE_PATH = Path(__file__).resolve().parent / "data" / "scatter_table.json"


@lru_cache(maxsize=4)
def read_scatter_table(path: str | Path = SCATTER_TABLE_PATH) -> dict:
    """The table at ``path``: per vehicle preset and track quality class, the
    default offset standard deviation [mm] (``sigma_mm``) and how it was found."""
    try:
        table = json.loads(Path(path).read_text(encoding="utf-8"))
        sigma = table["sigma_mm"]
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise ValueError(f"scatter table {path}: cannot be read ({error}); build it with "
                         f"'magicwear scatter-table'") from None
    return {**table, "sigma_mm": {vehicle: {quality: float(value)
                                            for quality, value in classes.items()}
                                  for vehicle, classes in sigma.items()}}


def lateral_sigma_for(track_quality: str, vehicle: str) -> float:
    """The default offset standard deviation [mm] of a track quality class for a
    vehicle preset (see the module notes)."""
    quality = INPUTS["track_quality"].check(track_quality)
    vehicle = INPUTS["vehicle"].check(vehicle)
    if quality == "ideal":
        return 0.0
    classes = read_scatter_table()["sigma_mm"].get(vehicle, {})
    if quality not in classes:
        raise ValueError(f"scatter table {SCATTER_TABLE_PATH}: no {quality} value for "
                         f"{vehicle}; build it again with 'magicwear scatter-table'")
    return classes[quality]


def offset_nodes(sigma_mm: float, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Offsets [mm] and weights of the scatter's quadrature (see the module notes).

    Parameters
    ----------
    sigma_mm : float
        Standard deviation of the offset [mm], >= 0; 0 gives the one node 0.
    count : int
        Number of nodes, >= 1.

    Returns
    -------
    (offsets_mm, weights) : tuple of ndarray
        Symmetric offsets in increasing order and weights summing to 1.
    """
    if not sigma_mm >= 0.0:
        raise ValueError(f"lateral_sigma_mm must be >= 0 mm, got {sigma_mm!r}")
    if int(count) != count or count < 1:
        raise ValueError(f"the scatter needs at least one node, got {count!r}")
    if sigma_mm == 0.0 or count == 1:
        return np.zeros(1), np.ones(1)
    z, _ = _quantiles(count)
    return sigma_mm * z, np.full(count, 1.0 / count)


def _quantiles(count: int) -> tuple[np.ndarray, float]:
    """The nodes' standard normal quantiles scaled to unit variance, and the scale."""
    z = ndtri((np.arange(count) + 0.5) / count)
    scale = 1.0 / np.sqrt(np.mean(z ** 2))
    return z * scale, float(scale)


def offset_bin_samples(sigma_mm: float, count: int, per_bin: int) -> np.ndarray:
    """Offsets [mm] spread over each node's bin of equal probability.

    Row ``k`` holds the quantiles at the midpoints of ``per_bin`` equal
    parts of node ``k``'s bin, scaled as the nodes are and shifted so that
    their mean is the node's offset of :func:`offset_nodes`: a mapping of
    the offsets that is linear leaves each row's mean on its mapped node
    (:func:`highfi.scatter_shape.curve_offsets_mm` takes the means).

    Returns
    -------
    ndarray, shape (nodes, per_bin)
        One row per node of :func:`offset_nodes` (a single row of zeros
        where that gives the one node 0).

    Examples
    --------
    >>> samples = offset_bin_samples(1.0, 7, 4)
    >>> bool(np.allclose(samples.mean(axis=1), offset_nodes(1.0, 7)[0]))
    True
    """
    offsets, _ = offset_nodes(sigma_mm, count)
    if int(per_bin) != per_bin or per_bin < 1:
        raise ValueError(f"a bin needs at least one sample, got {per_bin!r}")
    if offsets.size == 1:
        return np.zeros((1, int(per_bin)))
    _, scale = _quantiles(count)
    parts = (np.arange(per_bin) + 0.5) / per_bin
    samples = sigma_mm * scale * ndtri((np.arange(count)[:, None] + parts[None, :]) / count)
    return samples - samples.mean(axis=1, keepdims=True) + offsets[:, None]
