"""The generated kernels of one model, made on first use and kept.

A model (a DH chain, a kinematic tree) describes each of its outputs as a
``Program``; ``KernelSet`` renders it once per backend and evaluates it on one
configuration (the Python backend, floats) or a batch (the numpy backend, in
chunks). Models are immutable, so a kernel never goes stale.
"""

import numpy as np

from .numpy_backend import render_numpy, run_batch
from .python_backend import render_python

BACKENDS = {"python": render_python, "numpy": render_numpy}


class KernelSet:
    """Kernels of the programs that ``build(output)`` returns, by output name."""

    def __init__(self, build, name):
        self._build = build
        self._name = name
        self._programs = {}
        self._kernels = {}

    def kernel(self, output, backend):
        key = (output, backend)
        if key not in self._kernels:
            if output not in self._programs:
                self._programs[output] = self._build(output)
            self._kernels[key] = BACKENDS[backend](
                self._programs[output], f"{self._name}_{output}_{backend}")
        return self._kernels[key]

    def evaluate(self, output, values):
        """``output`` at ``values``: ``(width,)`` for ``(k,)``, ``(..., width)``
        for ``(..., k)``, where ``width`` is the program's output count."""
        if values.ndim == 1:
            return np.array(self.kernel(output, "python")(*values.tolist()))
        kernel = self.kernel(output, "numpy")
        width = self._programs[output].outputs
        flat = values.reshape(int(np.prod(values.shape[:-1])), values.shape[-1])
        return run_batch(kernel, flat, width).reshape(values.shape[:-1] + (width,))
