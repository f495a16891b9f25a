"""The closed form's batch (kinematics/closed_form_batch.py) against each
target alone (``every_solution``, one compiled call of its own: its
kernel, check and turns in other code, no chunks): the chunks' blocks at
their boundaries, targets without a solution between targets with many,
each of the batch's paths (the turns written at once; their ranges then a
second pass, UR5-like; the first when a target has more turns than its
room, then the second), and two batches at once on two threads. Both
backends; tolerances as test_closed_form_call's ``LAST_BITS``."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from dq_fk.kinematics import closed_form_batch
from test_closed_form_call import BACKENDS, LAST_BITS, lirl15, targets


def with_holes(chain, count, seed):
    """``count`` targets, every 7th out of reach (its translation 40 times
    as far: no solution) and two at the start of the batch."""
    dq = targets(chain, count, seed)
    far = np.zeros(count, dtype=bool)
    far[::7] = far[1] = True
    dq[far, 4:] *= 40.0
    return dq, far


def one_by_one(chain, dq, respect_limits, backend):
    """The batch's answer as each target alone gives it."""
    ones = [chain.closed_form.every(d, None, respect_limits, backend) for d in dq]
    return (np.concatenate([one.q for one in ones]),
            np.concatenate([one.code for one in ones]),
            np.concatenate([np.column_stack([one.position_error, one.rotation_error])
                            for one in ones]),
            np.concatenate([np.full(len(one), k) for k, one in enumerate(ones)]))


def same_as(batch, expected, backend):
    q, code, errors, target = expected
    assert batch.q.shape == q.shape and batch.q.flags.c_contiguous
    np.testing.assert_array_equal(batch.target, target)
    np.testing.assert_array_equal(batch.code, code)
    np.testing.assert_allclose(batch.q, q, rtol=0, atol=LAST_BITS[backend])
    np.testing.assert_allclose(np.column_stack([batch.position_error, batch.rotation_error]),
                               errors, rtol=0, atol=LAST_BITS[backend])


# (2,139: from PARALLEL_MIN on every core, 6 chunks on 2 cores, of 356 or 357)
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("count", [closed_form_batch.PARALLEL_MIN - 1, 2139])
@pytest.mark.parametrize("path", ["at once", "ranges", "too many turns"])
def test_a_batch_with_targets_out_of_reach_is_each_target_alone(backend, count, path,
                                                                 monkeypatch):
    """Every path of the batch, on LIRL15 (joint 6's +-2 pi, joint 4's
    +-3.316 give turns), the chunks' blocks one after another in the list
    whatever the targets out of reach between them."""
    chain = lirl15()
    dq, far = with_holes(chain, count, seed=31)
    if path == "ranges":
        monkeypatch.setattr(closed_form_batch, "SPARE", 0)
    elif path == "too many turns":   # (room for 8 a target, LIRL15 has up to 32)
        monkeypatch.setattr(closed_form_batch, "rows_per_target", lambda *limits: 8)
    for respect_limits in (True, False):
        batch = chain.ik_all(dq, respect_limits=respect_limits, backend=backend)
        same_as(batch, one_by_one(chain, dq, respect_limits, backend), backend)
        assert batch.targets == count
        assert not np.isin(np.flatnonzero(far), batch.target).any()
    assert len(batch) > 2 * (~far).sum()


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_arm_with_many_turns_goes_by_the_ranges(backend):
    """+-2 pi on every joint (5,832 solutions a target at most, beyond
    ``SPARE``): the ranges' path, its second pass on every core."""
    chain = lirl15([(-2 * np.pi, 2 * np.pi)] * 6)
    assert closed_form_batch.rows_per_target(chain.lower_limits, chain.upper_limits,
                                             True) > closed_form_batch.SPARE
    dq, _ = with_holes(chain, 150, seed=32)
    batch = chain.ik_all(dq, backend=backend)
    same_as(batch, one_by_one(chain, dq, True, backend), backend)
    assert len(batch) > 100 * 150


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_batches_at_once_are_each_alone(backend):
    """Two threads, each a batch on every core (its own kept arrays,
    ``closed_form_scratch``), on the two paths: each batch's answer as
    alone."""
    chains = [lirl15(), lirl15([(-2 * np.pi, 2 * np.pi)] * 6)]
    batches = [with_holes(chain, 600 if k else 1500, seed=33 + k)[0]
               for k, chain in enumerate(chains)]
    alone = [chain.ik_all(dq, backend=backend) for chain, dq in zip(chains, batches)]
    with ThreadPoolExecutor(2) as pool:
        for _ in range(3):
            for solutions, expected in zip(pool.map(
                    lambda pair: pair[0].ik_all(pair[1], backend=backend),
                    zip(chains, batches)), alone):
                np.testing.assert_array_equal(solutions.q, expected.q)
                np.testing.assert_array_equal(solutions.target, expected.target)
                np.testing.assert_array_equal(solutions.code, expected.code)
