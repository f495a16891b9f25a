"""Cosines and sines of a whole array in one loop that LLVM vectorises.

The compiled batch needs the cosine and sine of every trigonometric
argument of its program (half joint angles plus offsets). numpy computes
them with SIMD code only where the CPU has AVX-512 (1 ns an element; 14 ns
without it), and a compiled loop calling libm is no faster than that. This
loop has no branch and no call on its path, so LLVM vectorises it for what
the CPU has, AVX2 or AVX-512 (about 3 and 2 ns an element for both
functions):

* reduction: ``k`` is ``x 2/pi`` rounded to an integer; ``r = x - k pi/2``
  with pi/2 split Cody-Waite style into ``P1 + P2 + P3`` (33, 33 and 53
  bits, 119 in all), kept as ``hi + lo``: ``k P1`` and ``k P2`` are exact
  for ``|k| < 2^20``, so for ``|x| <= REDUCED_MAX`` the reduced argument
  is right to far below an ulp even where ``x`` lies next to a multiple of
  pi/2;
* ``sin`` and ``cos`` of ``hi + lo`` on ``|r| <= pi/4`` from their Taylor
  series (terms to ``r^17`` and ``r^16``: what is left out is under 1e-19),
  the small terms summed first and ``1 - r^2/2`` compensated;
* the quadrant ``k mod 4`` picks and signs them, by selects;
* beyond ``REDUCED_MAX`` (2^19 rad: a joint turned more than 160,000
  times), libm's own reduction, element by element, after the loop.

Within 1 ulp of libm's results (test/test_numba_trig.py checks it over the
joints' range, next to multiples of pi/2, and for huge and tiny
arguments). Multiplies and adds may be fused (``contract``: 20-30 % faster);
AVX2 and AVX-512 builds give the same bits (checked), a CPU without FMA
other last bits within the same ulp. Imported only when the numba backend
runs.
"""

import math

from numba import njit

# pi/2 = P1 + P2 + P3 + 1e-37: P1 and P2 with 33 significant bits each.
P1 = float.fromhex("0x1.921fb54400000p+0")
P2 = float.fromhex("0x1.0b4611a600000p-34")
P3 = float.fromhex("0x1.3198a2e037073p-69")
TWO_OVER_PI = 0.6366197723675814
REDUCED_MAX = 2.0 ** 19
"""Up to this |x| the loop reduces (|k| < 2^19 keeps k P1, k P2 exact)."""
ROUNDER = 1.5 * 2.0 ** 52
"""``(y + ROUNDER) - ROUNDER`` is ``y`` rounded to the nearest integer."""

# Taylor coefficients (-1)^n / (2n+1)! and (-1)^n / (2n)!
S3, S5, S7, S9 = -1 / 6, 1 / 120, -1 / 5040, 1 / 362880
S11, S13, S15, S17 = (-1 / 39916800, 1 / 6227020800, -1 / 1307674368000,
                      1 / 355687428096000)
C4, C6, C8, C10 = 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800
C12, C14, C16 = 1 / 479001600, -1 / 87178291200, 1 / 20922789888000


@njit("void(float64[::1], float64[::1], float64[::1])", cache=True, nogil=True,
      fastmath={"contract"})
def cos_sin(x, c, s):
    """``c[i], s[i] = cos(x[i]), sin(x[i])``; ``x`` finite."""
    far = 0
    for i in range(x.shape[0]):
        a = x[i]
        k = (a * TWO_OVER_PI + ROUNDER) - ROUNDER
        t = a - k * P1                  # exact
        w = k * P2                      # exact
        r = t - w
        lost = (t - r) - w              # what rounding r lost
        w = k * P3
        hi = r - w
        lo = ((r - hi) - w) + lost
        z = hi * hi
        odd_terms = S9 + z * (S11 + z * (S13 + z * (S15 + z * S17)))
        odd_terms = S3 + z * (S5 + z * (S7 + z * odd_terms))
        sine = hi + (hi * z * odd_terms + lo * (1.0 - 0.5 * z))
        half = 0.5 * z
        one = 1.0 - half
        even_terms = C10 + z * (C12 + z * (C14 + z * C16))
        even_terms = z * z * (C4 + z * (C6 + z * (C8 + z * even_terms)))
        cosine = one + (((1.0 - one) - half) + (even_terms - hi * lo))
        quadrant = k - 4.0 * math.floor(0.25 * k)      # 0, 1, 2 or 3
        swap = quadrant == 1.0 or quadrant == 3.0
        sv = cosine if swap else sine
        cv = sine if swap else cosine
        s[i] = -sv if quadrant >= 2.0 else sv
        c[i] = -cv if quadrant == 1.0 or quadrant == 2.0 else cv
        far += abs(a) > REDUCED_MAX
    if far:
        for i in range(x.shape[0]):
            if abs(x[i]) > REDUCED_MAX:
                c[i] = math.cos(x[i])
                s[i] = math.sin(x[i])
