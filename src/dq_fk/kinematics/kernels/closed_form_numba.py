"""The closed-form kernel compiled by numba, kept on disk.

The own source of ``closed_form_trig``, ``closed_form_frames``,
``closed_form_kernel``, ``closed_form_solve``, ``closed_form_lanes``,
``closed_form_lanes_ur``, ``closed_form_io`` and
``closed_form_call``, in one module (their imports of each other left out)
with every function compiled (``njit``), so that the calls between them
are compiled calls: one text for both backends, loaded like the generated
kernels (``numba_backend.load``: a file named by its hash, numba's cache
next to it). Imported only when the numba backend runs.

The loops across targets of ``closed_form_lanes`` and
``closed_form_lanes_ur`` call copies of the helpers they use
(``HELPERS``, each named with ``COPY`` after it), compiled with
numba's ``error_model='numpy'`` (a division of the default model is a
branch that raises, and a loop with one is not vectorised), the larger
ones inlined by numba (``INLINE``: LLVM leaves them calls, which stop its
vectoriser too); ``solve`` and everything else keep the default model and
LLVM's own inlining (the same machine code as without the copies).
"""

import functools
import inspect
import re

from numba import types

from . import (closed_form_call, closed_form_frames, closed_form_io, closed_form_kernel,
               closed_form_lanes, closed_form_lanes_ur, closed_form_solve, closed_form_trig,
               numba_backend)

DECORATOR = "@njit(cache=True, nogil=True)\n"
VECTOR = "@njit(cache=True, nogil=True, error_model='numpy')\n"
INLINED = "@njit(cache=True, error_model='numpy', inline='always')\n"

MODULES = (closed_form_trig, closed_form_frames, closed_form_kernel, closed_form_solve,
           closed_form_io, closed_form_call)
HELPERS = tuple(getattr(closed_form_trig, name) for name in ("atan2",)) + tuple(
    getattr(closed_form_frames, name) for name in (
        "mul", "transpose", "apply", "stored", "compose", "pose_of", "wrap", "unit",
        "minus")) + tuple(getattr(closed_form_kernel, name) for name in (
            "link", "arm_fk", "fk_errors", "angle", "shoulder_at", "arm_plane", "elbow_cos",
            "elbow_sine", "elbow_offset", "elbow_branch", "wrist_tilt", "wrist_last",
            "flip")) + tuple(getattr(closed_form_solve, name) for name in (
                "tool_axes", "frame_four", "planar_wrist"))
INLINE = ("fk_errors", "angle", "pose_of", "compose", "arm_fk", "link", "flip",
          "wrist_tilt", "wrist_last", "candidate", "elbow_rows", "goal_at")
COPY = "_lanes"


@functools.lru_cache(maxsize=None)
def compiled():
    """The functions of every module of ``MODULES``, compiled, in one module,
    with ``closed_form_lanes`` and ``closed_form_lanes_ur`` on the copies of
    their helpers."""
    source = "\n\n".join(_text(inspect.getsource(m), DECORATOR) for m in MODULES)
    copies = "\n\n".join(_text(inspect.getsource(f), VECTOR) for f in HELPERS) + "\n\n" + \
        "\n\n".join(_text(inspect.getsource(m), VECTOR)
                    for m in (closed_form_lanes, closed_form_lanes_ur))
    for f in HELPERS:
        copies = re.sub(rf"\b{f.__name__}\(", f"{f.__name__}{COPY}(", copies)
    for name in INLINE:
        copies = re.sub(rf"^{re.escape(VECTOR)}def ({name}(?:{COPY})?)\(", INLINED + r"def \1(",
                        copies, flags=re.MULTILINE)
    return numba_backend.load(f"from numba import njit\n{source}\n\n{copies}", "closed_form")


def entry_point(function, count):
    """The compiled code of ``compiled()``'s ``function`` for ``count``
    contiguous float arrays (numba's ``compile`` returns it), to call
    without the dispatcher: nothing checks the arguments' types then, the
    caller does."""
    return function.compile((types.float64[::1],) * count)


def _text(source, decorator):
    """A module's or function's source without its imports of ours, each
    function under ``decorator``."""
    source = re.sub(r"^from \.\w* import \([^)]*\)\n|^from \.\w* import .*\n", "", source,
                    flags=re.MULTILINE)
    return re.sub(r"^def ", decorator + "def ", source, flags=re.MULTILINE)
