"""The closed form's compiled paths around its kernel (issue 19's speed):
one target in one call (kernels/closed_form_call.py: ``every_solution``;
``chain.ik``'s nearest, ``nearest_solution``),
a batch's kernel pass counting and checking what it solved (``solved``),
a batch gathered, checked and turned in one call (``gathered``), the turns
counted (closed_form_io.every_turn) and a float batch's goal
(``unit_targets``), each against what it replaces, written here: numpy
indexing, every turn listed by ``itertools.product``, the goal by
``dq_normalize``. Both backends; tolerances stated where rounding enters.
"""

import itertools
import math
import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from dq_fk import DHChain, DHJoint, InputError
from dq_fk.algebra import backend as backends
from dq_fk.algebra.dual_quaternion import dq_normalize
from dq_fk.kinematics import closed_form_ik
from dq_fk.kinematics.kernels import closed_form_lanes_ur
from oracle import LIRL15_ROWS, dq_of_matrix, rot_x, trans

BACKENDS = ["numpy"] + (["numba"] if backends.numba_available() else [])
LIMITS = [(-2.967, 2.967), (-1.745, 2.705), (-2.618, 1.484), (-3.316, 3.316),
          (-2.182, 2.182), (-6.283, 6.283)]


def lirl15(limits=LIMITS):
    joints = [DHJoint(f"j{i + 1}", kind, theta, d, a, alpha, *limits[i])
              for i, (kind, theta, d, a, alpha) in enumerate(LIRL15_ROWS)]
    return DHChain(joints, base=dq_of_matrix(trans(0.3, -0.2, 0.5) @ rot_x(0.2)))


def targets(chain, count, seed):
    rng = np.random.default_rng(seed)
    return chain.fk(rng.uniform(chain.lower_limits, chain.upper_limits, (count, 6)))


LAST_BITS = {"numpy": 0.0, "numba": 0.0}
"""How far one target's call and a batch's may be apart (rad, m): none.
Both run the same IEEE operations, the batch's across targets
(``closed_form_lanes``, ``closed_form_lanes_ur``) too: the closed form fuses no multiply-add (with
``contract`` each entry point was LLVM's own, fused where it inlined the
kernel, 3e-17 to 4.4e-16 apart, and 2e-13 with the lanes)."""


def same(a, b, backend):
    """The same solutions (to ``LAST_BITS``), integer columns as integers."""
    assert a.q.shape == b.q.shape
    for name in ("code", "target"):
        assert getattr(a, name).dtype == np.int64 == getattr(b, name).dtype
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for name in ("q", "position_error", "rotation_error"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0,
                                   atol=LAST_BITS[backend])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("respect_limits", [True, False])
def test_one_target_in_one_call_is_the_general_path(backend, respect_limits):
    chain = lirl15()
    closed_form = chain.closed_form
    rng = np.random.default_rng(41)
    for k, dq in enumerate(targets(chain, 12, seed=4)):
        prefer = None if k % 2 else rng.uniform(-1, 1, 6)
        goal = closed_form.goal(dq, backend)[0]
        same(closed_form.every(dq, prefer, respect_limits, backend),
             closed_form.all(goal, prefer, respect_limits, backend), backend)


def kernel_output(closed_form, goal, prefer, backend):
    """The kernel's own answer on each target (``solve_batch``, as the
    backend runs it): ``(q (N, 8, 6), code, errors, count)``."""
    out = (np.zeros((len(goal), 8, 6)), np.zeros((len(goal), 8), dtype=np.int64),
           np.zeros((len(goal), 8, 2)), np.zeros(len(goal), dtype=np.int64))
    closed_form._run(backend, closed_form_lanes_ur).solve_batch(closed_form.geometry, prefer,
                                                                goal, *out)
    return out


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_batch_gathered_in_one_call_is_numpy_indexing(backend):
    chain = lirl15()
    closed_form = chain.closed_form
    goal = closed_form.goal(targets(chain, 30, seed=5), backend)[0]
    q, code, errors, count = kernel_output(closed_form, goal, np.zeros((30, 6)), backend)
    kept = np.arange(8)[None, :] < count[:, None]
    solutions = closed_form.all(goal, None, False, backend)
    np.testing.assert_array_equal(solutions.q, q[kept])
    np.testing.assert_array_equal(solutions.code, code[kept])
    np.testing.assert_array_equal(solutions.position_error, errors[kept][:, 0])
    np.testing.assert_array_equal(solutions.rotation_error, errors[kept][:, 1])
    np.testing.assert_array_equal(solutions.target, np.nonzero(kept)[0])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("count", [30, 2 * closed_form_ik.PARALLEL_MIN + 11])
def test_the_kernel_pass_counts_the_turns_and_checks_every_solution(backend, count,
                                                                     monkeypatch):
    """``closed_form_call.solved`` (one call, or in chunks on every core):
    each target's solutions with their turns within the limits are as many
    as listed here one by one from the kernel's; whether all passed is the
    worst of the kernel's errors against the check's tolerances, one a
    float below the worst sending the batch to the repair."""
    chain = lirl15()
    closed_form = chain.closed_form
    goal = closed_form.goal(targets(chain, count, seed=15), backend)[0]
    prefer = np.zeros((count, 6))
    q, _, errors, solutions = kernel_output(closed_form, goal, prefer, backend)
    lower, upper = chain.lower_limits, chain.upper_limits
    many = np.bincount(closed_form.all(goal, prefer, True, backend).target, minlength=count)
    for n in range(count):
        assert many[n] == sum(math.prod(
            sum(lower[i] <= v + 2 * math.pi * t <= upper[i] for t in range(-3, 4))
            for i, v in enumerate(row)) for row in q[n, :solutions[n]])
    assert many.sum() > 1.1 * solutions.sum()   # (joint 6's turns)
    worst = errors[np.arange(8)[None, :] < solutions[:, None]].max(axis=0)
    assert (worst > 0).all()
    repaired = []   # (the rows sent to the repair, which passes them as they are)
    monkeypatch.setattr(type(closed_form), "_repair", lambda self, goal, q, backend:
                        repaired.append(len(q)) or (q, np.zeros((len(q), 2))))
    for column, name in enumerate(("CHECK_POSITION", "CHECK_ROTATION")):
        original = getattr(closed_form_ik, name)
        for tolerance, passed in ((worst[column], True),
                                  (np.nextafter(worst[column], 0), False)):
            repaired.clear()
            monkeypatch.setattr(closed_form_ik, name, tolerance)
            closed_form.all(goal, prefer, True, backend)
            assert (not repaired) == passed
        monkeypatch.setattr(closed_form_ik, name, original)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("respect_limits", [True, False])
def test_a_batch_in_chunks_is_its_targets_one_by_one(backend, respect_limits):
    """From ``PARALLEL_MIN`` targets a batch runs in chunks (on every core,
    compiled): the same solutions (to ``LAST_BITS``), in target order, as
    each target alone (``every_solution``); joint 6's +-2 pi gives turns."""
    chain = lirl15()
    dq = targets(chain, 2 * closed_form_ik.PARALLEL_MIN + 11, seed=12)
    batch = chain.ik_all(dq, respect_limits=respect_limits, backend=backend)
    ones = [chain.ik_all(d, respect_limits=respect_limits, backend=backend) for d in dq]
    assert batch.targets == len(dq)
    assert len(batch) > len(dq) * (4 if respect_limits else 2)
    np.testing.assert_array_equal(batch.target, np.concatenate(
        [np.full(len(one), k) for k, one in enumerate(ones)]))
    np.testing.assert_array_equal(batch.code, np.concatenate([one.code for one in ones]))
    for name in ("q", "position_error", "rotation_error"):
        np.testing.assert_allclose(getattr(batch, name), np.concatenate(
            [getattr(one, name) for one in ones]), rtol=0, atol=LAST_BITS[backend])


@pytest.mark.parametrize("backend", BACKENDS)
def test_batches_one_after_another_and_on_two_threads_keep_their_answers(backend):
    """The kernel's arrays a thread keeps (``closed_form_scratch``) are not
    in any result: a batch's solutions stay as they were after the next
    batch, and batches solved at once on two threads are each the batch
    solved alone (compared with copies made before)."""
    chain = lirl15()
    first, second = (targets(chain, 2 * closed_form_ik.PARALLEL_MIN + k, seed=20 + k)
                     for k in (5, 9))
    alone = [chain.ik_all(d, backend=backend) for d in (first, second)]
    copies = [(a.q.copy(), a.code.copy(), a.position_error.copy(), a.target.copy())
              for a in alone]
    chain.ik_all(second[::-1].copy(), backend=backend)
    for solutions, (q, code, position, target) in zip(alone, copies):
        np.testing.assert_array_equal(solutions.q, q)
        np.testing.assert_array_equal(solutions.code, code)
        np.testing.assert_array_equal(solutions.position_error, position)
        np.testing.assert_array_equal(solutions.target, target)
    with ThreadPoolExecutor(2) as pool:
        together = [list(pool.map(lambda d: chain.ik_all(d, backend=backend), [first, second]))
                    for _ in range(3)]
    for both in together:
        for solutions, (q, code, position, target) in zip(both, copies):
            np.testing.assert_array_equal(solutions.q, q)
            np.testing.assert_array_equal(solutions.target, target)


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_turn_is_every_product_of_the_turns_that_fit(backend):
    closed_form = lirl15().closed_form
    every_turn = closed_form._run(backend, closed_form_ik.closed_form_io).every_turn
    rng = np.random.default_rng(8)
    q = rng.uniform(-math.pi, math.pi, (40, 6))
    q[0] = [math.pi, -3.0, 0.0, 1.0, 2.0, 3.0]
    lower = np.array([-math.pi, -7.0, -np.inf, -13.0, 0.5, -2 * math.pi])
    upper = np.array([math.pi, 7.0, np.inf, 13.0, 1.0, 4 * math.pi])
    values, source = every_turn(q, lower, upper)
    expected = []
    for k, row in enumerate(q):
        options = [[v] if math.isinf(lower[i]) else
                   [v + 2 * math.pi * t for t in range(-5, 6)
                    if lower[i] <= v + 2 * math.pi * t <= upper[i]]
                   for i, v in enumerate(row)]
        expected += [(k, combination) for combination in itertools.product(*options)]
    assert len(values) == len(expected)
    np.testing.assert_array_equal(source, [k for k, _ in expected])
    np.testing.assert_allclose(values, [c for _, c in expected], rtol=0, atol=1e-15)


def turns_by_division(value, lower, upper):
    """``(first, count)`` of the turns of ``value`` within the limits as
    ``ranges_into`` counted them before, by two divisions for every value."""
    if math.isinf(lower) or math.isinf(upper):
        return 0.0, 1
    first = math.ceil((lower - value) / (2 * math.pi))
    last = math.floor((upper - value) / (2 * math.pi))
    if lower <= value <= upper:
        first, last = min(first, 0), max(last, 0)
    return first, max(int(last - first) + 1, 0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_turns_counted_without_divisions_are_those_of_the_divisions(backend):
    """A joint whose limits are within 6.28 rad of the value on both sides
    (LIRL15's but joints 4 and 6) gets its turn by comparisons alone: the
    same first turn and count as the divisions, for values at the limits,
    at +-pi, a turn away from a limit and within rounding of 6.28."""
    io = lirl15().closed_form._run(backend, closed_form_ik.closed_form_io)
    rng = np.random.default_rng(17)
    tau, near = 2 * math.pi, 6.28
    limits = [(-2.967, 2.967), (-math.pi, math.pi), (-3.316, 3.316), (-6.283, 6.283),
              (0.5, 1.0), (-np.inf, 1.0), (-math.pi, near - math.pi),
              (-near + math.pi, math.pi), (-1.0, 1.0 + tau), (-13.0, 13.0)]
    checked = 0
    for lower, upper in limits:
        finite = [v for v in (lower, upper) if math.isfinite(v)]
        values = list(rng.uniform(-math.pi, math.pi, 40)) + [math.pi, -math.pi, 0.0]
        values += [b + d for b in finite for d in (0.0, tau, -tau, 1e-15, -1e-15)]
        values += [b - s * (near + e) for b in finite for s in (1, -1)
                   for e in (0.0, 4e-16, -4e-16, 1e-12)]
        q = np.array(values).reshape(-1, 1).repeat(6, axis=1)
        low, counts = np.empty(q.shape), np.empty(q.shape, dtype=np.int64)
        total = io.ranges_into(q, len(q), np.full(6, lower), np.full(6, upper), low, counts)
        expected = [turns_by_division(v, lower, upper) for v in values]
        np.testing.assert_array_equal(counts[:, 0], [c for _, c in expected])
        fits = counts[:, 0] > 0
        np.testing.assert_array_equal(low[fits, 0], [f for f, c in expected if c])
        assert total == sum(c ** 6 for _, c in expected)
        checked += int(fits.sum())
    assert checked > 300


def test_one_targets_answers_share_no_memory_with_the_next_call():
    chain = lirl15()
    dq = targets(chain, 1, seed=13)[0]
    first, second = chain.ik_all(dq), chain.ik_all(dq)
    assert not np.shares_memory(first.q, second.q)
    assert not np.shares_memory(first.position_error, second.position_error)
    one, two = chain.ik(dq, np.zeros(6)), chain.ik(dq, np.zeros(6))
    assert not np.shares_memory(one.q, two.q)
    np.testing.assert_array_equal(one.q, two.q)


@pytest.mark.parametrize("backend", ["fortran", "", ["numba"]])
def test_a_bad_backend_on_one_targets_paths_is_refused_every_time(backend):
    """``ClosedForm._run`` checks a backend the first time it sees it (then
    finds its modules by the name): a name refused once is refused again."""
    chain = lirl15()
    dq = targets(chain, 1, seed=14)[0]
    for _ in range(2):
        with pytest.raises(InputError, match="backend: .* is not one of"):
            chain.ik_all(dq, backend=backend)
        with pytest.raises(InputError, match="backend: .* is not one of"):
            chain.ik(dq, np.zeros(6), backend=backend)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_float_target_whose_dtype_is_another_object_gets_the_same_answer(backend):
    """One target's fast path takes numpy's own float64 dtype object
    (``dtype is``); an unpickled array's is an equal copy, which goes the
    general path: the same solutions."""
    chain = lirl15()
    for dq in targets(chain, 4, seed=15):
        copied = pickle.loads(pickle.dumps(dq))
        assert copied.dtype == dq.dtype and copied.dtype is not dq.dtype
        same(chain.ik_all(copied, backend=backend), chain.ik_all(dq, backend=backend),
             backend)
        np.testing.assert_allclose(chain.ik(copied, np.zeros(6), backend=backend).q,
                                   chain.ik(dq, np.zeros(6), backend=backend).q, rtol=0,
                                   atol=LAST_BITS[backend])


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_target_or_preference_in_another_layout_gets_the_same_answer(backend, monkeypatch):
    """Numba's compiled code of one target's call is called without its
    dispatcher (``ClosedForm._one_call``), and reads three contiguous
    float64 arrays whatever it is given: it is handed nothing else (a
    strided or reversed view, float32, a list, a preference of ints go the
    general path), and the answers are the same."""
    chain = lirl15()
    one_call = closed_form_ik.ClosedForm._one_call

    def checked(self, backend):
        call = one_call(self, backend)

        def run(*arrays):
            for a in arrays:
                assert type(a) is np.ndarray and a.dtype == np.float64 and a.ndim == 1
                assert a.flags.c_contiguous and a.strides == (8,)
            return call(*arrays)
        return run
    monkeypatch.setattr(closed_form_ik.ClosedForm, "_one_call", checked)
    rng = np.random.default_rng(16)
    for dq in targets(chain, 3, seed=16):
        prefer = rng.uniform(-1, 1, 6)
        expected = chain.ik_all(dq, prefer, backend=backend)
        strided = np.zeros((8, 2))
        strided[:, 0] = dq
        reversed_ = dq[::-1].copy()[::-1]
        read_only = dq.copy()
        read_only.flags.writeable = False
        for target in (strided[:, 0], reversed_, read_only):
            same(chain.ik_all(target, prefer, backend=backend), expected, backend)
        # (a list's or float32's goal is ``target_poses``' normalisation,
        # rounded otherwise)
        single = dq.astype(np.float32)
        for target, exact in ((list(dq), expected), (single, chain.ik_all(
                single.astype(float), prefer, backend=backend))):
            found = chain.ik_all(target, prefer, backend=backend)
            np.testing.assert_array_equal(found.code, exact.code)
            np.testing.assert_allclose(found.q, exact.q, rtol=0, atol=1e-14)
        wide = np.zeros((6, 3))
        wide[:, 1] = prefer
        for preference in (wide[:, 1], prefer[::-1].copy()[::-1]):
            same(chain.ik_all(dq, preference, backend=backend), expected, backend)
        whole = np.round(prefer).astype(int)
        same(chain.ik_all(dq, whole, backend=backend),
             chain.ik_all(dq, whole.astype(float), backend=backend), backend)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_float_batchs_goal_is_the_normalised_dual_quaternion(backend):
    chain = lirl15()
    dq = targets(chain, 20, seed=6).reshape(4, 5, 8) * (1 + 1e-9)
    goal, shape = chain.closed_form.goal(dq, backend)
    assert shape == (4, 5)
    np.testing.assert_allclose(goal, dq_normalize(dq.reshape(-1, 8)), rtol=0, atol=1e-15)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("shape", [(8,), (3, 8)])
def test_a_bad_target_on_the_fast_paths_says_what_is_wrong(backend, shape):
    chain = lirl15()
    dq = np.broadcast_to(targets(chain, 1, seed=7)[0], shape).copy()
    dq.reshape(-1, 8)[-1, 2] = np.nan
    with pytest.raises(InputError, match="target"):
        chain.ik_all(dq, backend=backend)
    dq.reshape(-1, 8)[-1, 2] = 5.0
    with pytest.raises(InputError, match="not a unit dual quaternion"):
        chain.ik_all(dq, backend=backend)


def test_a_batch_solution_that_fails_the_fk_check_is_repaired(monkeypatch, request):
    """As test_closed_form_ik's repair, on a batch (one target goes by
    ``every_solution``, which checks inside the compiled call)."""
    chain = lirl15()
    batch = targets(chain, 3, seed=9)
    exact = chain.ik_all(batch, respect_limits=False)
    repaired_rows = []
    request.getfixturevalue("nudged_batch")
    repair = type(chain.closed_form)._repair

    def counted(self, goal, q, backend):
        repaired_rows.append(len(q))
        return repair(self, goal, q, backend)
    monkeypatch.setattr(type(chain.closed_form), "_repair", counted)
    repaired = chain.ik_all(batch, respect_limits=False)
    assert repaired_rows == [len(exact)]
    assert len(repaired) == len(exact)
    np.testing.assert_allclose(repaired.q, exact.q, atol=1e-9)
    assert repaired.position_error.max() <= 1e-12 and repaired.rotation_error.max() <= 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_pose_nearest_in_one_call_is_the_nearest_of_every_solution(backend):
    """``chain.ik`` on one pose (``closed_form_call.nearest_solution``)
    against the nearest of ``ik_all``'s solutions with the labels asked,
    chosen here: Euclidean distance from ``q0`` clipped into the limits
    (the middle of them without ``q0``), ties within 1e-9 rad to the
    largest sum of joint values."""
    chain = lirl15()
    lower, upper = chain.lower_limits, chain.upper_limits
    rng = np.random.default_rng(43)
    asked = [None, {"shoulder": "back"}, {"elbow": "down", "wrist": "flip"},
             {"turns": [0, 0, 0, 0, 0, 1]}, {"shoulder": "front", "elbow": "up"}]
    converged = 0
    for k, dq in enumerate(targets(chain, 40, seed=10)):
        q0 = None if k % 4 == 0 else rng.uniform(lower - 0.5, upper + 0.5)
        configuration = asked[k % len(asked)]
        result = chain.ik(dq, q0, configuration, backend=backend)
        start = 0.5 * (lower + upper) if q0 is None else np.minimum(np.maximum(q0, lower),
                                                                    upper)
        fits = [s for s in chain.ik_all(dq, start, backend=backend)
                if all(getattr(s.configuration, name) == (tuple(value) if name == "turns"
                                                          else value)
                       for name, value in (configuration or {}).items())]
        if not fits:
            assert result.status != "converged"
            continue
        distance = [math.sqrt(sum((a - b) ** 2 for a, b in zip(s.q, start))) for s in fits]
        tied = [s for s, d in zip(fits, distance) if d <= min(distance) + 1e-9]
        expected = max(tied, key=lambda s: sum(s.q))
        assert result.status == "converged" and result.seeds == 1
        np.testing.assert_allclose(
            [*result.q, result.position_error, result.rotation_error],
            [*expected.q, expected.position_error, expected.rotation_error],
            rtol=0, atol=LAST_BITS[backend])
        np.testing.assert_allclose(result.pose, chain.fk(expected.q, backend="numpy"),
                                   rtol=0, atol=1e-15)
        converged += 1
    assert converged >= 20


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_pose_with_bad_input_says_what_is_wrong(backend):
    chain = lirl15()
    dq = targets(chain, 1, seed=11)[0]
    with pytest.raises(InputError, match="q0"):
        chain.ik(dq, np.full(6, np.nan), backend=backend)
    bad = dq.copy()
    bad[1] = np.inf
    with pytest.raises(InputError, match="target"):
        chain.ik(bad, np.zeros(6), backend=backend)
    with pytest.raises(InputError, match="configuration.elbow"):
        chain.ik(dq, np.zeros(6), {"elbow": "sideways"}, backend=backend)
