"""Contact scatter: the distribution of lateral offsets between wheelset and rail.

A rail does not see one contact position per axle.  Gauge variation and
lateral alignment irregularities, flange-thickness and back-to-back
variation and the wheelsets' own lateral motion put each passage at a
different offset from the quasi-static position; the wear of many passages
lands across a band of the head instead of a line, and it is that band, not
one patch, that a measured rail profile shows.  :func:`highfi.simulate`
integrates every scenario's damage over a normal distribution of this offset
with standard deviation ``lateral_sigma_mm`` (:func:`offset_nodes`).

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
No published standard deviation of the contact position exists; the
defaults per track quality class (:data:`TRACK_QUALITY_SIGMA_MM`) are this
project's estimate, from two observations: running bands on the crown of
tangent and wide-curve rails are typically 20-40 mm wide, about four
standard deviations of the contact position, and the contact position on a
new UIC60 crown moves by 1 to 1.5 mm per mm of wheelset shift, which puts
the wheelset's offset at 3-5 mm; the UIC 518 / EN 14363 classes QN1 and QN2
differ by about a quarter in the alignment standard deviation that defines
them.  A time-domain tier with track irregularities would calibrate
these values; until then they are marked as estimates.

Examples
--------
>>> offsets, weights = offset_nodes(3.0, 5)
>>> [round(float(o), 2) for o in offsets]
[-4.39, -1.8, 0.0, 1.8, 4.39]
>>> float(weights.sum()), round(float(np.sqrt(np.sum(weights * offsets ** 2))), 6)
(1.0, 3.0)
>>> lateral_sigma_for("QN2")
4.0
>>> lateral_sigma_for("QN9")
Traceback (most recent call last):
...
ValueError: track_quality must be one of ideal, QN1, QN2, QN3, got 'QN9'
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtri

from highfi.inputs import INPUTS, TRACK_QUALITY_CLASSES

__all__ = ["TRACK_QUALITY_SIGMA_MM", "lateral_sigma_for", "offset_nodes"]

#: Standard deviation of the lateral offset between wheelset and rail per
#: track quality class [mm]: magicwear's estimate (see the module notes),
#: to be calibrated by a time-domain tier with track irregularities.
TRACK_QUALITY_SIGMA_MM = dict(zip(TRACK_QUALITY_CLASSES, (0.0, 3.0, 4.0, 5.0)))


def lateral_sigma_for(track_quality: str) -> float:
    """The default offset standard deviation [mm] of a track quality class."""
    return TRACK_QUALITY_SIGMA_MM[INPUTS["track_quality"].check(track_quality)]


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
    z = ndtri((np.arange(count) + 0.5) / count)
    z /= np.sqrt(np.mean(z ** 2))
    return sigma_mm * z, np.full(count, 1.0 / count)
