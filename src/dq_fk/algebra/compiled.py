"""Compiled loops for reading batches of dual quaternions (numba).

Imported only when the numba backend runs (``backend``); the functions of
``dual_quaternion`` call these for large arrays and compute the same
formulas in numpy otherwise.
"""

import numpy as np
from numba import njit


@njit("float64[:, ::1](float64[:, ::1])", cache=True, nogil=True)
def positions(dq):
    """``2 d r*`` (eq. 19) of each row of ``dq (N, 8)``: ``(N, 3)``."""
    out = np.empty((dq.shape[0], 3))
    for i in range(dq.shape[0]):
        rw, rx, ry, rz = dq[i, 0], dq[i, 1], dq[i, 2], dq[i, 3]
        dw, dx, dy, dz = dq[i, 4], dq[i, 5], dq[i, 6], dq[i, 7]
        out[i, 0] = 2.0 * (rw * dx - dw * rx + ry * dz - rz * dy)
        out[i, 1] = 2.0 * (rw * dy - dw * ry + rz * dx - rx * dz)
        out[i, 2] = 2.0 * (rw * dz - dw * rz + rx * dy - ry * dx)
    return out
