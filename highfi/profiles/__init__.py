"""Wheel and rail cross-section profiles.

Read SIMPACK (``.prw`` wheel, ``.prr`` rail) and MiniProf (``.whl`` wheel,
``.ban`` rail, ``.mpt`` either) profile files into a :class:`Profile`, bring
them into one coordinate convention, and derive the quantities a contact model
needs: inclined (canted) and crown-worn variants, and a smooth single-valued
resampling with slope and curvature.

Modules, one job each:

- ``profile``: :class:`Profile`, its coordinate convention (``y`` mm towards
  the field side, ``z`` mm downward; wheels zeroed at the tape circle, rails
  at the top of rail) and its operations;
- ``smoothing``: the arc-length smoothing spline and the facing surface
  behind :meth:`Profile.resampled`;
- ``reading``: what the file readers share (errors, the raw result, number
  parsing);
- ``simpack`` and ``miniprof``: one reader per file format;
- ``loading``: :func:`load_profile`, the reader chosen by the extension;
- ``registry``: the shipped profiles (:func:`standard`, :func:`measured`)
  and :func:`profile_from_spec`.

Examples
--------
>>> from highfi.profiles import standard
>>> rail = standard("UIC60")
>>> rail
Profile(name='UIC60', kind='rail', points=495, y=[-43.70, 30.60] mm, inclination_rad=0.0249948)
"""

from highfi.profiles.gauge import gauge_point_y_mm
from highfi.profiles.loading import load_profile
from highfi.profiles.profile import (
    CROWN_FLATTENING_MM,
    DEFAULT_SMOOTHING_MM,
    DEFAULT_STEP_MM,
    KINDS,
    MAX_CROWN_WEAR_MM,
    MIN_POINTS,
    RAIL,
    RUNNING_BAND_HALF_WIDTH_MM,
    WHEEL,
    Profile,
)
from highfi.profiles.reading import ProfileFileNotFoundError, ProfileFormatError
from highfi.profiles.registry import measured, profile_from_spec, shipped_profile_names, standard
from highfi.profiles.flange import (
    MIN_FLANGE_THICKNESS_MM,
    flange_dimensions,
    with_flange_thickness,
)
from highfi.profiles.wear_removal import SMOOTHING_KERNELS, remove_wear, smoothed_wear_depth

__all__ = ["WHEEL", "RAIL", "KINDS", "MIN_POINTS", "CROWN_FLATTENING_MM",
           "RUNNING_BAND_HALF_WIDTH_MM", "MAX_CROWN_WEAR_MM", "DEFAULT_STEP_MM",
           "DEFAULT_SMOOTHING_MM", "Profile", "ProfileFormatError", "ProfileFileNotFoundError",
           "load_profile", "shipped_profile_names", "standard", "measured", "profile_from_spec",
           "MIN_FLANGE_THICKNESS_MM", "flange_dimensions", "with_flange_thickness",
           "SMOOTHING_KERNELS", "smoothed_wear_depth", "remove_wear", "gauge_point_y_mm"]
