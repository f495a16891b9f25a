"""The baselines bench/jacobian_bench.py measures dq_fk's Jacobians against,
written as well as we can write them.

* ``MatrixJacobianBatch``: the geometric Jacobian of a standard DH chain of
  revolute joints from homogeneous matrices in numpy, structure of arrays
  over chunks that stay in cache: ``fk_baselines.MatrixBatch``'s frames
  (constants precomputed, structural zeros skipped, buffers reused), and
  per joint ``i`` the textbook column ``(z_{i-1} x (t - p_{i-1}), z_{i-1})``
  from the z axis and origin of frame ``i - 1``, every product into a
  preallocated buffer.
* ``KdlJacobian``: PyKDL's ``ChainJntToJacSolver``, q in, a ``(6, n)`` numpy
  array out, the solver, the joint array and the Jacobian made once; and
  its call alone (``solve_only``).
"""

import numpy as np

from fk_baselines import MatrixBatch, kdl_chain


class MatrixJacobianBatch(MatrixBatch):
    """Geometric Jacobians ``(N, 6, n)`` (base frame, linear rows first) of
    ``(N, n)`` configurations."""

    def __init__(self, chain, chunk=4096):
        super().__init__(chain, chunk)
        if any(j.type != "revolute" for j in chain.joints):
            raise ValueError("MatrixJacobianBatch: revolute joints only")
        # z axis and origin of frames 0..n-1 (frame 0: the base), the tool point
        self.axes = np.zeros((3, self.n, chunk))
        self.origins = np.zeros((3, self.n, chunk))
        self.axes[2, 0] = 1.0
        self.tool = np.empty((3, chunk))
        self.arm = np.empty((3, self.n, chunk))
        self.product = np.empty((self.n, chunk))
        self.columns = np.empty((6, self.n, chunk))

    def __call__(self, q):
        count = len(q)
        out = np.empty((count, 6, self.n))
        columns = q.T   # a strided view, as in MatrixBatch
        for start in range(0, count, self.chunk):
            stop = min(start + self.chunk, count)
            c = stop - start
            self._chunk(columns[:, start:stop], None, c)
            self._jacobian(c)
            # (6, n, c) -> (c, 6, n): one strided copy per chunk
            out[start:stop] = np.moveaxis(self.columns[:, :, :c], 2, 0)
        return out

    def _keep(self, i, m, out):
        c = m[0].shape[0]
        if i + 1 < self.n:   # frame i: joint i+1's axis and a point on it
            for r in range(3):
                np.copyto(self.axes[r, i + 1, :c], m[4 * r + 2])
                np.copyto(self.origins[r, i + 1, :c], m[4 * r + 3])
        else:                # the last frame: the tool point
            for r in range(3):
                np.copyto(self.tool[r, :c], m[4 * r + 3])

    def _jacobian(self, c):
        z, p = self.axes[:, :, :c], self.origins[:, :, :c]
        arm, product, out = self.arm[:, :, :c], self.product[:, :c], self.columns[:, :, :c]
        np.subtract(self.tool[:, None, :c], p, out=arm)
        for k, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):   # v = z x (t - p)
            np.multiply(z[a], arm[b], out=out[k])
            np.multiply(z[b], arm[a], out=product)
            out[k] -= product
        np.copyto(out[3:], z)


class KdlJacobian:
    """PyKDL's ChainJntToJacSolver on the chain; None without PyKDL."""

    def __new__(cls, chain):
        try:
            import PyKDL
        except ImportError:
            return None
        self = super().__new__(cls)
        self.chain = kdl_chain(PyKDL, chain)   # the solver keeps only a reference
        self.solver = PyKDL.ChainJntToJacSolver(self.chain)
        self.n = len(chain.joints)
        self.q = PyKDL.JntArray(self.n)
        self.jacobian = PyKDL.Jacobian(self.n)
        self.entries = [(r, c) for r in range(6) for c in range(self.n)]
        return self

    def __call__(self, q):
        """The (6, n) Jacobian of one configuration, as a numpy array."""
        for i, value in enumerate(q):
            self.q[i] = value
        self.solver.JntToJac(self.q, self.jacobian)
        jacobian = self.jacobian
        return np.array([jacobian[e] for e in self.entries]).reshape(6, self.n)

    def solve_only(self):
        """The solver's call alone, the joint array already filled."""
        self.solver.JntToJac(self.q, self.jacobian)
