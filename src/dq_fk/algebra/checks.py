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
    if not np.isfinite(array).all():   # (np.all's dispatch: ~1 us of a 10 us solve)
        raise InputError(f"{name}: contains NaN or Inf")
    return array


def joint_values(q, joint_names):
    """``q`` as a float array ``(..., n)`` of the named joints' values.

    ``InputError`` says what was expected, or names the first joint whose
    value is NaN or Inf.
    """
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"q: expected numbers, got {q!r}") from None
    n = len(joint_names)
    if q.ndim == 0 or q.shape[-1] != n:
        raise InputError(f"q: expected {n} joint values "
                         f"({', '.join(joint_names)}) per configuration, "
                         f"got shape {q.shape}")
    bad = ~np.isfinite(q)
    if np.any(bad):
        joint = joint_names[int(np.argwhere(bad)[0][-1])]
        raise InputError(f"q: joint {joint!r} is NaN or Inf")
    return q
