"""Boundary validation shared by the damage models.

Every check raises a ``ValueError`` whose message is one line naming the
function, the argument and the allowed range, as the project's conventions ask.
"""

from __future__ import annotations

import math

import numpy as np


def _allowed(lo, hi, lo_open, hi_open, unit):
    unit = f" {unit}" if unit else ""
    if lo is None and hi is None:
        return "finite"
    if hi is None:
        return f"{'>' if lo_open else '>='} {lo:g}{unit}"
    if lo is None:
        return f"{'<' if hi_open else '<='} {hi:g}{unit}"
    return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{unit}"


def _bad_mask(arr, lo, hi, lo_open, hi_open):
    bad = ~np.isfinite(arr)
    if lo is not None:
        bad |= (arr <= lo) if lo_open else (arr < lo)
    if hi is not None:
        bad |= (arr >= hi) if hi_open else (arr > hi)
    return bad


def _within(low, high, lo, hi, lo_open, hi_open) -> bool:
    """Whether finite ``low <= high`` lie within the bounds (False for NaN or infinity)."""
    return (math.isfinite(low) and math.isfinite(high)
            and (lo is None or (low > lo if lo_open else low >= lo))
            and (hi is None or (high < hi if hi_open else high <= hi)))


def _checked_number(func, name, value, lo, hi, lo_open, hi_open, unit) -> float:
    """One plain number checked without building an array (the common case)."""
    number = float(value)
    if not _within(number, number, lo, hi, lo_open, hi_open):
        raise ValueError(f"{func}: {name} must be {_allowed(lo, hi, lo_open, hi_open, unit)}, "
                         f"got {value!r}")
    return number


def real_array(func: str, name: str, value, lo=None, hi=None, *, lo_open=False,
               hi_open=False, unit="") -> np.ndarray:
    """``value`` as a float array, every element finite and within the bounds.

    The message quotes the first offending element, so it stays one line for
    large arrays.
    """
    if isinstance(value, (float, int, np.floating)) and not isinstance(value, bool):
        return np.asarray(_checked_number(func, name, value, lo, hi, lo_open, hi_open, unit))
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{func}: {name} must be a real number or array of them, "
                         f"got {type(value).__name__}") from None
    if arr.size and _within(float(arr.min()), float(arr.max()), lo, hi, lo_open, hi_open):
        return arr   # the common case in two reductions (NaN fails them)
    bad = _bad_mask(arr, lo, hi, lo_open, hi_open)
    if np.any(bad):
        first = arr[bad].flat[0] if arr.ndim else arr.item()
        raise ValueError(f"{func}: {name} must be {_allowed(lo, hi, lo_open, hi_open, unit)}, "
                         f"got {first!r}")
    return arr


def real_scalar(func: str, name: str, value, lo=None, hi=None, *, lo_open=False,
                hi_open=False, unit="") -> float:
    """``value`` as one finite float within the bounds."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{func}: {name} must be a real number, got {value!r}")
    if isinstance(value, (float, int, np.floating)):
        return _checked_number(func, name, value, lo, hi, lo_open, hi_open, unit)
    arr = real_array(func, name, value, lo, hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
    if arr.size != 1:
        raise ValueError(f"{func}: {name} must be a single number, got an array of shape "
                         f"{arr.shape}")
    return float(arr.reshape(()))


def choice(func: str, name: str, value, allowed) -> str:
    """``value`` if it is one of the ``allowed`` strings."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{func}: {name} must be one of {sorted(allowed)}, got {value!r}")
    return value


def as_output(result: np.ndarray, *inputs):
    """A Python float when every input was a scalar, else the array."""
    if all(isinstance(x, (float, int)) or np.ndim(x) == 0 for x in inputs):
        return float(result)
    return result


