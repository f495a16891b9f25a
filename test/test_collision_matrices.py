"""The carriers' matrices that place the FCL objects: one formula, two runs.

``exact._matrix`` (Python floats, the batch path) and
``compiled_matrices.matrices`` (numba, one configuration's path) both run
``dual_quaternion.matrix_rows``. The oracle is a 4x4 product written here:
``T(t) Rz(a) Ry(b) Rx(c)``, the dual quaternion of the same pose built with
a Hamilton product written here. The two runs must give the same numbers to
the bit, so that a clearance of one configuration and the batch's place the
bodies alike.
"""

import math

import numpy as np
import pytest

from dq_fk.collision.exact import _matrix

SEED = 1919
COUNT = 300
TOLERANCE = 1e-12    # unit rotations, translations up to 3 m


def _hamilton(p, q):
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array([pw * qw - px * qx - py * qy - pz * qz,
                     pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx,
                     pw * qz + px * qy - py * qx + pz * qw])


def _axis(angle, i):
    q = np.zeros(4)
    q[0], q[1 + i] = math.cos(angle / 2), math.sin(angle / 2)
    return q


def _rotation(angle, i):
    c, s = math.cos(angle), math.sin(angle)
    j, k = (i + 1) % 3, (i + 2) % 3
    m = np.eye(4)
    m[j, j], m[j, k], m[k, j], m[k, k] = c, -s, s, c
    return m


def _poses():
    """``(dq (N, 8), matrices (N, 4, 4))`` of seeded random poses."""
    rng = np.random.default_rng(SEED)
    dqs, matrices = [], []
    for a, b, c, *t in zip(*rng.uniform(-math.pi, math.pi, (3, COUNT)),
                           *rng.uniform(-3, 3, (3, COUNT))):
        r = _hamilton(_hamilton(_axis(a, 2), _axis(b, 1)), _axis(c, 0))
        dqs.append(np.concatenate([r, 0.5 * _hamilton([0.0, *t], r)]))
        m = _rotation(a, 2) @ _rotation(b, 1) @ _rotation(c, 0)
        m[:3, 3] = t
        matrices.append(m)
    return np.array(dqs), np.array(matrices)


def test_the_python_matrices_are_the_product_written_here():
    dqs, expected = _poses()
    for dq, m in zip(dqs, expected):
        matrix, (rotation, translation) = _matrix(dq)
        np.testing.assert_allclose(matrix, m, rtol=0, atol=TOLERANCE)
        assert matrix[3].tolist() == [0.0, 0.0, 0.0, 1.0]
        assert rotation == dq[:4].tolist()
        assert translation == matrix[:3, 3].tolist()


def test_the_compiled_matrices_are_the_python_ones_to_the_bit():
    pytest.importorskip("numba")
    from dq_fk.collision.compiled_matrices import matrices
    dqs, expected = _poses()
    out = np.full((len(dqs), 4, 4), np.nan)
    matrices(dqs, out)
    np.testing.assert_allclose(out, expected, rtol=0, atol=TOLERANCE)
    for k, dq in enumerate(dqs):
        assert out[k].tobytes() == _matrix(dq)[0].tobytes(), k
