"""A million successive compositions stay unit under the renormalisation policy."""

import numpy as np

import dq_fk
from dq_fk.algebra.dual_quaternion import RENORMALIZE_EVERY

STEPS = 1_000_000
CYCLE = 64


def test_million_compositions_stay_unit_and_accurate():
    # A cycle of random motions whose product is the identity keeps the pose
    # in a bounded workspace, as a robot's is, so absolute errors mean
    # something; and every CYCLE steps the exact answer is the identity.
    rng = np.random.default_rng(42)
    steps = list(dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle(rng.normal(size=(CYCLE - 1, 3)),
                                   rng.uniform(-3, 3, CYCLE - 1)),
        rng.normal(scale=0.2, size=(CYCLE - 1, 3))))
    product = dq_fk.IDENTITY
    for step in steps:
        product = dq_fk.dq_multiply(product, step)
    steps.append(dq_fk.dq_quaternion_conjugate(dq_fk.dq_normalize(product)))
    pose = dq_fk.IDENTITY
    worst_norm = 0.0
    for n in range(1, STEPS + 1):
        pose = dq_fk.dq_multiply(pose, steps[(n - 1) % CYCLE])
        if n % RENORMALIZE_EVERY == 0:
            r, d = pose[:4], pose[4:]
            worst_norm = max(worst_norm, abs(np.dot(r, r) - 1.0), abs(np.dot(r, d)))
            pose = dq_fk.dq_normalize(pose)
    assert worst_norm < 1e-12, worst_norm
    assert STEPS % CYCLE == 0
    assert dq_fk.dq_equal(pose, dq_fk.IDENTITY, atol=1e-9)
