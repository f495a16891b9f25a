"""``atan2`` and ``asin`` of the closed-form kernel without a libm call.

Eight solutions a target take 48 ``atan2`` and 8 ``asin``: from libm,
called one by one, about half the kernel's time. Here they are a few
multiplies, adds and two divisions (one for the argument, one for the
rational function) with selects for the octants, which LLVM inlines
(and vectorises in a loop). ``atan2`` is Cephes' ``atan``
(a rational function on ``[0, 0.66]``, ``(t - 1) / (t + 1)`` around 1,
2e-16 relative) taken to the octant of ``(x, y)``: within 2 ulp (of pi)
of libm's (test/test_closed_form_trig.py). ``asin`` takes the series
below ``SERIES``, where its fourth term is under an ulp, libm above
(an FK error, mostly ~1e-16).
"""

import math

# Cephes atan.c: atan(t) = t + t z P(z) / Q(z), z = t^2, on [0, 0.66]
P0, P1, P2, P3, P4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1,
                      -7.500855792314704667340e1, -1.228866684490136173410e2,
                      -6.485021904942025371773e1)
Q0, Q1, Q2, Q3, Q4 = (2.485846490142306297962e1, 1.650270098316988542046e2,
                      4.328810604912902668951e2, 4.853903996359136964868e2,
                      1.945506571482613964425e2)
MOREBITS = 6.123233995736765886130e-17   # pi/2 - float(pi/2)
PI_4, PI_2 = math.pi / 4.0, math.pi / 2.0
SERIES = 1e-4


def atan2(y, x):
    """``math.atan2(y, x)`` to 2 ulp, for ``(x, y)`` not ``(0, 0)``."""
    ax, ay = abs(x), abs(y)
    steep = ay > ax
    # (two selects of floats, not one of a pair: LLVM vectorises no loop
    # holding a choice between tuples)
    low = ax if steep else ay
    high = ay if steep else ax
    # t = low / high; (t - 1) / (t + 1) in one division, not two
    near_one = low > 0.66 * high
    u = (low - high if near_one else low) / (low + high if near_one else high)
    z = u * u
    p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4
    q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4
    a = u + u * (z * p / q)
    a = (PI_4 + (a + 0.5 * MOREBITS)) if near_one else a
    a = ((PI_2 - a) + MOREBITS) if steep else a
    a = ((math.pi - a) + 2.0 * MOREBITS) if x < 0.0 else a
    return math.copysign(a, y)


def asin(x):
    """``math.asin(x)`` for ``0 <= x <= 1``."""
    if x < SERIES:
        z = x * x
        return x + x * z * (1.0 / 6.0 + z * (3.0 / 40.0))
    return math.asin(x)
