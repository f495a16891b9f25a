"""``ClosedForm.all``'s batch: every solution of every target in one list.

The first pass (``closed_form_call.solved``), chunk by chunk on every core,
runs the kernel on each target and writes its solutions at once, while
they are in cache. Where a target has at most ``SPARE`` solutions with
their turns (``rows_per_target``: LIRL15's 32, 8.4 on average), each chunk
writes them, turns and all, into arrays its thread keeps
(``closed_form_scratch``) from that many rows a target of the chunk's
start, and numpy copies the chunks' blocks into one list (``listed``). Else (UR5's
+-2 pi on every joint: 5,832 at most, 456 on average) each chunk writes
each solution once with its turns' ranges (``closed_form_scratch``) and a
second pass lists the turns (``gathered``), the result being mostly turns
written once."""

import math
import os

import numpy as np

from .closed_form_scratch import MOST, scratch

PARALLEL_MIN = 64
"""Targets from which a batch runs on every core: a target is ~1.5 us of
the kernel's work, starting the pool's threads some 50 us (the FK batches'
``numba_backend.PARALLEL_MIN`` is 16,384 configurations of ~50 ns)."""
CHUNK = 512
"""Targets of a chunk at most, in a large batch: the cores take the chunks
as they come free, so a core that other work holds takes fewer (a chunk
is ~1 ms of work, handing it to the pool some 20 us)."""
SPARE = 64
"""Rows a target the first pass may take in the result's arrays (their
untouched pages cost nothing): solutions with their turns up to this many
are written there at once."""
PARALLEL_ROWS = 1 << 17
"""Rows from which the second pass (``gathered``) runs on every core:
below, the copy costs less than the hand-over to the pool and back."""


def chunks(work, count, compiled):
    """``work(start, stop)`` over ``range(count)``: if ``compiled``, from
    ``PARALLEL_MIN`` targets on every core, the cores taking the chunks as
    they come free, on a pool of the closed form's own: what each returned."""
    if count < PARALLEL_MIN or not compiled:
        return [work(0, count)]
    from .kernels.numba_backend import in_parallel
    cores = os.cpu_count() or 1
    return in_parallel(work, count, PARALLEL_MIN, -(-count // (CHUNK * cores)),
                       "dq_fk_closed_form")


def rows_per_target(lower, upper, respect_limits):
    """The most solutions a target can have, its turns within ``lower,
    upper`` counted (a joint with limits ``w`` apart has at most ``w / 2 pi
    + 1`` turns; rounding may give one more, which ``solved`` finds)."""
    turns = 1
    for low, high in zip(lower, upper) if respect_limits else ():
        if math.isfinite(low) and math.isfinite(high):
            turns *= int((high - low) // (2 * math.pi)) + 1
    return MOST * turns


def every_solution(call, compiled, geometry, goal, prefer, checks, lower, upper,
                   respect_limits):
    """``(q (K, 6), code, errors (K, 2), target)`` of the targets ``goal (N,
    8)``, free angles from ``prefer (N, 6)``, by ``call`` (the module
    ``closed_form_call`` as it runs, ``compiled`` or not): each solution
    within ``lower, upper`` and every turn of it if ``respect_limits``;
    None if a solution fails the FK check (``checks``: position and
    rotation tolerances)."""
    count = len(goal)
    most = rows_per_target(lower, upper, respect_limits)
    for expand in (True, False) if most <= SPARE else (False,):
        rows = most if expand else MOST
        out = scratch(rows * count, 0 if expand or not respect_limits else MOST * count)
        done = chunks(lambda a, b: (a,) + call.solved(
            geometry, prefer[a:b], goal[a:b], *checks, lower, upper, respect_limits, expand,
            a, *(o[rows * a:rows * b] for o in out[:4]),
            *(o[MOST * a:MOST * b] for o in out[4:])), count, compiled)
        if all(chunk[2] >= 0 for chunk in done):   # (else more turns than ``most``)
            break
    if not all(chunk[1] for chunk in done):
        return None
    return listed(call, compiled, out, done, rows, respect_limits and not expand)


def listed(call, compiled, out, done, rows, turns):
    """The second pass: the solutions the chunks ``done`` wrote into
    ``out`` from ``rows`` rows a target of their first, in one list: copied
    (numpy's ``memcpy``, ~6x a compiled loop's speed), or if ``turns``
    (their ranges written), each turn of each listed (``gathered``), a
    chunk's on one core (from ``PARALLEL_ROWS``), the cores taking them as
    they come free."""
    ends = [0]
    for chunk in done:
        ends.append(ends[-1] + chunk[3])
    total = ends[-1]
    # (one allocation, the four arrays in it: 0.1 us less, and its size,
    # which glibc's malloc then takes from the heap and keeps there, is that
    # of the whole answer: four, their sum beyond twice the largest, would be
    # handed back to the system at each free, and faulted in again at the
    # next batch, 0.2 us a target)
    block = np.empty(total * 10)
    result = (block[:6 * total].reshape(total, 6), block[6 * total:8 * total].reshape(total, 2),
              block[8 * total:9 * total].view(np.int64), block[9 * total:].view(np.int64))

    def work(first, last):
        for c in range(first, last):
            start, written = done[c][0], done[c][2]
            parts = tuple(r[ends[c]:ends[c + 1]] for r in result)
            if not turns:
                for part, o in zip(parts, out):
                    part[...] = o[rows * start:rows * start + written]
                continue
            call.gathered(*(o[rows * start:rows * start + written] for o in out[:4]),
                          *(o[MOST * start:MOST * start + written] for o in out[4:]),
                          written, *parts)
    if len(done) == 1 or not turns or total < PARALLEL_ROWS or not compiled:
        work(0, len(done))
    else:
        from .kernels.numba_backend import in_parallel
        in_parallel(work, len(done), 2, -(-len(done) // (os.cpu_count() or 1)),
                    "dq_fk_closed_form")
    q, errors, code, target = result
    return q, code, errors, target
