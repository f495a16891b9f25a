"""Which backend computes: numba (compiled) when it is importable, or numpy.

``DQ_FK_BACKEND`` (``auto``, ``numba`` or ``numpy``) forces a choice for the
process, ``choose`` makes one in code; the evaluating calls of the models
also take ``backend=``. With ``numpy`` numba is never imported.
"""

import functools
import importlib.util
import os

from .errors import InputError

BACKEND_ENV = "DQ_FK_BACKEND"
BACKENDS = ("numba", "numpy")


@functools.lru_cache(maxsize=None)
def numba_available():
    """Is numba importable here?"""
    return importlib.util.find_spec("numba") is not None


def default_backend():
    """The backend that ``backend=None`` means, from ``DQ_FK_BACKEND``."""
    choice = os.environ.get(BACKEND_ENV, "auto") or "auto"
    if choice == "auto":
        return "numba" if numba_available() else "numpy"
    if choice not in BACKENDS:
        raise InputError(f"{BACKEND_ENV}={choice!r}: expected auto, "
                         f"{', '.join(BACKENDS)}")
    return check_backend(choice)


def check_backend(backend):
    """``backend`` (None: the default) if it runs here, else ``InputError``."""
    if backend is None:
        return cached_default()
    if backend not in BACKENDS:
        raise InputError(f"backend: {backend!r} is not one of "
                         f"{', '.join(BACKENDS)} (or {BACKEND_ENV}=auto)")
    if backend == "numba" and not numba_available():
        raise InputError("backend numba: numba is not installed (Debian: "
                         "apt-get install python3-numba)")
    return backend


_CHOSEN = []


def choose(backend):
    """Make ``backend`` what ``backend=None`` means in this process."""
    _CHOSEN[:] = [check_backend(backend)]
    cached_default.cache_clear()


@functools.lru_cache(maxsize=None)
def cached_default():
    """The process's backend: the one chosen, else ``default_backend()``."""
    return _CHOSEN[0] if _CHOSEN else default_backend()
