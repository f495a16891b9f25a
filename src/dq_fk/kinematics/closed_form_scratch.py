"""The arrays the closed form's kernel writes a batch into
(``ClosedForm.raw``), kept by each thread for its next batch."""

import threading

import numpy as np

MOST = 8   # solutions per target before the turns

KEEP = 8192
"""Targets up to which a thread keeps the kernel's output arrays for its
next batch (``scratch``; 1,360 bytes a target): a batch's fresh arrays
are pages the allocator took back from the system when the last batch's
were freed, each faulted in again when the kernel first writes it (some
2 us a page in this VM, the kernel's work on two targets)."""
_kept = threading.local()


def raw_arrays(count):
    """``ClosedForm.raw``'s outputs for ``count`` targets (``q, code,
    errors, count``, the turns' ranges ``low, counts``, then ``many``:
    ``closed_form_call.solved``)."""
    return (np.empty((count, MOST, 6)), np.empty((count, MOST), dtype=np.int64),
            np.empty((count, MOST, 2)), np.empty(count, dtype=np.int64),
            np.empty((count, MOST, 6)), np.empty((count, MOST, 6), dtype=np.int64),
            np.empty(count, dtype=np.int64))


def scratch(count):
    """``raw_arrays(count)`` kept by this thread (read only until its next
    batch) up to ``KEEP`` targets, else fresh."""
    arrays = getattr(_kept, "raw", None)
    if arrays is None or len(arrays[3]) < count:
        arrays = raw_arrays(count)
        if count <= KEEP:
            _kept.raw = arrays
    return tuple(a[:count] for a in arrays)
