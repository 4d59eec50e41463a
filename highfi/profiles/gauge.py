"""The gauge point of a rail profile: where the track gauge is measured.

References
----------
.. [1] EN 13848-1, *Railway applications: track, track geometry quality,
   part 1: characterisation of track geometry*, CEN (the gauge, measured
   14 mm below the top of rail).
"""

from __future__ import annotations

import numpy as np

from highfi.profiles.profile import Profile

__all__ = ["gauge_point_y_mm"]


def gauge_point_y_mm(rail: Profile, depth_mm: float) -> float:
    """Lateral position of the gauge point of a resampled rail [mm].

    The gauge is measured to the most gauge-side point of the head (the
    smallest ``y``) within ``depth_mm`` below the top of rail: on a new rail
    the gauge face at ``depth_mm`` itself (the head widens downwards), on a
    rail whose gauge face is hidden below a lip the outer edge of the lip.

    The gauge depth is :data:`highfi.constants.GAUGE_MEASURING_DEPTH_MM`
    (14 mm, EN 13848-1).
    """
    depth = rail.z - rail.z.min()
    top = int(np.argmin(rail.z))
    below = np.nonzero(depth[: top + 1] >= depth_mm)[0]
    if below.size == 0:
        return float(rail.y[0])  # a lip: the facing surface ends above the gauge depth
    j_below = below[-1]  # the last point on the gauge side deeper than the gauge depth
    j_above = j_below + 1
    t = (depth_mm - depth[j_above]) / (depth[j_below] - depth[j_above])
    return float(rail.y[j_above] + t * (rail.y[j_below] - rail.y[j_above]))
