"""What comes before and after the closed-form kernel, on floats: the input
check of targets (``unit_target``, ``unit_targets``) and every turn of the
solutions (``every_turn``). Compiled like the kernel (``closed_form_numba``)."""

import math

import numpy as np

TWO_PI = 2.0 * math.pi
NEAR = 6.28   # under 2 pi by more than rounding: a limit this near has no second turn


def every_turn(q, lower, upper):
    """Every ``q + 2 pi k`` (whole ``k`` per joint) within the limits, for
    each row of ``q (M, 6)``: ``(values (K, 6), row of q of each (K,))``,
    each row's turns in increasing order, the last joint fastest. A joint
    with an infinite limit keeps its value alone."""
    low, counts, total = turn_ranges(q, lower, upper)
    values = np.empty((total, 6))
    source = np.empty(total, dtype=np.int64)
    write_turns(q, q.shape[0], low, counts, values, source, 0)
    return values, source


def turn_ranges(q, lower, upper):
    """``every_turn``'s turns: per row of ``q`` and joint the first and how
    many, ``(low (M, 6), counts (M, 6), total)``."""
    low = np.zeros((q.shape[0], 6))
    counts = np.zeros((q.shape[0], 6), dtype=np.int64)
    return low, counts, ranges_into(q, q.shape[0], lower, upper, low, counts)


def ranges_into(q, rows, lower, upper, low, counts):
    """``turn_ranges`` of the first ``rows`` rows of ``q`` into ``low`` and
    ``counts``: the total. (A count of rows, not a slice of ``q``: numba
    compiles a slice as a strided array, its loops not vectorised.)"""
    total = 0
    for k in range(rows):
        total += fitting(q, k, lower, upper, low, counts, k)
    return total


def fitting(q, k, lower, upper, low, counts, row):
    """The turns of solution ``q[k]`` within ``lower, upper``
    (``turn_range``) into ``low[row], counts[row]``: how many (the joints
    after the first without one left as they were: the count 0 either way)."""
    product = 1
    for i in range(6):
        low[row, i], counts[row, i] = turn_range(q[k, i], lower[i], upper[i])
        product *= counts[row, i]
        if not product:   # (LIRL15's 42% of solutions, mostly by joints 1 to 3)
            break
    return product


def turn_range(value, lower, upper):
    """``(first, how many)`` of the whole turns ``k`` that put ``value + 2 pi
    k`` within ``lower, upper``; an infinite limit: ``(0, 1)``."""
    below, above = lower - value, upper - value
    inside = (below <= 0.0) & (0.0 <= above)
    # (the test first that most joints pass or fail always, LIRL15's but
    # joints 4 and 6: no turn but 0 can fit, and both quotients below are in
    # (-1, 1): the same answer, without their two divisions; and no branch
    # on being within the limits, not predictable: 0.82x the time)
    if (-NEAR < below) & (above < NEAR):
        return 0.0, int(inside)
    if math.isinf(below) or math.isinf(above):
        return 0.0, 1
    first = math.ceil(below / TWO_PI)
    last = math.floor(above / TWO_PI)
    if inside:   # (its turns rounded out of them)
        first, last = min(first, 0.0), max(last, 0.0)
    return first, max(int(last - first) + 1, 0)


def write_turns(q, rows, low, counts, values, source, start):
    """The turns (``turn_ranges``) of each of the first ``rows`` rows ``k``
    of ``q`` into ``values`` from row ``start``, ``k`` into ``source``.
    From the last joint (the fastest) to the first, the rows written so far
    are copied once a further turn of the joint, that joint's value set
    (UR5's ~460 rows a target: 0.66x the time of an odometer row by row;
    each value worked out as ``every_turn`` says, the same bits)."""
    n = start
    for k in range(rows):
        product = 1
        for i in range(6):
            product *= counts[k, i]
        if not product:
            continue
        for i in range(6):
            values[n, i] = q[k, i] + TWO_PI * low[k, i]
        block, i = 1, 5
        while block < product:
            for t in range(1, counts[k, i]):
                value, to = q[k, i] + TWO_PI * (low[k, i] + t), n + t * block
                for r in range(block):
                    for j in range(6):
                        values[to + r, j] = values[n + r, j]
                    values[to + r, i] = value
            block *= counts[k, i]
            i -= 1
        for m in range(n, n + product):
            source[m] = k
        n += product


def unit_target(dq, slack, farthest, out):
    """``inverse_kinematics.target_poses`` on one dual quaternion, fast:
    ``dq`` normalised into ``out`` if it is finite, within ``slack`` of unit
    and ``farthest`` (m) of the base; else False (that function then says
    what is wrong)."""
    taken, unit = normalised(dq[0], dq[1], dq[2], dq[3], dq[4], dq[5], dq[6], dq[7], slack,
                             farthest)
    for i in range(8):
        out[i] = unit[i]
    return taken


def unit_targets(dqs, slack, farthest, out):
    """``unit_target`` on each row of ``dqs (N, 8)`` into ``out``: all taken?
    (Every row, no view of one: a view costs numba two atomic reference
    counts: 0.3x the time of ``unit_target`` on each.)"""
    taken = True
    for n in range(dqs.shape[0]):
        ok, unit = normalised(dqs[n, 0], dqs[n, 1], dqs[n, 2], dqs[n, 3], dqs[n, 4],
                              dqs[n, 5], dqs[n, 6], dqs[n, 7], slack, farthest)
        taken &= ok
        for i in range(8):
            out[n, i] = unit[i]
    return taken


def normalised(a0, a1, a2, a3, b0, b1, b2, b3, slack, farthest):
    """``(taken?, the dual quaternion normalised)`` of ``unit_target``."""
    nr = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    dot = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3
    dual = math.sqrt(b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3)
    total = a0 + a1 + a2 + a3 + b0 + b1 + b2 + b3   # (not finite if one is not)
    taken = (abs(total) < math.inf) & (abs(nr - 1.0) <= slack) & (abs(dot) <= slack) & \
        (2.0 * dual <= farthest)
    if not taken:   # (nothing worked out of a value not finite, or of 0)
        return False, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    dot /= nr * nr
    c0, c1, c2, c3 = a0 / nr, a1 / nr, a2 / nr, a3 / nr
    return taken, (c0, c1, c2, c3, b0 / nr - dot * c0, b1 / nr - dot * c1, b2 / nr - dot * c2,
                   b3 / nr - dot * c3)
