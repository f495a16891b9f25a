"""The compiled batch's own cosine and sine (kinematics/kernels/numba_trig.py)
against libm (Python's ``math``, which shares no code with it), to 1 ulp.

Over every range a joint can take: the half angles of joints within their
limits and of joints turned many times, arguments next to multiples of pi/2
(where the reduction loses most), huge ones (libm's own reduction then
answers, bit for bit) and tiny and subnormal ones. The split of pi/2 is
checked against pi's published digits.
"""

import math
from fractions import Fraction

import numpy as np
import pytest

from dq_fk.algebra import backend as backends

if not backends.numba_available():   # (a skip fails in CI: test/conftest.py)
    pytest.skip("numba is not installed (apt-get install python3-numba)",
                allow_module_level=True)

from dq_fk.kinematics.kernels import numba_trig  # noqa: E402  (imports numba)

PI_50 = "3.14159265358979323846264338327950288419716939937510"   # pi, 50 places
ULPS = 1


def ordered(values):
    """Doubles as integers that count ulps (negative ones mirrored)."""
    bits = np.asarray(values, dtype=float).view(np.int64)
    return np.where(bits < 0, np.int64(-2 ** 63) - bits, bits)


def ulp_distance(a, b):
    return np.abs(ordered(a) - ordered(b))


def libm(x):
    return (np.array([math.cos(v) for v in x.tolist()]),
            np.array([math.sin(v) for v in x.tolist()]))


def compiled(x):
    x = np.ascontiguousarray(x, dtype=float)
    c, s = np.empty_like(x), np.empty_like(x)
    numba_trig.cos_sin(x, c, s)
    return c, s


def assert_within_an_ulp(x):
    (c, s), (expected_c, expected_s) = compiled(x), libm(x)
    for name, got, expected in (("cos", c, expected_c), ("sin", s, expected_s)):
        far = ulp_distance(got, expected)
        worst = int(np.argmax(far))
        assert far[worst] <= ULPS, (f"{name}({x[worst]!r}) = {got[worst]!r}, libm "
                                    f"{expected[worst]!r}: {far[worst]} ulp")


def test_pi_over_2_is_split_into_33_33_and_53_bits_to_119_bits():
    half_pi = Fraction(PI_50) / 2
    parts = [Fraction(p) for p in (numba_trig.P1, numba_trig.P2, numba_trig.P3)]
    assert abs(half_pi - sum(parts)) < Fraction(1, 2 ** 119)
    for part in (numba_trig.P1, numba_trig.P2):   # k P exact for |k| < 2^20
        mantissa, _ = math.frexp(part)
        assert (mantissa * 2 ** 33).is_integer()
    assert numba_trig.TWO_OVER_PI == float(2 / Fraction(PI_50))


def test_half_angles_of_joints_within_limits_and_turned_many_times():
    rng = np.random.default_rng(20261218)
    assert_within_an_ulp(rng.uniform(-2 * math.pi, 2 * math.pi, 400_000))
    assert_within_an_ulp(rng.uniform(-1e4, 1e4, 200_000))
    limit = numba_trig.REDUCED_MAX
    assert_within_an_ulp(rng.uniform(-limit, limit, 200_000))


def test_arguments_next_to_multiples_of_pi_over_2():
    k = np.arange(-int(numba_trig.REDUCED_MAX / 1.6), int(numba_trig.REDUCED_MAX / 1.6), 37)
    near = k * (math.pi / 2)
    assert_within_an_ulp(np.concatenate([near, np.nextafter(near, np.inf),
                                         np.nextafter(near, -np.inf)]))
    # pi/4 + j ulp: where the quadrant changes
    quarter = np.array([math.pi / 4 * m for m in range(-64, 65)])
    steps = np.arange(-8, 9)
    assert_within_an_ulp((quarter[:, None] + steps * np.spacing(quarter)[:, None]).ravel())


def test_huge_arguments_are_libm_bit_for_bit_among_small_ones():
    rng = np.random.default_rng(5)
    huge = 10.0 ** rng.uniform(math.log10(numba_trig.REDUCED_MAX), 308, 50_000)
    huge *= rng.choice([-1.0, 1.0], huge.size)
    mixed = np.empty(2 * huge.size)
    mixed[0::2], mixed[1::2] = huge, rng.uniform(-3, 3, huge.size)
    (c, s), (expected_c, expected_s) = compiled(mixed), libm(mixed)
    np.testing.assert_array_equal(c[0::2], expected_c[0::2])
    np.testing.assert_array_equal(s[0::2], expected_s[0::2])
    assert_within_an_ulp(mixed)
    edge = np.nextafter(numba_trig.REDUCED_MAX, [0.0, np.inf])
    assert_within_an_ulp(np.concatenate([edge, -edge, [1.7976931348623157e308]]))


def test_tiny_and_subnormal_arguments():
    rng = np.random.default_rng(6)
    tiny = 10.0 ** rng.uniform(-323, -1, 100_000) * rng.choice([-1.0, 1.0], 100_000)
    assert_within_an_ulp(tiny)
    c, s = compiled(np.array([0.0, -0.0, 5e-324, -5e-324, 1e-200]))
    np.testing.assert_array_equal(c, 1.0)
    np.testing.assert_array_equal(s, [0.0, 0.0, 5e-324, -5e-324, 1e-200])


def test_every_length_of_the_loop_and_its_remainder():
    # the vectorised body takes 4 or 8 at a time, the rest goes one by one
    rng = np.random.default_rng(7)
    for n in range(0, 40):
        x = rng.uniform(-10, 10, n)
        if n:
            assert_within_an_ulp(x)
        c, s = compiled(x)
        assert c.shape == s.shape == (n,)
