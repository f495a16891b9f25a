"""The tool a program moves, and why a knot of its path cannot be solved.

``ToolModel`` gives the pose, Jacobian and inverse kinematics of a chain's
tool or a tree's ``link`` (default its one leaf), in the model's joint
order, and ``reach``: no pose farther than that from the base origin is
reachable, so a position beyond it (a length in mm in a file of metres) is
refused before any inverse kinematics. ``why_unsolved`` says why no
solution continues the path at a knot (out of reach, a limit, a
singularity), and ``follows`` whether small steps along the path get from
one knot to the next without a jump (then a jump between them was the
segment's speed, not another configuration of the arm).

On an arm with a closed form (``closed_form``: a ``DHChain``'s, or a
tree's ``closed_form_chain`` for the link, where the tree has one) a knot
is solved by it (``solve``): the solution nearest the knot before among
those in the segment's configuration, with no seeds and no damped least
squares; elsewhere by damped least squares from the knot before.
"""

import math

import numpy as np

from ..algebra.dual_quaternion import position
from . import arm_configurations, closed_form_arms
from .kinematic_tree import KinematicTree

AT_LIMIT = 1e-9
# Steps along the path between two knots that ``follows`` takes.
FOLLOW_STEPS = 64


class ToolModel:
    """The pose, Jacobian and IK of a model's tool: a chain's tool, or a
    tree's ``link`` (default its one leaf)."""

    def __init__(self, model, link=None, jump=math.inf, backend=None):
        # (jump: see ``solve``; backend: of ``ik_all``, None for the default)
        self.model, self.jump, self.backend = model, jump, backend
        self.joint_names = list(model.joint_names)
        self.lower, self.upper = model.lower_limits, model.upper_limits
        if isinstance(model, KinematicTree):
            self.link = model.end_link(link)
            self._index = model.link_index(self.link)
            self._options = {"link": self.link}
            self.joints = model.commanded_joints
        else:
            self.link, self._options = None, {}
            self.joints = list(model.joints)
        self.reach = self._reach()
        self.closed_form, self.no_closed_form = self._closed_form()

    def _closed_form(self):
        """``(the closed form or None, why there is none or None)``."""
        chain = self.model
        try:
            if isinstance(self.model, KinematicTree):
                chain = self.model.closed_form_chain(self.link)
            if chain.closed_form is None:
                closed_form_arms.recognise(chain)   # (raises, saying why)
        except closed_form_arms.NoClosedForm as why:
            return None, str(why)
        return chain.closed_form, None if chain.closed_form else "no closed form"

    def pose(self, q):
        out = self.model.fk(q)
        return out if self.link is None else out[..., self._index, :]

    def jacobian(self, q):
        return self.model.jacobian(q, **self._options)

    def ik(self, target, q0=None, **options):
        return self.model.ik(target, q0, **self._options, **options)

    def ik_all(self, target, q0=None, respect_limits=True):
        return self.model.ik_all(target, q0=q0, respect_limits=respect_limits,
                                 backend=self.backend, **self._options)

    def solve(self, target, q0, configuration, tolerance):
        """A knot: the closed form's solution in ``configuration`` (labels
        of ``arm_configurations.wanted``) nearest ``q0``, or without a
        closed form damped least squares from ``q0`` to ``tolerance``. A
        closed-form solution farther than ``jump`` from ``q0`` where the
        configuration goes on beyond a limit is ``limited`` (``q`` then
        ``q0``): the limit, not another branch, stopped the path."""
        if not self.closed_form:
            return self.ik(target, q0, seeds=1, position_tolerance=tolerance,
                           rotation_tolerance=tolerance)
        return self._continued(self.ik(target, q0, configuration=configuration),
                               target, q0, configuration)

    def _continued(self, result, target, q0, configuration):
        """``result`` with a knot farther than ``jump`` from ``q0`` that a
        limit stopped marked ``limited`` (``solve``)."""
        q, goals = np.atleast_2d(result.q), np.reshape(target, (-1, 8))
        start = np.broadcast_to(q0, q.shape)
        status = np.atleast_1d(np.array(result.status, dtype=object))
        for k in np.flatnonzero(np.abs(q - start).max(axis=1) > self.jump):
            if self._beyond(goals[k], start[k], configuration) is not None:
                status[k], q[k] = "limited", start[k]
        result.status = status.astype(str) if np.ndim(result.q) == 2 else str(status[0])
        return result

    def _beyond(self, target, q, configuration):
        """The solution of ``target`` in ``configuration`` without limits
        nearest ``q`` (each joint by whole turns), if within ``jump``."""
        free = [s.q for s in self.ik_all(target, q, respect_limits=False)
                if arm_configurations.matches(s.configuration, configuration)]
        free = [v + 2 * math.pi * np.round((q - v) / (2 * math.pi)) for v in free]
        near = min(free, key=lambda v: np.abs(v - q).max(), default=None)
        return near if near is not None and np.abs(near - q).max() <= self.jump else None

    def configuration_of(self, q, at_singularity=True):
        """The shoulder, elbow and wrist of joint values ``q``, ``{name:
        label}``: those of the solution of ``q``'s pose nearest ``q``
        (closed form only). Without ``at_singularity`` a label at its
        singularity (the wrist straight, ...) is left out: either side is as
        near there."""
        solutions = self.ik_all(self.pose(q), q0=q)
        nearest = solutions[int(np.argmin(np.linalg.norm(solutions.q - q, axis=1)))]
        return {name: getattr(nearest.configuration, name)
                for name in arm_configurations.CHOICES
                if at_singularity or name not in nearest.singular}

    def reaching(self, target, q0=None):
        """The shoulder, elbow and wrist of the solutions of ``target``
        within the limits, as texts (``"front up noflip"``), each once, in
        the closed form's order (``[]``: none; closed form only)."""
        return list(dict.fromkeys(f"{c.shoulder} {c.elbow} {c.wrist}" for c in
                                  (s.configuration for s in self.ik_all(target, q0))))

    def _reach(self):
        """The sum of the lengths (m) of every transform of the model, each
        at its longest: a revolute joint's does not change as it turns, a
        prismatic one's is longest at a limit (``|t + q u|`` is convex in
        ``q``). Infinite for a prismatic joint without limits."""
        sliding = np.array([j.type == "prismatic" for j in self.joints])
        ends = [np.where(sliding, bound, 0.0) for bound in (self.lower, self.upper)]
        if not all(np.all(np.isfinite(end)) for end in ends):
            return math.inf
        if isinstance(self.model, KinematicTree):
            moving = [self.model.joint_transforms(self.model.movable_positions(end))
                      for end in ends]
            fixed = [dq for _, dq in self.model.fixed_transforms()]
        else:
            moving = [self.model.links(end) for end in ends]
            fixed = [self.model.base, self.model.tool]
        lengths = np.maximum(*(np.linalg.norm(position(m), axis=-1) for m in moving))
        return float(np.sum(lengths) + sum(np.linalg.norm(position(dq)) for dq in fixed))

    def why_unsolved(self, result, target, configuration=None):
        """Why no solution continues the path at ``target``, whose solve from
        the knot before gave ``result``: out of reach, a limit, or a
        singularity on the way; or, on an arm with a closed form, the
        ``configuration`` kept left behind."""
        if self.closed_form:
            kept, reach = " ".join(configuration.values()), ", ".join(self.reaching(target))
            others = f"; configurations that reach the pose: {reach}" if reach else ""
            near = self._beyond(target, result.q, configuration)
            for i in [] if near is None else range(len(near)):
                for limit, side in ((self.lower[i], "lower"), (self.upper[i], "upper")):
                    if (near[i] - limit) * (1 if side == "upper" else -1) > 0:
                        return (f"{self.joint_names[i]} reaches its {side} limit "
                                f"({limit:.6g} rad); the configuration kept, {kept}, "
                                f"goes on only beyond it{others}")
            if reach:
                return (f"the path leaves the configuration kept, {kept}, through a "
                        f"singularity: the pose has no solution in it{others}")
            return ("the pose is out of reach (no configuration of the arm reaches "
                    "it within the limits)")
        anywhere = self.ik(target)
        if anywhere.status == "unreachable":
            return (f"the pose is out of reach (the closest pose found is "
                    f"{anywhere.position_error:.3g} m and "
                    f"{anywhere.rotation_error:.3g} rad away)")
        for i, (value, low, high) in enumerate(zip(result.q, self.lower, self.upper)):
            unit = "m" if self.joints[i].type == "prismatic" else "rad"
            for limit, side in ((low, "lower"), (high, "upper")):
                if abs(value - limit) <= AT_LIMIT:
                    return (f"{self.joint_names[i]} reaches its {side} limit "
                            f"({limit:.6g} {unit}); the pose there is "
                            f"{result.position_error:.3g} m and "
                            f"{result.rotation_error:.3g} rad off the path")
        if anywhere.status == "limited":
            return "the pose needs a joint beyond its limits"
        return ("the path takes the arm through a singularity (the pose is "
                "reachable only in another configuration of the arm)")

    def follows(self, path, q, s0, s1, jump, tolerance, configuration=None):
        """The joint values at ``path``'s ``s1`` reached from ``q`` at ``s0``
        in ``FOLLOW_STEPS`` steps (``solve``), none moving a joint by more
        than ``jump``; None when a step cannot be solved or jumps."""
        for s in np.linspace(s0, s1, FOLLOW_STEPS + 1)[1:]:
            result = self.solve(path.pose(s), q, configuration, tolerance)
            if not result.success or np.abs(result.q - q).max() > jump:
                return None
            q = result.q
        return q

