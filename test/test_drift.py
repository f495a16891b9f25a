"""The renormalisation policy of ``dual_quaternion`` (and docs/library.md).

No function renormalises silently. A product of unit dual quaternions is
unit only to rounding, and each further product adds about as much, so code
that composes poses incrementally calls ``dq_normalize`` at least every
``RENORMALIZE_EVERY`` products; that keeps a million successive compositions
unit within 1e-12. The library has no such loop of its own (the chains and
the node compute every pose afresh from the joint values), so the loop here
is the user's code the policy is written for, made of the library's
``dq_multiply`` and ``dq_normalize`` and its ``RENORMALIZE_EVERY``:

* under the policy, a million products stay unit within 1e-12 at their worst
  (just before each renormalisation) and land where they should;
* without it, the error grows with every product, as far as the rounding
  of the factors says it must: a step stored with 15 significant digits (as
  a pose file written with ``%.15g`` holds it) has a real part whose squared
  norm is 1 + delta exactly, delta ~ 6e-16 (worked out here in rational
  arithmetic), and its n-th power has ``(1 + delta)^n - 1``: 5.7e-13 after
  ``RENORMALIZE_EVERY`` products, past 1e-12 long before 100,000. The
  product does not renormalise silently (it would stay at 1e-16), the
  policy is needed, and a ``RENORMALIZE_EVERY`` that let that many products
  pass between renormalisations would break its bound. The rounding of the
  products themselves, which differs between CPUs and SIMD paths, is a
  random walk of about sqrt(n) eps (3e-14 at 100,000): under a thousandth
  of that drift, so the test does not depend on where it lands;
* ``dq_normalize`` gives a unit dual quaternion (unit real part and a dual
  part orthogonal to it) close to what it was given.
"""

from fractions import Fraction

import numpy as np

import dq_fk
from dq_fk.algebra.dual_quaternion import RENORMALIZE_EVERY

UNIT = 1e-12          # the policy's promise, for |r|^2 - 1 and r.d
STEPS = 1_000_000     # products under the policy
UNCHECKED = 100_000   # products without it
CYCLE = 64


def unit_error(dq):
    r, d = dq[:4], dq[4:]
    return max(abs(float(np.dot(r, r)) - 1.0), abs(float(np.dot(r, d))))


def cycle_of_motions(seed):
    """CYCLE unit dual quaternions whose product is the identity.

    The pose stays in a bounded workspace, as a robot's does, so absolute
    errors mean something; and after every CYCLE products the exact answer
    is the identity.
    """
    rng = np.random.default_rng(seed)
    steps = list(dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle(rng.normal(size=(CYCLE - 1, 3)),
                                   rng.uniform(-3, 3, CYCLE - 1)),
        rng.normal(scale=0.2, size=(CYCLE - 1, 3))))
    product = dq_fk.IDENTITY
    for step in steps:
        product = dq_fk.dq_multiply(product, step)
    steps.append(dq_fk.dq_quaternion_conjugate(dq_fk.dq_normalize(product)))
    return steps


def test_a_million_compositions_stay_unit_under_the_policy():
    steps = cycle_of_motions(seed=42)
    pose = dq_fk.IDENTITY
    worst = 0.0
    for n in range(1, STEPS + 1):
        pose = dq_fk.dq_multiply(pose, steps[(n - 1) % CYCLE])
        if n % RENORMALIZE_EVERY == 0:      # the policy, at its worst point
            worst = max(worst, unit_error(pose))
            pose = dq_fk.dq_normalize(pose)
    worst = max(worst, unit_error(pose))
    assert worst < UNIT, f"{worst:.2e} after {RENORMALIZE_EVERY} products"
    assert STEPS % CYCLE == 0   # whole cycles: the exact answer is the identity
    assert dq_fk.dq_equal(pose, dq_fk.IDENTITY, atol=1e-9)


# A rotation of 2.5 rad about (0, 0.6, 0.8), each component to 15 digits.
ROUNDED_ROTATION = (0.315322362395269, 0.0, 0.569390771613352, 0.759187695484469)
DRIFT_RTOL = 0.05   # the products' own rounding is ~1e-3 of the drift


def test_without_the_policy_the_error_grows_past_its_bound():
    step = dq_fk.dq_from_rotation_translation(np.array(ROUNDED_ROTATION),
                                              np.array([0.1, -0.2, 0.3]))
    assert tuple(step[:4]) == ROUNDED_ROTATION
    delta = sum(Fraction(c) ** 2 for c in ROUNDED_ROTATION) - 1   # exact
    assert delta != 0
    pose = dq_fk.IDENTITY
    drift, errors = {}, {}
    for n in range(1, UNCHECKED + 1):
        pose = dq_fk.dq_multiply(pose, step)
        if n in (RENORMALIZE_EVERY, UNCHECKED):
            drift[n] = float(np.dot(pose[:4], pose[:4])) - 1.0
            errors[n] = unit_error(pose)
    for n, measured in drift.items():
        expected = float((1 + delta) ** n - 1)
        assert abs(measured - expected) <= DRIFT_RTOL * abs(expected), (n, measured, expected)
    assert errors[RENORMALIZE_EVERY] < UNIT, errors
    assert errors[UNCHECKED] > 10 * UNIT, errors


def test_dq_normalize_makes_a_drifted_pose_unit_and_keeps_it_close():
    rng = np.random.default_rng(7)
    for _ in range(200):
        dq = dq_fk.dq_from_rotation_translation(
            dq_fk.quat_from_axis_angle(rng.normal(size=3), rng.uniform(-3, 3)),
            rng.normal(size=3))
        drifted = dq * (1 + 1e-6 * rng.normal()) + 1e-6 * rng.normal(size=8)
        assert unit_error(drifted) > 1e-8
        fixed = dq_fk.dq_normalize(drifted)
        r, d = fixed[:4], fixed[4:]
        assert abs(np.linalg.norm(r) - 1.0) <= 4e-16
        assert abs(np.dot(r, d)) <= 4e-16 * max(1.0, np.linalg.norm(d))
        assert np.abs(fixed - dq).max() <= 1e-5 * max(1.0, np.abs(dq).max())
        # a unit dual quaternion stays what it is
        assert np.abs(dq_fk.dq_normalize(dq) - dq).max() <= 1e-15 * max(1.0, np.abs(dq).max())
