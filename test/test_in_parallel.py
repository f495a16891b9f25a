"""``numba_backend.in_parallel``: every item in exactly one share, what the
shares returned in their order, a failure raised in the caller, and work
that runs batches on the same pool finishing (its unstarted helpers
cancelled, not waited for). Checked by counting, with plain Python work."""

import threading

import numpy as np
import pytest

from dq_fk.kinematics.kernels.numba_backend import in_parallel


@pytest.mark.parametrize("count, shares_per_core", [(10, 1), (1000, 4), (7, 5)])
def test_every_item_once_and_the_results_in_share_order(count, shares_per_core):
    seen = np.zeros(count, dtype=int)
    lock = threading.Lock()

    def work(start, stop):
        with lock:
            seen[start:stop] += 1
        return start, stop
    results = in_parallel(work, count, 2, shares_per_core, "test_in_parallel")
    np.testing.assert_array_equal(seen, 1)
    assert results[0][0] == 0 and results[-1][1] == count
    assert all(a[1] == b[0] for a, b in zip(results, results[1:]))


def test_below_the_minimum_one_call():
    assert in_parallel(lambda a, b: (a, b), 5, 6, 4, "test_in_parallel") == [(0, 5)]


def test_a_failing_share_raises_in_the_caller():
    def work(start, stop):
        if start <= 500 < stop:
            raise ValueError("share 500")
        return stop - start
    with pytest.raises(ValueError, match="share 500"):
        in_parallel(work, 1000, 2, 4, "test_in_parallel")


def test_work_that_runs_batches_on_the_same_pool_finishes():
    """(On a pool whose threads each waited for work queued behind them,
    this never finished: here within a deadline.)"""
    results = []

    def outer(start, stop):
        return sum(in_parallel(lambda a, b: b - a, 100, 2, 3, "test_in_parallel_nested"))
    caller = threading.Thread(target=lambda: results.extend(
        in_parallel(outer, 64, 2, 4, "test_in_parallel_nested")), daemon=True)
    caller.start()
    caller.join(timeout=30)
    assert not caller.is_alive(), "in_parallel nested on one pool did not finish in 30 s"
    assert results and results == [100] * len(results)
