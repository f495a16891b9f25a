"""Shape and value checks shared by the public entry points."""

import numpy as np

from .errors import InputError


def as_array(value, last_dim, name):
    """``value`` as a float array whose last axis has ``last_dim`` entries."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers, got {value!r}") from None
    if array.ndim == 0 or array.shape[-1] != last_dim:
        raise InputError(
            f"{name}: expected shape (..., {last_dim}), got {array.shape}")
    return array


def require_finite(array, name):
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name}: contains NaN or Inf")
    return array
