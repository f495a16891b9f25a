"""dq_fk.kinematics.joint_splines against scipy's piecewise polynomials:
``BPoly.from_derivatives`` (positions, velocities and accelerations at each
point: the quintics), ``CubicHermiteSpline`` (positions and velocities) and
numpy's ``interp`` (positions), which share no code with it."""

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline

from dq_fk import InputError
from dq_fk.kinematics.joint_splines import JointSplines

RNG_SEED = 20


def points(count=6, dof=3, seed=RNG_SEED):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 1.0, count))
    return (times, rng.normal(size=(count, dof)), rng.normal(size=(count, dof)),
            rng.normal(size=(count, dof)))


def inside(times, count=400):
    return np.linspace(times[0], times[-1], count, endpoint=False)


def test_quintics_match_positions_velocities_and_accelerations():
    times, p, v, a = points()
    t = inside(times)
    got = JointSplines(times, p, v, a).sample(t)
    for j in range(p.shape[1]):
        oracle = BPoly.from_derivatives(times, np.stack([p[:, j], v[:, j], a[:, j]], axis=1))
        for order, values in enumerate(got):
            scale = max(1.0, np.max(np.abs(oracle.derivative(order)(t))))
            np.testing.assert_allclose(values[:, j], oracle.derivative(order)(t),
                                       rtol=0, atol=1e-11 * scale)


def test_cubics_match_positions_and_velocities():
    times, p, v, _ = points()
    t = inside(times)
    positions, velocities, accelerations = JointSplines(times, p, v).sample(t)
    oracle = CubicHermiteSpline(times, p, v)
    np.testing.assert_allclose(positions, oracle(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(velocities, oracle.derivative()(t), rtol=0, atol=1e-10)
    np.testing.assert_allclose(accelerations, oracle.derivative(2)(t), rtol=0, atol=1e-8)


def test_positions_alone_are_joined_by_lines():
    times, p, _, _ = points()
    t = inside(times)
    positions, velocities, accelerations = JointSplines(times, p).sample(t)
    for j in range(p.shape[1]):
        np.testing.assert_allclose(positions[:, j], np.interp(t, times, p[:, j]),
                                   rtol=0, atol=1e-12)
    k = np.searchsorted(times, t, side="right") - 1
    np.testing.assert_allclose(velocities, (p[k + 1] - p[k]) / (times[k + 1] - times[k])[:, None],
                               rtol=1e-12)
    assert not accelerations.any()


def test_each_segment_takes_what_both_its_points_give():
    """A point without velocities makes both its segments lines; one without
    accelerations makes them cubics; the others stay quintics."""
    times, p, v, a = points(count=6, dof=1)
    v[2] = np.nan
    a[4] = np.nan
    splines = JointSplines(times, p, v, a)
    for k, kind in enumerate(["quintic", "line", "line", "cubic", "cubic"]):
        t = np.linspace(times[k], times[k + 1], 50, endpoint=False)
        got = splines.sample(t)[0][:, 0]
        ends = slice(k, k + 2)
        if kind == "line":
            want = np.interp(t, times[ends], p[ends, 0])
        elif kind == "cubic":
            want = CubicHermiteSpline(times[ends], p[ends, 0], v[ends, 0])(t)
        else:
            want = BPoly.from_derivatives(times[ends], np.stack(
                [p[ends, 0], v[ends, 0], a[ends, 0]], axis=1))(t)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11, err_msg=f"segment {k}")


def test_before_the_first_and_from_the_last_point_the_ends_are_held_at_rest():
    times, p, v, a = points()
    splines = JointSplines(times, p, v, a)
    for t, end in ((times[0] - 3.0, p[0]), (times[-1], p[-1]), (times[-1] + 5.0, p[-1])):
        positions, velocities, accelerations = splines.sample(t)
        np.testing.assert_array_equal(positions, end)
        assert not velocities.any() and not accelerations.any()
    one = JointSplines([2.0], [[0.5, -1.0]])
    assert one.sample(np.array([0.0, 2.0, 9.0]))[0].tolist() == [[0.5, -1.0]] * 3


def test_the_points_are_reached_exactly_and_any_shape_of_times_is_sampled():
    times, p, v, a = points()
    splines = JointSplines(times, p, v, a)
    np.testing.assert_allclose(splines.sample(times[:-1])[0], p[:-1], rtol=0, atol=1e-15)
    assert splines.sample(np.zeros((4, 5)))[1].shape == (4, 5, 3)


@pytest.mark.parametrize("times, positions, message", [
    ([0.0, 1.0, 1.0], np.zeros((3, 2)), "times must increase"),
    ([0.0, 1.0], np.zeros((3, 2)), "times"),
])
def test_bad_points_are_refused(times, positions, message):
    with pytest.raises(InputError, match=message):
        JointSplines(times, positions)
