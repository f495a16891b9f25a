"""A chain's parameters cannot change after construction.

The kernels behind ``fk``, ``fk_all`` and ``pose`` are generated on first
use with the joints, base and tool folded in; a chain whose base could be
replaced or edited in place after a call would go on computing with the old
one. So a chain is immutable: assigning ``base``, ``tool`` or ``joints``
raises AttributeError, writing into the ``base`` or ``tool`` array raises
ValueError (read-only arrays), a joint is a frozen dataclass in a tuple,
and after every attempt ``fk`` is still the matrix oracle's (test/oracle.py)
for the parameters the chain was built with. A new placement is a new chain.
"""

import dataclasses
import math
import os

import numpy as np
import pytest

import dq_fk
from dq_fk import DHChain, ModifiedDHChain
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_dq, rot_z, trans

LIRL15_DH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                         "config", "lirl15_dh.yaml")
TOL = 1e-12
Q = [0.3, -0.4, 0.5, -0.6, 0.7, -0.8]
BASE = trans(0.1, -0.2, 0.3) @ rot_z(0.4)
TOOL = trans(0.0, 0.0, 0.15)


def placed_chain(kind=DHChain):
    lirl15 = DHChain.from_yaml(LIRL15_DH)
    base = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 0, 1], 0.4), [0.1, -0.2, 0.3])
    tool = dq_fk.dq_from_translation([0.0, 0.0, 0.15])
    return kind(lirl15.joints, base=base, tool=tool, name="placed")


def oracle_tool(rows, q, convention="standard", base=BASE, tool=TOOL):
    return base @ chain_matrices(rows, q, convention)[-1] @ tool


def assert_fk_is_the_oracle(chain, convention="standard"):
    np.testing.assert_allclose(matrix_of_dq(chain.fk(Q)),
                               oracle_tool(LIRL15_ROWS, Q, convention), atol=TOL)
    frames = chain.fk_all(Q)
    for i, m in enumerate(chain_matrices(LIRL15_ROWS, Q, convention)):
        np.testing.assert_allclose(matrix_of_dq(frames[i]), BASE @ m, atol=TOL)
    position, _ = chain.pose(Q)
    np.testing.assert_allclose(position, oracle_tool(LIRL15_ROWS, Q, convention)[:3, 3],
                               atol=TOL)


@pytest.mark.parametrize("kind, convention", [(DHChain, "standard"),
                                              (ModifiedDHChain, "modified")])
def test_base_tool_and_joints_cannot_change_after_a_call(kind, convention):
    chain = placed_chain(kind)
    assert_fk_is_the_oracle(chain, convention)          # the kernels exist now
    moved = dq_fk.dq_from_translation([5.0, 0.0, 0.0])
    for name in ("base", "tool"):
        with pytest.raises(AttributeError):
            setattr(chain, name, moved)
        with pytest.raises(ValueError, match="read-only"):
            getattr(chain, name)[0] = 0.5
        with pytest.raises(ValueError, match="read-only"):
            getattr(chain, name)[4:] += 1.0
        with pytest.raises(ValueError, match="read-only"):
            np.asarray(getattr(chain, name))[5] = 2.0
    with pytest.raises(AttributeError):
        chain.joints = chain.joints[:3]
    with pytest.raises(TypeError):
        chain.joints[0] = chain.joints[1]
    with pytest.raises(dataclasses.FrozenInstanceError):
        chain.joints[0].d = 1.0
    assert_fk_is_the_oracle(chain, convention)


def test_a_new_placement_is_a_new_chain_and_the_old_one_keeps_its_own():
    chain = placed_chain()
    assert_fk_is_the_oracle(chain)
    lifted = dq_fk.dq_from_translation([0.0, 0.0, 2.0])
    other = DHChain(chain.joints, base=lifted, tool=chain.tool, name="lifted")
    np.testing.assert_allclose(matrix_of_dq(other.fk(Q)),
                               oracle_tool(LIRL15_ROWS, Q, base=trans(0, 0, 2.0)), atol=TOL)
    assert_fk_is_the_oracle(chain)


def test_the_arrays_given_to_a_chain_are_copied():
    """Editing the caller's array after construction changes nothing."""
    base = np.array(dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 0, 1], 0.4), [0.1, -0.2, 0.3]))
    chain = DHChain(placed_chain().joints, base=base,
                    tool=dq_fk.dq_from_translation([0.0, 0.0, 0.15]))
    chain.fk(Q)
    base[:] = dq_fk.dq_from_translation([9.0, 9.0, 9.0])
    assert_fk_is_the_oracle(chain)
    assert math.isclose(chain.base[0], math.cos(0.2), abs_tol=1e-15)
