"""The baselines that bench/fk_bench.py measures dq_fk against, written as
well as we can write them.

* ``MatrixBatch``: homogeneous 3x4 matrices in numpy, structure of arrays
  over chunks that stay in cache: the constant parts of each DH matrix
  (cos and sin of alpha, a, d, the theta offset) precomputed, alpha's
  structural zeros (alpha of 0 or +-pi/2) and zero lengths skipped, the
  product of the running transform with each DH matrix written out entry by
  entry and factored (``a*cos(theta)`` and ``a*sin(theta)`` come from one
  product), every operation into a preallocated buffer, the joint values
  read as a strided view (no transposed copy), chunks of 8192 (its fastest). ``all_frames``
  writes every link's frame, like ``fk_all``.
* ``MatrixLoop``: the same 3x4 product on Python floats for one
  configuration, position and quaternion out.
* ``KdlChain``: PyKDL's ``ChainFkSolverPos_recursive``, q in, position and
  quaternion out, the solver, the joint array and the frame made once.
"""

import math

import numpy as np

ZERO = 1e-15    # cos(pi/2) is 6e-17 in floats: a structural zero


def dh_rows(chain):
    """``(theta_offset, d, a, cos alpha, sin alpha)`` of each joint, exact zeros kept."""
    rows = []
    for joint in chain.joints:
        ca, sa = math.cos(joint.alpha), math.sin(joint.alpha)
        ca = 0.0 if abs(ca) < ZERO else ca
        sa = 0.0 if abs(sa) < ZERO else sa
        rows.append((joint.theta_offset, joint.d, joint.a, ca, sa))
    return rows


class MatrixBatch:
    """Forward kinematics of ``(N, n)`` configurations as ``(N, 3, 4)``
    (or ``(N, n, 3, 4)`` with ``all_frames``) homogeneous transforms."""

    def __init__(self, chain, chunk=8192, all_frames=False):
        self.rows = dh_rows(chain)
        self.n = len(self.rows)
        self.chunk = chunk
        self.all_frames = all_frames
        self.offsets = np.array([r[0] for r in self.rows])[:, None]
        self.theta = np.empty((self.n, chunk))
        self.cos = np.empty((self.n, chunk))
        self.sin = np.empty((self.n, chunk))
        self.m = [np.empty(chunk) for _ in range(12)]      # running transform
        self.new = [np.empty(chunk) for _ in range(12)]
        self.u = np.empty(chunk)
        self.t = np.empty(chunk)

    def __call__(self, q):
        count = len(q)
        shape = (count, self.n, 3, 4) if self.all_frames else (count, 3, 4)
        out = np.empty(shape)
        columns = q.T   # a strided view: cheaper than a transposed copy
        for start in range(0, count, self.chunk):
            stop = min(start + self.chunk, count)
            self._chunk(columns[:, start:stop], out[start:stop], stop - start)
        return out

    def _chunk(self, q, out, c):
        theta, cos, sin = self.theta[:, :c], self.cos[:, :c], self.sin[:, :c]
        np.add(q, self.offsets, out=theta)
        np.cos(theta, out=cos)
        np.sin(theta, out=sin)
        m = [b[:c] for b in self.m]
        new = [b[:c] for b in self.new]
        u, t = self.u[:c], self.t[:c]
        for i, (_, d, a, ca, sa) in enumerate(self.rows):
            ct, st = cos[i], sin[i]
            if i == 0:
                self._first(m, ct, st, d, a, ca, sa)
            else:
                for r in range(3):
                    self._row(m[4 * r:4 * r + 4], new[4 * r:4 * r + 4], ct, st,
                              d, a, ca, sa, u, t)
                m, new = new, m
            self._keep(i, m, out)

    def _keep(self, i, m, out):
        """Frame ``i`` (``m``: the 12 entries of its 3x4 matrix, buffers that
        the next frame overwrites) into ``out``, if it is wanted there."""
        if self.all_frames or i == self.n - 1:
            target = out[:, i] if self.all_frames else out
            for k in range(12):
                target[:, k // 4, k % 4] = m[k]

    @staticmethod
    def _first(m, ct, st, d, a, ca, sa):
        """The first DH matrix itself: row 2 is constant."""
        np.copyto(m[0], ct)
        np.multiply(st, -ca, out=m[1])
        np.multiply(st, sa, out=m[2])
        np.multiply(ct, a, out=m[3])
        np.copyto(m[4], st)
        np.multiply(ct, ca, out=m[5])
        np.multiply(ct, -sa, out=m[6])
        np.multiply(st, a, out=m[7])
        m[8][...], m[9][...], m[10][...], m[11][...] = 0.0, sa, ca, d

    @staticmethod
    def _row(old, new, ct, st, d, a, ca, sa, u, t):
        """One row of ``old @ A``, A the DH matrix of (theta, d, a, alpha):

        ``n0 = r0 ct + r1 st``, ``u = r1 ct - r0 st``,
        ``n1 = ca u + sa r2``, ``n2 = ca r2 - sa u``, ``n3 = a n0 + d r2 + r3``.
        """
        r0, r1, r2, r3 = old
        n0, n1, n2, n3 = new
        np.multiply(r0, ct, out=n0)
        np.multiply(r1, st, out=t)
        n0 += t
        np.multiply(r1, ct, out=u)
        np.multiply(r0, st, out=t)
        u -= t
        if sa == 0.0:                     # alpha = 0 or pi: no mixing with r2
            np.multiply(u, ca, out=n1)
            np.multiply(r2, ca, out=n2)
        elif ca == 0.0:                   # alpha = +-pi/2
            np.multiply(r2, sa, out=n1)
            np.multiply(u, -sa, out=n2)
        else:
            np.multiply(u, ca, out=n1)
            np.multiply(r2, sa, out=t)
            n1 += t
            np.multiply(r2, ca, out=n2)
            np.multiply(u, sa, out=t)
            n2 -= t
        if a != 0.0:
            np.multiply(n0, a, out=n3)
            n3 += r3
        else:
            np.copyto(n3, r3)
        if d != 0.0:
            np.multiply(r2, d, out=t)
            n3 += t


class MatrixLoop:
    """A 3x4 homogeneous transform on Python floats, one link at a time."""

    def __init__(self, chain):
        self.rows = dh_rows(chain)

    def __call__(self, q):
        cos, sin = math.cos, math.sin
        r00, r01, r02, px = 1.0, 0.0, 0.0, 0.0
        r10, r11, r12, py = 0.0, 1.0, 0.0, 0.0
        r20, r21, r22, pz = 0.0, 0.0, 1.0, 0.0
        for qi, (offset, d, a, ca, sa) in zip(q, self.rows):
            theta = qi + offset
            ct, st = cos(theta), sin(theta)
            u0, u1, u2 = r01 * ct - r00 * st, r11 * ct - r10 * st, r21 * ct - r20 * st
            r00, r10, r20 = r00 * ct + r01 * st, r10 * ct + r11 * st, r20 * ct + r21 * st
            px, py, pz = a * r00 + d * r02 + px, a * r10 + d * r12 + py, a * r20 + d * r22 + pz
            r01, r02 = ca * u0 + sa * r02, ca * r02 - sa * u0
            r11, r12 = ca * u1 + sa * r12, ca * r12 - sa * u1
            r21, r22 = ca * u2 + sa * r22, ca * r22 - sa * u2
        return (px, py, pz), quaternion_of(r00, r01, r02, r10, r11, r12, r20, r21, r22)


def quaternion_of(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """(w, x, y, z) of a rotation matrix, Shepperd's branch on the largest."""
    trace = r00 + r11 + r22
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        return (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s)
    if r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        return ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s)
    if r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        return ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s)
    s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
    return ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s)


def kdl_chain(PyKDL, chain):
    """The ``PyKDL.Chain`` of a standard DH chain (joint offsets in the frames)."""
    kdl = PyKDL.Chain()
    for joint in chain.joints:
        kind = PyKDL.Joint.RotZ if joint.type == "revolute" else PyKDL.Joint.TransZ
        kdl.addSegment(PyKDL.Segment(PyKDL.Joint(kind), PyKDL.Frame.DH(
            joint.a, joint.alpha, joint.d, joint.theta_offset)))
    return kdl


class KdlChain:
    """PyKDL's recursive position solver on the chain; None without PyKDL."""

    def __new__(cls, chain):
        try:
            import PyKDL
        except ImportError:
            return None
        self = super().__new__(cls)
        self.kdl = PyKDL
        self.chain = kdl_chain(PyKDL, chain)   # the solver keeps only a reference
        self.solver = PyKDL.ChainFkSolverPos_recursive(self.chain)
        self.q = PyKDL.JntArray(len(chain.joints))
        self.frame = PyKDL.Frame()
        return self

    def __call__(self, q):
        """Position and quaternion (x, y, z, w) of one configuration."""
        for i, value in enumerate(q):
            self.q[i] = value
        self.solver.JntToCart(self.q, self.frame)
        p = self.frame.p
        return (p[0], p[1], p[2]), self.frame.M.GetQuaternion()

    def solve_only(self):
        """The solver's call alone, the joint array already filled."""
        self.solver.JntToCart(self.q, self.frame)
