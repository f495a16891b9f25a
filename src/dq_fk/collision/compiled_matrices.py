"""The carriers' poses of one configuration as 4x4 matrices, compiled (numba).

Imported only when the numba backend runs (``single_bounds``). The exact
model places a body's FCL objects by its carrier's matrix (and its
quaternion and translation); made from the dual quaternion in Python
floats (``exact._matrix``) that costs ~1.8 us a body, here ~0.4 us for
every carrier. Both run ``dual_quaternion.matrix_rows``, here compiled
(no fast-math, no fused multiply-add): the same numbers.
"""

from numba import njit

from ..algebra.dual_quaternion import matrix_rows

_rows = njit(cache=True, nogil=True)(matrix_rows)


@njit(cache=True, nogil=True)
def matrices(frames, out):
    """``out (K, 4, 4)``: the matrices of the unit dual quaternions ``frames (K, 8)``."""
    for k in range(frames.shape[0]):
        # (unpacked to fixed places: a loop over the tuple costs 50% more)
        (out[k, 0, 0], out[k, 0, 1], out[k, 0, 2], out[k, 0, 3],
         out[k, 1, 0], out[k, 1, 1], out[k, 1, 2], out[k, 1, 3],
         out[k, 2, 0], out[k, 2, 1], out[k, 2, 2], out[k, 2, 3]) = _rows(
            frames[k, 0], frames[k, 1], frames[k, 2], frames[k, 3],
            frames[k, 4], frames[k, 5], frames[k, 6], frames[k, 7])
        out[k, 3, 0] = 0.0
        out[k, 3, 1] = 0.0
        out[k, 3, 2] = 0.0
        out[k, 3, 3] = 1.0
