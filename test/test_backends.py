"""Every kernel on both backends, numba and numpy, against the matrix oracles.

The rest of the suite runs on the numpy backend (test/conftest.py); here each
output of each model kind (standard and modified DH with revolute and
prismatic joints, a base and a tool; a URDF tree with branches, fixed,
prismatic, continuous and mimic joints) is computed by both backends, one
configuration and a batch, and compared with test/oracle.py's 4x4 matrices.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import dq_fk
from dq_fk import DHChain, DHJoint, KinematicTree, ModifiedDHChain
from dq_fk.algebra import backend as backends
from dq_fk.kinematics.kernels import kernel_set, numba_backend
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_dq, matrix_of_pose
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BRANCHY = os.path.join(HERE, "urdf", "branchy.urdf")
TOL = 1e-12
BACKENDS = ["numpy", "numba"]

if not backends.numba_available():   # (a skip fails in CI: test/conftest.py)
    pytest.skip("numba is not installed (apt-get install python3-numba)",
                allow_module_level=True)

MIXED_ROWS = [("revolute", 0.3, 0.2, 0.1, -math.pi / 2),
              ("prismatic", -0.4, 0.05, 0.3, math.pi / 3),
              ("revolute", 0.0, 0.0, 0.25, 0.0),
              ("revolute", 1.1, -0.1, 0.0, math.pi / 2)]


def chain_of(rows, kind):
    joints = [DHJoint(f"j{i}", t, th, d, a, al, lower=-2.0, upper=2.0)
              for i, (t, th, d, a, al) in enumerate(rows)]
    return kind(joints, name=f"{kind.__name__}_test")


MODELS = {
    "lirl15": (lambda: chain_of(LIRL15_ROWS, DHChain), LIRL15_ROWS, "standard"),
    "standard_prismatic": (lambda: chain_of(MIXED_ROWS, DHChain), MIXED_ROWS, "standard"),
    "modified_prismatic": (lambda: chain_of(MIXED_ROWS, ModifiedDHChain), MIXED_ROWS,
                           "modified"),
}


def configurations(count, dof, seed):
    return np.random.default_rng(seed).uniform(-2.0, 2.0, (count, dof))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("model", sorted(MODELS))
def test_chain_kernels_match_the_matrix_oracle(model, backend):
    make, rows, convention = MODELS[model]
    chain = make()
    q = configurations(257, chain.dof, seed=11)
    tool, frames = chain.fk(q, backend=backend), chain.fk_all(q, backend=backend)
    positions, quaternions = chain.pose(q, backend=backend)
    assert tool.shape == (257, 8) and frames.shape == (257, chain.dof, 8)
    assert positions.shape == (257, 3) and quaternions.shape == (257, 4)
    # a batch small enough to be run row by row gives the same poses
    np.testing.assert_allclose(chain.fk(q[:5], backend=backend), tool[:5], rtol=0, atol=1e-15)
    for k in range(len(q)):
        expected = chain_matrices(rows, q[k], convention)
        np.testing.assert_allclose(matrix_of_dq(tool[k]), expected[-1], atol=TOL)
        for i in range(chain.dof):
            np.testing.assert_allclose(matrix_of_dq(frames[k, i]), expected[i], atol=TOL)
        w, x, y, z = quaternions[k]
        np.testing.assert_allclose(matrix_of_pose(positions[k], (x, y, z, w)),
                                   expected[-1], atol=TOL)
        # one configuration: an array, a list, and the tuples of pose
        for given in (q[k], list(q[k])):
            np.testing.assert_allclose(matrix_of_dq(chain.fk(given, backend=backend)),
                                       expected[-1], atol=TOL)
            single = chain.fk_all(given, backend=backend)
            np.testing.assert_allclose(matrix_of_dq(single[-1]), expected[-1], atol=TOL)
        position, quaternion = chain.pose(q[k], backend=backend)
        assert isinstance(position, tuple) and isinstance(quaternion, tuple)
        np.testing.assert_allclose(position, positions[k], rtol=0, atol=TOL)
        np.testing.assert_allclose(quaternion, quaternions[k], rtol=0, atol=TOL)


@pytest.mark.parametrize("backend", BACKENDS)
def test_chain_base_and_tool_on_both_backends(backend):
    base = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 0, 1], 0.7), [0.1, -0.2, 0.3])
    tool = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([1, 1, 0], -0.4), [0.0, 0.0, 0.12])
    joints = chain_of(LIRL15_ROWS, DHChain).joints
    chain = DHChain(joints, base=base, tool=tool)
    q = configurations(40, 6, seed=3)
    got = chain.fk(q, backend=backend)
    positions, quaternions = chain.pose(q, backend=backend)
    for k in range(len(q)):
        expected = (matrix_of_dq(base) @ chain_matrices(LIRL15_ROWS, q[k])[-1]
                    @ matrix_of_dq(tool))
        np.testing.assert_allclose(matrix_of_dq(got[k]), expected, atol=TOL)
        w, x, y, z = quaternions[k]
        np.testing.assert_allclose(matrix_of_pose(positions[k], (x, y, z, w)),
                                   expected, atol=TOL)
        position, quaternion = chain.pose(q[k], backend=backend)
        np.testing.assert_allclose(np.concatenate([position, quaternion]),
                                   np.concatenate([positions[k], quaternions[k]]),
                                   rtol=0, atol=TOL)


@pytest.mark.parametrize("backend", BACKENDS)
def test_tree_kernels_match_the_matrix_oracle(backend):
    with open(BRANCHY, encoding="utf-8") as stream:
        oracle = MatrixURDF(stream.read())
    tree = KinematicTree.from_file(BRANCHY)
    q = configurations(200, len(tree.joint_names), seed=5)
    batch = tree.fk(q, backend=backend)
    moving = tree.joint_transforms(tree.movable_positions(q), backend=backend)
    assert moving.shape == (200, len(tree.movable_joints), 8)
    for k in range(len(q)):
        expected = oracle.link_poses(dict(zip(tree.joint_names, q[k])))
        single = tree.fk(q[k], backend=backend)
        for i, link in enumerate(tree.link_names):
            np.testing.assert_allclose(matrix_of_dq(batch[k, i]), expected[link], atol=TOL)
            np.testing.assert_allclose(matrix_of_dq(single[i]), expected[link], atol=TOL)
        one = tree.joint_transforms(tree.movable_positions(q[k]), backend=backend)
        for i, joint in enumerate(tree.movable_joints):
            relative = np.linalg.inv(expected[joint.parent]) @ expected[joint.child]
            np.testing.assert_allclose(matrix_of_dq(moving[k, i]), relative, atol=TOL)
            np.testing.assert_allclose(matrix_of_dq(one[i]), relative, atol=TOL)


def long_chain(links):
    return ('<robot name="long"><link name="l0"/>' + "".join(
        f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
        f'<child link="l{i}"/><origin xyz="0.01 0.002 0" rpy="0 0.1 0.05"/>'
        f'<axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/>'
        f'</joint>' for i in range(1, links + 1)) + "</robot>")


def test_a_model_too_large_to_compile_quickly_runs_on_numpy_kernels(tmp_path, monkeypatch):
    """LLVM takes 10-30 ms a statement: a 60-link chain's poses would take a
    minute or more to compile; under ``COMPILE_MAX`` the numba backend
    gives them by the numpy backend's kernels, at once, and right."""
    path = tmp_path / "long.urdf"
    path.write_text(long_chain(60))
    tree = KinematicTree.from_file(str(path))
    assert not tree._kernels.compiles("links")

    def never(program, name):
        raise AssertionError(f"compiled {name}, {len(program.live())} statements")
    monkeypatch.setitem(kernel_set._RENDER, "numba", never)
    q = configurations(40, len(tree.joint_names), seed=9)
    single, batch = tree.fk(q[3], backend="numba"), tree.fk(q, backend="numba")
    oracle = MatrixURDF(path.read_text())
    for k, pose in ((3, single), (3, batch[3]), (39, batch[39])):
        expected = oracle.link_poses(dict(zip(tree.joint_names, q[k])))
        np.testing.assert_allclose(matrix_of_dq(pose[-1]), expected["l60"], atol=TOL)
    # a small one still compiles
    small = tmp_path / "short.urdf"
    small.write_text(long_chain(3))
    assert KinematicTree.from_file(str(small))._kernels.compiles("links")


@pytest.mark.parametrize("backend", BACKENDS)
def test_position_and_orientation_of_batches_match_the_oracle(backend, monkeypatch):
    monkeypatch.setattr(backends, "cached_default", lambda: backend)
    chain = chain_of(LIRL15_ROWS, DHChain)
    q = configurations(1000, 6, seed=8).reshape(10, 100, 6)
    dq = chain.fk(q, backend=backend)
    positions, quaternions = dq_fk.position(dq), dq_fk.orientation(dq)
    assert positions.shape == (10, 100, 3) and quaternions.shape == (10, 100, 4)
    for index in [(0, 0), (3, 57), (9, 99)]:
        w, x, y, z = quaternions[index]
        np.testing.assert_allclose(
            matrix_of_pose(positions[index], (x, y, z, w)),
            chain_matrices(LIRL15_ROWS, q[index])[-1], atol=TOL)
    # one pose and a small batch take the general formula: the same numbers
    np.testing.assert_allclose(dq_fk.position(dq[3, 57]), positions[3, 57],
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(dq_fk.position(dq[:2, :3]), positions[:2, :3],
                               rtol=0, atol=1e-15)


# The backends differ in their trigonometry (numpy's against the compiled
# batch's own, each within an ulp of libm): about 12 ulps of 1 m at most
# after a LIRL15 product.
BACKENDS_AGREE = 4e-15


def test_a_batch_large_enough_for_every_core_equals_chunk_by_chunk():
    chain = chain_of(LIRL15_ROWS, DHChain)
    count = numba_backend.PARALLEL_MIN + 3 * numba_backend.BATCH_CHUNK + 7
    q = configurations(count, 6, seed=2)
    compiled = chain.fk(q, backend="numba")
    one_thread = numba_backend.PARALLEL_MIN - 1   # the most one thread takes
    chunks = [chain.fk(q[s:s + one_thread], backend="numba")
              for s in range(0, count, one_thread)]
    np.testing.assert_array_equal(compiled, np.concatenate(chunks))
    reference = chain.fk(q, backend="numpy")
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=BACKENDS_AGREE)
    picks = [0, numba_backend.BATCH_CHUNK - 1, numba_backend.BATCH_CHUNK, count - 1]
    for k in picks:
        np.testing.assert_allclose(matrix_of_dq(compiled[k]),
                                   chain_matrices(LIRL15_ROWS, q[k])[-1], atol=TOL)


@pytest.mark.parametrize("backend", BACKENDS)
def test_read_only_configurations(backend):
    """Arrays a caller cannot write to (a trajectory's samples, np.broadcast_to)
    are inputs like any other: the compiled kernels refused them."""
    chain = chain_of(LIRL15_ROWS, DHChain)
    q = configurations(50, 6, seed=12)
    q.flags.writeable = False
    batch, single = chain.fk(q, backend=backend), chain.fk(q[7], backend=backend)
    position, quaternion = chain.pose(q[7], backend=backend)
    everywhere = chain.fk(np.broadcast_to(q[7], (3, 6)), backend=backend)
    for pose in (batch[7], single, everywhere[2]):
        np.testing.assert_allclose(matrix_of_dq(pose), chain_matrices(LIRL15_ROWS, q[7])[-1],
                                   atol=TOL)
    np.testing.assert_allclose(np.concatenate([position, quaternion]),
                               np.concatenate([dq_fk.position(single),
                                               dq_fk.orientation(single)]), atol=TOL)


def test_bad_input_gets_the_same_message_on_both_backends():
    chain = chain_of(LIRL15_ROWS, DHChain)
    for backend in BACKENDS:
        with pytest.raises(dq_fk.InputError, match="joint 'j2' is NaN or Inf"):
            chain.fk(np.array([0, 0, np.nan, 0, 0, 0.0]), backend=backend)
        with pytest.raises(dq_fk.InputError, match="expected 6 joint values"):
            chain.fk(np.zeros(5), backend=backend)
        # finite values whose sum overflows: the compiled check hands them on
        values = np.array([1e308, 1e308, 0, 0, 0, 0.0])
        assert chain.fk(values, backend=backend).shape == (8,)
    with pytest.raises(dq_fk.InputError, match="backend: 'fortran' is not one of"):
        chain.fk(np.zeros(6), backend="fortran")


def test_numba_missing_is_a_clear_message(monkeypatch):
    monkeypatch.setattr(backends, "numba_available", lambda: False)
    with pytest.raises(dq_fk.InputError, match="numba is not installed"):
        backends.check_backend("numba")


def _python(code, **env):
    """``code`` in a new interpreter; a variable given as None is unset."""
    environment = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"), **env)
    environment = {k: v for k, v in environment.items() if v is not None}
    return subprocess.run([sys.executable, "-c", code], env=environment,
                          capture_output=True, text=True, timeout=300)


PROBE = ("import sys, numpy as np, dq_fk\n"
         "chain = dq_fk.DHChain.from_yaml(%r)\n"
         "print(chain.fk(np.zeros(6)).round(12).tolist())\n"
         "print('numba' in sys.modules)\n") % os.path.join(ROOT, "config", "lirl15_dh.yaml")


def test_the_environment_variable_forces_either_backend(tmp_path):
    cache = str(tmp_path / "cache")
    numpy_run = _python(PROBE, DQ_FK_BACKEND="numpy", DQ_FK_CACHE_DIR=cache)
    numba_run = _python(PROBE, DQ_FK_BACKEND="numba", DQ_FK_CACHE_DIR=cache)
    assert numpy_run.returncode == 0 and numba_run.returncode == 0, (
        numpy_run.stderr, numba_run.stderr)
    assert numpy_run.stdout.splitlines()[1] == "False"   # numba never imported
    assert numba_run.stdout.splitlines()[1] == "True"
    assert numpy_run.stdout.splitlines()[0] == numba_run.stdout.splitlines()[0]
    bad = _python(PROBE, DQ_FK_BACKEND="fortran")
    assert bad.returncode != 0 and "DQ_FK_BACKEND" in bad.stderr


def test_compiled_kernels_are_kept_on_disk_keyed_by_their_source(tmp_path):
    cache = tmp_path / "cache"
    # (NUMBA_CACHE_DIR, set to measure an AVX2 machine on another, would
    # move numba's machine code away from the source it was compiled from)
    unset = dict(NUMBA_CACHE_DIR=None)
    first = _python(PROBE, DQ_FK_BACKEND="numba", DQ_FK_CACHE_DIR=str(cache), **unset)
    assert first.returncode == 0, first.stderr
    folder = cache / "kernels"
    sources = sorted(p.name for p in folder.glob("*.py"))
    compiled = sorted(p.name for p in (folder / "__pycache__").iterdir())
    assert sources and any(name.endswith(".nbc") for name in compiled)
    for name in sources:   # the file name is the hash of what it holds
        text = (folder / name).read_text()
        assert "generated, do not edit" in text
    second = _python(PROBE, DQ_FK_BACKEND="numba", DQ_FK_CACHE_DIR=str(cache), **unset)
    assert second.returncode == 0 and second.stdout == first.stdout, second.stderr
    # the second process loaded what the first compiled: nothing new written
    assert sorted(p.name for p in folder.glob("*.py")) == sources
    assert sorted(p.name for p in (folder / "__pycache__").iterdir()) == compiled


def test_a_cache_that_cannot_be_used_still_gives_compiled_kernels(monkeypatch, tmp_path):
    monkeypatch.setenv("DQ_FK_CACHE_DIR", str(tmp_path))
    real, calls = numba_backend._execute, []

    def refuse_the_cache(module_name, path):
        calls.append(path)
        if len(calls) <= 2:    # the cache entry and its second try both fail
            raise RuntimeError("cannot cache function 'single': no locator available")
        return real(module_name, path)

    monkeypatch.setattr(numba_backend, "_execute", refuse_the_cache)
    rows = [("revolute", 0.1, 0.2, 0.3, 0.4), ("prismatic", 0.5, 0.6, 0.7, 0.8)]
    chain = chain_of(rows, DHChain)     # a program no cache has seen
    q = configurations(5, 2, seed=1)
    got = chain.fk(q, backend="numba")
    assert len(calls) == 3 and not calls[-1].startswith(str(tmp_path))
    for k in range(len(q)):
        np.testing.assert_allclose(matrix_of_dq(got[k]), chain_matrices(rows, q[k])[-1],
                                   atol=TOL)


def test_a_process_can_choose_its_backend():
    code = ("import sys, numpy as np, dq_fk\n"
            "from dq_fk.algebra import backend\n"
            "backend.choose('numpy')\n"
            "dq_fk.DHChain.from_yaml(%r).fk(np.zeros((3, 6)))\n"
            "print(backend.cached_default(), 'numba' in sys.modules)\n"
            % os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    result = _python(code, DQ_FK_BACKEND="auto")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["numpy", "False"]
