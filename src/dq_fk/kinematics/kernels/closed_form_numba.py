"""The closed-form kernel compiled by numba, kept on disk.

``closed_form_kernel``'s (and ``closed_form_io``'s) own source with every
function compiled (``njit``), so that the calls between them are compiled
calls: one text for both backends, loaded like the generated kernels
(``numba_backend.load``: a file named by its hash, numba's cache next to
it). Imported only when the numba backend runs.
"""

import functools
import inspect
import re

from . import closed_form_kernel, numba_backend

DECORATOR = "@njit(cache=True, nogil=True, fastmath={'contract'})\n"


@functools.lru_cache(maxsize=None)
def compiled(module=closed_form_kernel):
    """``module`` (``closed_form_kernel`` or ``closed_form_io``) compiled."""
    source = inspect.getsource(module)
    source = "from numba import njit\n" + re.sub(r"^def ", DECORATOR + "def ", source,
                                                 flags=re.MULTILINE)
    return numba_backend.load(source, module.__name__.rpartition(".")[2])
