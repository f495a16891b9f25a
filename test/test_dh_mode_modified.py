"""The transform publisher in DH mode with modified-DH (Craig) tables.

The tables: the Panda's (test/config/panda_mdh.yaml, with a pedestal and a
flange) and seeded random ones with prismatic joints. Each URDF is written
by ``dq-fk urdf`` here (``python -m dq_fk urdf``), then the node's core
(``TransformPublisher`` in DH mode, the table and that URDF) takes random
joint states. What it publishes, the moving frames of the message and the
fixed frames of /tf_static, composed from the root as tf composes them,
must put every DH frame ``link_i`` and ``tool0`` where the modified-DH
matrix oracle (test/oracle.py: ``mdh_matrix``, the rows written out in
oracle.py or here, not read from the YAML by dq_fk) puts them, within 1e-9;
so must the pose the node prints. The rostest arm_mdh_dh_mode.test runs the
same table through the node beside robot_state_publisher.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from dq_fk import KinematicTree, load_dh_table
from dq_fk.ros.transform_publisher import TransformPublisher
from oracle import (PANDA_MDH_BASE, PANDA_MDH_ROWS, PANDA_MDH_TOOL, chain_matrices,
                    matrix_of_dq, rot_x, rot_z, trans)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PANDA = os.path.join(HERE, "config", "panda_mdh.yaml")
TOLERANCE = 1e-9


def urdf_of(table, folder):
    """The URDF ``dq-fk urdf`` writes for ``table``."""
    output = os.path.join(folder, os.path.basename(table).replace(".yaml", ".urdf"))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    result = subprocess.run([sys.executable, "-m", "dq_fk", "urdf", "--dh", table,
                             "--output", output], env=env, capture_output=True, text=True,
                            timeout=120, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    return output


def composed(transforms):
    """Every frame in the root, from (parent, child, dq) edges, as tf composes them."""
    parent_of = {child: (parent, matrix_of_dq(dq)) for parent, child, dq in transforms}
    roots = {parent for parent, _, _ in transforms} - set(parent_of)
    assert len(roots) == 1, roots

    def pose(frame):
        if frame not in parent_of:
            return np.eye(4)
        parent, matrix = parent_of[frame]
        return pose(parent) @ matrix
    return {frame: pose(frame) for frame in parent_of}


def check_table(table, rows, base, tool, folder, seed):
    chain = load_dh_table(table)
    assert chain.convention == "modified"
    tree = KinematicTree.from_file(urdf_of(table, folder))
    publisher = TransformPublisher(tree, chain)
    fixed = publisher.fixed_transforms()
    rng = np.random.default_rng(seed)
    for k in range(50):
        q = rng.uniform(chain.lower_limits, chain.upper_limits)
        t = 1.0 + k
        update = publisher.update(chain.joint_names, q.tolist(), t, t)
        assert len(update.transforms) == chain.dof, update.warnings
        frames = composed(fixed + update.transforms)
        expected = [base @ m for m in chain_matrices(rows, q, "modified")]
        for i, m in enumerate(expected, start=1):
            np.testing.assert_allclose(frames[f"link_{i}"], m, rtol=0, atol=TOLERANCE,
                                       err_msg=f"link_{i} at {q}")
        np.testing.assert_allclose(frames["tool0"], expected[-1] @ tool, rtol=0,
                                   atol=TOLERANCE)
        # the printed pose: the chain product (eq. 18) at the latest positions
        np.testing.assert_allclose(matrix_of_dq(publisher.pose_of("tool0")),
                                   expected[-1] @ tool, rtol=0, atol=TOLERANCE)


def test_the_panda_in_dh_mode_puts_every_frame_where_the_oracle_does(tmp_path):
    check_table(PANDA, PANDA_MDH_ROWS, PANDA_MDH_BASE, PANDA_MDH_TOOL, str(tmp_path), seed=5)


def random_table(rng, dof):
    """Rows (type, theta_offset, d, a, alpha), and their YAML in mm and degrees."""
    rows, lines = [], []
    for i in range(dof):
        kind = "prismatic" if rng.uniform() < 0.35 else "revolute"
        theta, alpha = rng.uniform(-math.pi, math.pi, 2)
        d, a = rng.uniform(-0.5, 0.5, 2)
        rows.append((kind, theta, d, a, alpha))
        lower, upper = (-0.3, 0.4) if kind == "prismatic" else (-2.5, 2.5)
        limits = (f"lower: {lower * 1000!r}, upper: {upper * 1000!r}" if kind == "prismatic"
                  else f"lower: {math.degrees(lower)!r}, upper: {math.degrees(upper)!r}")
        lines.append(f"  - {{name: j{i + 1}, type: {kind}, theta_offset: "
                     f"{math.degrees(theta)!r}, d: {d * 1000!r}, a: {a * 1000!r}, "
                     f"alpha: {math.degrees(alpha)!r}, {limits}}}")
    return rows, lines


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_modified_tables_with_prismatic_joints(tmp_path, seed):
    rng = np.random.default_rng(seed)
    rows, lines = random_table(rng, dof=int(rng.integers(2, 8)))
    table = tmp_path / f"random_{seed}.yaml"
    table.write_text("robot: random_mdh\nconvention: modified\n"
                     "units: {length: mm, angle: deg}\n"
                     "base: {xyz: [100, -200, 300], rpy: [0, 0, 30]}\n"
                     "tool: {xyz: [0, 0, 50], rpy: [90, 0, 0]}\n"
                     "joints:\n" + "\n".join(lines) + "\n")
    base = trans(0.1, -0.2, 0.3) @ rot_z(math.radians(30))
    tool = trans(0.0, 0.0, 0.05) @ rot_x(math.radians(90))
    check_table(str(table), rows, base, tool, str(tmp_path), seed=seed)
