"""The carriers' matrices that place the FCL objects: one formula, two runs.

``exact._matrix`` (Python floats, the batch path) and
``compiled_matrices.matrices`` (numba, one configuration's path) both run
``dual_quaternion.matrix_rows``. The oracle is a 4x4 product written here,
``T(t) Rz(a) Ry(b) Rx(c)`` (test/oracle.py's matrices), its dual quaternion
by test/oracle.py's ``dq_of_matrix``. The two runs must give the same numbers to
the bit, so that a clearance of one configuration and the batch's place the
bodies alike.
"""

import math

import numpy as np
import pytest

from dq_fk.collision.exact import _matrix
from oracle import dq_of_matrix, rot_x, rot_y, rot_z, trans

SEED = 1919
COUNT = 300
TOLERANCE = 1e-12    # unit rotations, translations up to 3 m


def _poses():
    """``(dq (N, 8), matrices (N, 4, 4))`` of seeded random poses."""
    rng = np.random.default_rng(SEED)
    matrices = np.array([trans(*t) @ rot_z(a) @ rot_y(b) @ rot_x(c) for a, b, c, *t in
                         zip(*rng.uniform(-math.pi, math.pi, (3, COUNT)),
                             *rng.uniform(-3, 3, (3, COUNT)))])
    return np.array([dq_of_matrix(m) for m in matrices]), matrices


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
