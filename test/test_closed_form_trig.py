"""The closed-form kernel's own ``atan2`` and ``asin``
(kinematics/kernels/closed_form_trig.py) against libm (Python's ``math``,
which shares no code with them): ``atan2`` within ``ULPS`` of the result
in every octant, on the lines between them, next to the switch of its
rational function (t = 0.66) and for signed zeros; ``asin`` on both sides
of where it leaves the series; the kernel's ``wrap`` against the IEEE
remainder; ``keep``'s duplicate search against how its candidates are made.
Both as Python runs them and as numba compiles them (with the
kernel, FMA allowed)."""

import math

import numpy as np
import pytest

from dq_fk.algebra import backend as backends
from dq_fk.kinematics.kernels import closed_form_kernel, closed_form_trig

ULPS = 2
BACKENDS = ["numpy"] + (["numba"] if backends.numba_available() else [])


def closed_form_numba_module():
    from dq_fk.kinematics.kernels.closed_form_numba import compiled
    return compiled()


def module(backend):
    return closed_form_numba_module() if backend == "numba" else closed_form_trig


def ulp_distance(a, b):
    bits = np.array([a, b], dtype=float).view(np.int64)
    ordered = np.where(bits < 0, np.int64(-2 ** 63) - bits, bits)
    return int(abs(ordered[0] - ordered[1]))


def arguments():
    rng = np.random.default_rng(191)
    points = list(rng.normal(size=(3000, 2)))
    points += list(rng.uniform(-1, 1, (1000, 2)) * 10.0 ** rng.integers(-300, 300, (1000, 1)))
    for angle in np.arange(-4, 5) * math.pi / 4:            # the octants' lines
        for nudge in (-1e-15, 0.0, 1e-15):
            points.append((math.sin(angle + nudge), math.cos(angle + nudge)))
    for t in (0.66, np.nextafter(0.66, 0), np.nextafter(0.66, 1), 1e-310, 1.0):
        for sy in (1, -1):
            for sx in (1, -1):
                points += [(sy * t, sx * 1.0), (sy * 1.0, sx * t)]
    points += [(0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0),
               (-1.0, 0.0), (1.0, -0.0), (-1.0, -0.0)]
    return points


@pytest.mark.parametrize("backend", BACKENDS)
def test_atan2_is_libms_to_2_ulp_in_every_octant(backend):
    atan2 = module(backend).atan2
    for y, x in arguments():
        got, expected = atan2(float(y), float(x)), math.atan2(y, x)
        assert ulp_distance(got, expected) <= ULPS, (y, x, got, expected)


@pytest.mark.parametrize("backend", BACKENDS)
def test_asin_is_libms_on_both_sides_of_the_series(backend):
    asin = module(backend).asin
    edge = closed_form_trig.SERIES
    values = np.concatenate([np.geomspace(1e-300, 1.0, 2000),
                             np.linspace(edge * 0.99, edge * 1.01, 201), [0.0, 1.0]])
    for x in values:
        assert ulp_distance(asin(float(x)), math.asin(x)) <= 1, x


@pytest.mark.parametrize("backend", BACKENDS)
def test_wrap_is_the_same_angle_in_the_half_open_turn(backend):
    """The kernel's ``wrap`` (a multiply by 1 / 2 pi, the turns put right
    by comparisons) against the IEEE remainder (exact) next to odd
    multiples of pi, where the turns change, and at random."""
    wrap = (closed_form_numba_module() if backend == "numba" else closed_form_kernel).wrap
    two_pi = 2.0 * math.pi
    points = list(np.random.default_rng(192).uniform(-5 * math.pi, 5 * math.pi, 3000))
    for odd in (-5, -3, -1, 1, 3, 5):
        edge = odd * math.pi
        points += [edge, np.nextafter(edge, -np.inf), np.nextafter(edge, np.inf),
                   edge - 1e-15, edge + 1e-15]
    points += [0.0, -0.0, two_pi, -two_pi]
    for x in points:
        got = wrap(float(x))
        assert -math.pi < got <= math.pi, (x, got)
        exact = math.remainder(float(x), two_pi)
        exact = math.pi if exact == -math.pi else exact
        assert abs(got - exact) <= 2 * np.spacing(math.pi), (x, got, exact)


@pytest.mark.parametrize("backend", BACKENDS)
def test_keep_drops_a_solution_only_where_every_joint_is_the_same_angle(backend):
    """The kernel's duplicate search (``keep``, branch-free, the wrist's
    joints compared only where the arm's are the same) against how the
    candidates are made: an earlier row moved by ``0.3 SAME`` (the same
    solution) or ``3 SAME`` (another) in each joint, and by whole turns,
    wrapped into (-pi, pi] by the IEEE remainder."""
    kernel = closed_form_numba_module() if backend == "numba" else closed_form_kernel
    same = closed_form_kernel.SAME
    g = np.zeros(closed_form_kernel.SIZE)
    rng = np.random.default_rng(194)
    for _ in range(300):
        rows = rng.uniform(-math.pi, math.pi, (3, 6))
        rows[0, rng.integers(6)] = math.pi                       # at the seam
        out_q, out_code, out_error = np.zeros((8, 6)), np.zeros(8, np.int64), np.zeros((8, 2))
        out_q[:3] = rows
        moved = rng.random(6) < 0.2
        step = np.where(moved, 3.0, 0.3) * same * rng.choice([-1.0, 1.0], 6)
        base = rows[rng.integers(3)]
        q = tuple(math.remainder(float(v), 2 * math.pi) for v in base + step
                  + 2 * math.pi * rng.integers(-1, 2, 6))
        q = tuple(math.pi if v == -math.pi else v for v in q)
        count = kernel.keep(g, q, 0.5, 1.0, 1.0, 0.5, (0.0, 0.0), out_q, out_code,
                            out_error, 3, True)
        duplicate = not moved.any() or any(
            np.all(np.abs(np.remainder(rows[k] - q + math.pi, 2 * math.pi) - math.pi)
                   <= same) for k in range(3))
        assert count == (3 if duplicate else 4), (rows, q, moved)
