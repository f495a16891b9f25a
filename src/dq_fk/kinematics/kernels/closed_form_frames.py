"""Rotations and poses of the closed-form kernel, on tuples of floats.

A rotation is a tuple of 9 floats, row by row; a pose is a rotation and a
translation; angles as their cosine and sine. Plain Python, compiled with
the kernel (``closed_form_numba``).
"""

import math

TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI


def mul(a, b):
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


def transpose(a):
    return (a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8])


def apply(a, x, y, z):
    return (a[0] * x + a[1] * y + a[2] * z, a[3] * x + a[4] * y + a[5] * z,
            a[6] * x + a[7] * y + a[8] * z)


def stored(g, at):
    """The rotation and translation stored at ``g[at:at + 12]``."""
    return ((g[at], g[at + 1], g[at + 2], g[at + 3], g[at + 4], g[at + 5], g[at + 6],
             g[at + 7], g[at + 8]), g[at + 9], g[at + 10], g[at + 11])


def compose(ra, ax, ay, az, rb, bx, by, bz):
    """``(ra, a) (rb, b)``: rotation and translation."""
    x, y, z = apply(ra, bx, by, bz)
    return mul(ra, rb), x + ax, y + ay, z + az


def pose_of(dq):
    """Rotation and translation of a unit dual quaternion."""
    w, x, y, z = dq[0], dq[1], dq[2], dq[3]
    r = (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
         2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
         2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))
    d0, d1, d2, d3 = dq[4], dq[5], dq[6], dq[7]
    # t = 2 vec(d r*)
    return (r, 2.0 * (w * d1 - d0 * x + y * d3 - z * d2),
            2.0 * (w * d2 - d0 * y + z * d1 - x * d3),
            2.0 * (w * d3 - d0 * z + x * d2 - y * d1))


def wrap(angle):
    """``angle`` in (-pi, pi]."""
    # a multiply, not a division (a division's latency, ~13 cycles, is much
    # of the kernel's time); its turns may be one off where the quotient is
    # next to an integer, which the comparisons put right
    a = angle - TWO_PI * math.ceil((angle - math.pi) * INV_TWO_PI)
    if a > math.pi:
        return a - TWO_PI
    if a <= -math.pi:
        return a + TWO_PI
    return a


def unit(x, y):
    """``(x, y)`` normalised: the cosine and sine of its direction."""
    inverse = 1.0 / math.sqrt(x * x + y * y)     # one division, not two
    return x * inverse, y * inverse


def minus(c1, s1, c2, s2):
    """Cosine and sine of the difference of two angles."""
    return c1 * c2 + s1 * s2, s1 * c2 - c1 * s2
