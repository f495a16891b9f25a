"""The damped-least-squares search compiled around one model's kernel.

``render_dls(program, name)`` compiles ``dls_kernel``'s functions (``njit``)
into one module with the program's ``ik_step`` (``numba_backend.
single_source``), loaded like the generated kernels (``numba_backend.load``:
a file named by its hash in the cache folder, numba's cache next to it), so
a model seen before loads its solver from disk. ``CompiledSearch`` runs it:
the first seed of every target in one compiled call, then random seeds in
blocks for the targets still open, many targets on every core; or one
target from one seed, its input checks compiled too. numba itself is
imported only by the module loaded, when the numba backend runs.
"""

import inspect
import re

import numpy as np

from . import closed_form_io, dls_kernel, dls_linear, numba_backend

DECORATOR = "@njit(cache=True, nogil=True)"
# The search's own functions may fuse and reorder sums (the normal
# equations' dot products vectorise); without 'nnan' and 'ninf' its tests
# for NaN, infinity and a positive pivot stay exact.
FAST = "@njit(cache=True, nogil=True, fastmath={'contract', 'reassoc'})"
SEED_BLOCK = 8
"""Random seeds a target still open gets per compiled call: most targets
converge from their first or second seed, and a block of 8 puts an
unreachable target's 200 seeds in 25 calls."""
PARALLEL_MIN = 32
"""From this many targets the search runs on every core: one solve costs
tens of microseconds, a thread's hand-over a few."""
SHARES_PER_CORE = 8
"""Targets converge in a few steps or fail after hundreds: small shares,
taken as the cores come free, keep every core busy to the end."""


def render_dls(program, name):
    """The compiled search around ``program`` (a ``jacobians.IK_STEP``
    program), as a ``CompiledSearch``."""
    functions = re.sub(r"^from \.\w+ import .*\n", "", "\n\n".join(
        inspect.getsource(part) for part in (dls_kernel, dls_linear, closed_form_io.unit_target,
                                             closed_form_io.normalised)),
        flags=re.MULTILINE)
    source = (f"# dq_fk kernel {name}: generated, do not edit.\n"
              f"from numba import njit\n\n"
              # (a constant: the loops over the joints and the 6 x 6 unroll)
              f"DOF = {len(program.inputs) - 8}\n\n"
              + re.sub(r"^def ", FAST + "\ndef ", functions, flags=re.MULTILINE)
              + "\n\nfrom math import cos, sin, isfinite  # (for ik_step)\n\n\n"
              + numba_backend.single_source(program, "ik_step", DECORATOR))
    return CompiledSearch(numba_backend.load(source, name), source)


class CompiledSearch:
    """One model's compiled search: ``search``, ``single`` and ``poses``."""

    def __init__(self, module, source):
        self._search = module.search
        self._one = module.solve_one
        self._poses = module.poses
        self.source = source

    def single(self, lower, upper, revolute, settings, slack, farthest):
        """``one(target, q0)``: ``target`` (a float array (8,)) from ``q0``
        (n,) alone, in one compiled call (``dls_kernel.solve_one``), with
        these limits, joints' kinds and settings: ``(out, iterations)``
        where that converges (``out``: ``q``, then the errors as
        ``dls_kernel.SIZE, POSITION, ROTATION`` order them, then the tool
        pose), else None."""
        model = np.concatenate([lower, upper, np.asarray(revolute, dtype=float), settings,
                                [slack, farthest]])
        size, solve, empty = dls_kernel.one_size(len(lower)), self._one, np.empty

        def one(target, q0):
            out = empty(size)
            steps = solve(target, q0, model, out)
            return None if steps < 0 else (out, steps)
        return one

    def search(self, goal, first, lower, upper, revolute, settings, seeds, draw):
        """Every target's best pose from up to ``seeds`` seeds: ``first (N,
        n)``, then ``draw(count, block)`` ``(count, block, n)`` for the
        ``count`` targets still open; ``settings`` as ``dls_kernel`` orders
        them. ``(q (N, n), errors (N, 3) (dls_kernel.SIZE, POSITION,
        ROTATION), converged (N,), seeds tried (N,), iterations)``, the
        iterations counted as the numpy backend does: per round of seeds,
        the most any target made."""
        # (copies: writable and contiguous whatever came, so that one
        # compiled version serves every call)
        count, dof = first.shape
        goal = np.array(goal, dtype=float)
        limits = [np.array(v, dtype=float) for v in (lower, upper)]
        revolute = np.array(revolute, dtype=np.bool_)
        settings = np.array(settings, dtype=float)
        q, errors = np.empty((count, dof)), np.full((count, 3), np.inf)
        converged = np.zeros(count, dtype=np.bool_)
        tried = np.zeros(count, dtype=np.int64)
        rows = np.arange(count, dtype=np.int64)
        starts = np.array(first, dtype=float).reshape(count, 1, dof)
        used, iterations = 0, 0
        while True:
            steps = np.zeros(starts.shape[:2], dtype=np.int64)
            numba_backend.in_parallel(
                lambda a, b: self._search(rows[a:b], goal, starts[a:b], *limits, revolute,
                                          settings, q, errors, converged, tried,
                                          steps[a:b]),
                len(rows), PARALLEL_MIN, SHARES_PER_CORE)
            iterations += int(steps.max(axis=0).sum())
            used += starts.shape[1]
            rows = rows[~converged[rows]]
            if not rows.size or used >= seeds:
                return q, errors, converged, tried, iterations
            starts = np.array(draw(rows.size, min(SEED_BLOCK, seeds - used)), dtype=float)

    def poses(self, q):
        """The tool poses ``(N, 8)`` at ``q (N, n)``."""
        reached = np.empty((q.shape[0], 8))
        self._poses(np.array(q, dtype=float), reached)
        return reached
