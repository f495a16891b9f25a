"""Damped least squares for a batch of targets, on floats, for numba.

The Levenberg-Marquardt search of ``inverse_kinematics`` (its docstring
says what each step does and why; ``settings`` carries its numbers), step
for step as its numpy backend makes it, written out per target: the error
``2 log(x^* goal)``, the damped normal equations (``n x n`` for at most 6
joints, ``6 x 6`` for more) solved by Cholesky, the joints at a limit held,
whole turns into the limits, the step refused and the damping raised when
it does not bring the tool closer.

``dls_numba`` compiles these functions into one module after the model's
kernel ``ik_step(x, out)`` (``numba_backend.single_source`` of the
``jacobians.IK_STEP`` program: ``x`` the joint values then the goal, ``out``
the goal in the tool frame ``x^* goal`` (8) then the tool-frame Jacobian
row by row; False for values that are not finite), so every call between
them is a compiled call: a batch's seeds and iterations run without
returning to Python. Only that module defines ``ik_step``.
"""

import math

import numpy as np

# ``settings``: the search's numbers, in this order
(POSITION_TOLERANCE, ROTATION_TOLERANCE, MAX_ITERATIONS, MU_START, MU_MIN, MU_MAX,
 DAMPING_FLOOR, STALLED_STEP) = range(8)
# ``errors``: |e|^2, the position error (m), the rotation error (rad)
SIZE, POSITION, ROTATION = range(3)
TWO_PI = 2.0 * math.pi
# dq_log's series below this half angle (their next terms ~phi^4 / 100)
SMALL_HALF_ANGLE = 1e-4


def search(rows, goal, starts, lower, upper, revolute, settings, best_q, best_errors,
           converged, tried, iterations):
    """For each target ``rows[k]`` that has not converged, a descent from
    each of its seeds ``starts[k] (S, n)`` in turn until one converges.

    Per target ``i`` (rows of ``goal (N, 8)``), kept across calls: the best
    pose so far (the first seed's, then any that converges or comes
    closer), its ``best_q (N, n)``, ``best_errors (N, 3)`` and
    ``converged (N,)``; ``tried (N,)`` the seeds tried. ``iterations[k, s]``
    the steps that seed ``s`` made (0 where it did not run).
    """
    dof = lower.shape[0]
    width = 8 + 6 * dof
    size = min(dof, 6)
    x = np.empty(dof + 8)
    here, there = np.empty(width), np.empty(width)
    q, trial, step = np.empty(dof), np.empty(dof), np.empty(dof)
    e, trial_e = np.empty(6), np.empty(6)
    errors, trial_errors = np.empty(3), np.empty(3)
    blocked = np.zeros(dof, dtype=np.bool_)
    normal, rhs = np.empty((size, size)), np.empty(size)
    for k in range(rows.shape[0]):
        i = rows[k]
        for s in range(starts.shape[1]):
            if converged[i]:
                break
            steps, done = descend(goal[i], starts[k, s], lower, upper, revolute, settings,
                                  x, here, there, q, trial, step, e, trial_e, errors,
                                  trial_errors, blocked, normal, rhs)
            iterations[k, s] = steps
            if tried[i] == 0 or done or errors[SIZE] < best_errors[i, SIZE]:
                best_q[i, :] = q
                best_errors[i, :] = errors
                converged[i] = done
            tried[i] += 1


def descend(goal, start, lower, upper, revolute, settings, x, here, there, q, trial,
            step, e, trial_e, errors, trial_errors, blocked, normal, rhs):
    """Levenberg-Marquardt from ``start`` (the rest are work arrays):
    ``(steps made, converged)``, the pose reached in ``q`` and ``errors``."""
    dof = q.shape[0]
    q[:] = start
    into_limits(q, lower, upper, revolute)
    x[dof:] = goal
    if not evaluate(q, x, here, e, errors):
        errors[:] = math.inf
        return 0, False
    done = within(errors, settings)
    mu = settings[MU_START]
    steps = 0
    for _ in range(int(settings[MAX_ITERATIONS])):
        if done:
            break
        steps += 1
        damping = mu * errors[SIZE] + settings[DAMPING_FLOOR]
        blocked[:] = False
        damped_step(here, e, damping, blocked, normal, rhs, step)
        # A joint at a limit that the step pushes further out stays there,
        # and the others make up for it: the step again without its column.
        again = False
        for j in range(dof):
            if (q[j] <= lower[j] and step[j] < 0.0) or (q[j] >= upper[j] and step[j] > 0.0):
                blocked[j] = True
                again = True
        if again:
            damped_step(here, e, damping, blocked, normal, rhs, step)
        for j in range(dof):
            trial[j] = q[j] + step[j]
        into_limits(trial, lower, upper, revolute)
        moved = 0.0
        for j in range(dof):
            moved = max(moved, abs(trial[j] - q[j]))
        if evaluate(trial, x, there, trial_e, trial_errors) and (
                within(trial_errors, settings) or trial_errors[SIZE] < errors[SIZE]):
            q[:] = trial
            here[:] = there
            e[:] = trial_e
            errors[:] = trial_errors
            done = within(errors, settings)
            mu = max(mu / 10.0, settings[MU_MIN])
        else:
            mu *= 10.0
        if moved < settings[STALLED_STEP] or mu > settings[MU_MAX]:
            break
    return steps, done


def within(errors, settings):
    return errors[POSITION] <= settings[POSITION_TOLERANCE] and \
        errors[ROTATION] <= settings[ROTATION_TOLERANCE]


def evaluate(q, x, out, e, errors):
    """The kernel at ``q`` (the goal already in ``x``), and the errors of
    its ``x^* goal``; False where the kernel refuses the values."""
    x[:q.shape[0]] = q
    if not ik_step(x, out):   # noqa: F821  (defined by the compiled module)
        return False
    pose_errors(out, e, errors)
    return True


def pose_errors(delta, e, errors):
    """``inverse_kinematics.pose_errors`` of one ``delta = x^* goal``
    (``delta[:8]``): ``e = 2 log(delta)`` (linear part first) and the errors."""
    sign = -1.0 if delta[0] < 0.0 else 1.0
    w, x, y, z = sign * delta[0], sign * delta[1], sign * delta[2], sign * delta[3]
    wd, xd, yd, zd = sign * delta[4], sign * delta[5], sign * delta[6], sign * delta[7]
    sin_phi = math.sqrt(x * x + y * y + z * z)
    phi = math.atan2(sin_phi, w)
    if phi < SMALL_HALF_ANGLE:
        a = 1.0 + phi * phi / 6.0
        b = 1.0 / 3.0 + 2.0 * phi * phi / 15.0
    else:
        a = phi / sin_phi
        b = (1.0 - phi * w / sin_phi) / (sin_phi * sin_phi)
    e[0] = 2.0 * (a * xd - wd * b * x)
    e[1] = 2.0 * (a * yd - wd * b * y)
    e[2] = 2.0 * (a * zd - wd * b * z)
    e[3] = 2.0 * a * x
    e[4] = 2.0 * a * y
    e[5] = 2.0 * a * z
    total = 0.0
    for r in range(6):
        total += e[r] * e[r]
    errors[SIZE] = total
    # the translation 2 d r* (its length is the same in either frame)
    px = 2.0 * (w * xd - wd * x + y * zd - z * yd)
    py = 2.0 * (w * yd - wd * y + z * xd - x * zd)
    pz = 2.0 * (w * zd - wd * z + x * yd - y * xd)
    errors[POSITION] = math.sqrt(px * px + py * py + pz * pz)
    errors[ROTATION] = 2.0 * phi


def into_limits(q, lower, upper, revolute):
    """Each revolute joint beyond a limit turned by a whole turn where that
    brings it within (the same pose), then every joint clipped."""
    for j in range(q.shape[0]):
        value = q[j]
        if revolute[j]:
            for turn in (TWO_PI, -TWO_PI):
                turned = value + turn
                if (value < lower[j] or value > upper[j]) and \
                        lower[j] <= turned <= upper[j]:
                    value = turned
        q[j] = min(max(value, lower[j]), upper[j])


def damped_step(out, e, damping, blocked, normal, rhs, step):
    """``(J^T J + lambda I)^-1 J^T e``, or ``J^T (J J^T + lambda I)^-1 e``
    for more than 6 joints, ``J`` the Jacobian in ``out`` with the columns
    ``blocked`` taken as zero (their steps are then zero)."""
    dof = step.shape[0]
    if dof <= 6:
        for a in range(dof):
            for b in range(a + 1):
                total = 0.0
                if not (blocked[a] or blocked[b]):
                    for r in range(6):
                        total += out[8 + r * dof + a] * out[8 + r * dof + b]
                normal[a, b] = total
            normal[a, a] += damping
            total = 0.0
            if not blocked[a]:
                for r in range(6):
                    total += out[8 + r * dof + a] * e[r]
            rhs[a] = total
        if not cholesky_solve(normal, rhs):
            step[:] = 0.0
            return
        step[:] = rhs
        return
    for r in range(6):
        for t in range(r + 1):
            total = 0.0
            for c in range(dof):
                if not blocked[c]:
                    total += out[8 + r * dof + c] * out[8 + t * dof + c]
            normal[r, t] = total
        normal[r, r] += damping
        rhs[r] = e[r]
    if not cholesky_solve(normal, rhs):
        step[:] = 0.0
        return
    for c in range(dof):
        total = 0.0
        if not blocked[c]:
            for r in range(6):
                total += out[8 + r * dof + c] * rhs[r]
        step[c] = total


def cholesky_solve(a, b):
    """``b`` overwritten by ``a^-1 b`` for the symmetric positive definite
    ``a`` (its lower triangle read, overwritten by the factor); False (a
    pivot not positive: no step) where it is not positive definite."""
    m = b.shape[0]
    for j in range(m):
        pivot = a[j, j]
        for k in range(j):
            pivot -= a[j, k] * a[j, k]
        if not pivot > 0.0:
            return False
        pivot = math.sqrt(pivot)
        a[j, j] = pivot
        for i in range(j + 1, m):
            total = a[i, j]
            for k in range(j):
                total -= a[i, k] * a[j, k]
            a[i, j] = total / pivot
    for i in range(m):
        total = b[i]
        for k in range(i):
            total -= a[i, k] * b[k]
        b[i] = total / a[i, i]
    for i in range(m - 1, -1, -1):
        total = b[i]
        for k in range(i + 1, m):
            total -= a[k, i] * b[k]
        b[i] = total / a[i, i]
    return True


def poses(q, reached):
    """The tool pose ``reached[i]`` at each ``q[i]``: the kernel's
    ``x^* goal`` with the identity for a goal, conjugated (``goal delta^*``
    would lose digits when the goal is far)."""
    dof = q.shape[1]
    x = np.zeros(dof + 8)
    x[dof] = 1.0
    out = np.empty(8 + 6 * dof)
    for i in range(q.shape[0]):
        x[:dof] = q[i]
        ik_step(x, out)   # noqa: F821
        reached[i, 0] = out[0]
        reached[i, 4] = out[4]
        for j in (1, 2, 3, 5, 6, 7):
            reached[i, j] = -out[j]
