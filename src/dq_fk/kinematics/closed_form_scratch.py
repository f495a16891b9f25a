"""The arrays the closed form's first pass writes a batch's solutions and
their turns' ranges into where they have many turns
(``closed_form_batch``), kept by each thread for its next batch."""

import threading

import numpy as np

MOST = 8   # solutions per target before the turns

KEEP = 1 << 18
"""Rows up to which a thread keeps the first pass's arrays for its next
batch (``scratch``; 80 bytes a row, and 96 for the turns' ranges, of which
the pass touches those it writes: LIRL15's 8.4 rows a target, 680 bytes,
in room for 32; UR5's 7.1 with ranges, 1,250 bytes): a batch's fresh
arrays are pages the allocator took back from the system when the last
batch's were freed, each faulted in again when first written (some 2 us a
page in this VM, the kernel's work on two targets)."""
_kept = threading.local()


def raw_arrays(rows, ranges):
    """The first pass's arrays (``closed_form_call.solved``): ``rows`` of
    the solutions' ``q, errors, code, target``, and ``ranges`` of their
    turns' ranges ``low, counts``."""
    return (np.empty((rows, 6)), np.empty((rows, 2)), np.empty(rows, dtype=np.int64),
            np.empty(rows, dtype=np.int64), np.empty((ranges, 6)),
            np.empty((ranges, 6), dtype=np.int64))


def scratch(rows, ranges):
    """``raw_arrays(rows, ranges)`` kept by this thread (read only until its
    next batch) up to ``KEEP`` rows of each, else fresh."""
    arrays = getattr(_kept, "raw", None)
    if arrays is None or len(arrays[0]) < rows or len(arrays[4]) < ranges:
        arrays = raw_arrays(max(rows, len(arrays[0]) if arrays else 0),
                            max(ranges, len(arrays[4]) if arrays else 0))
        if len(arrays[0]) <= KEEP and len(arrays[4]) <= KEEP:
            _kept.raw = arrays
    return tuple(a[:rows] for a in arrays[:4]) + tuple(a[:ranges] for a in arrays[4:])
