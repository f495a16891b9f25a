"""Collisions along a whole motion, not only at samples: conservative advancement.

Between two instants a point of a body can have moved at most the sum over
the joints between it and the other body of the pair, of each joint's
travel (``motion.Motion.travel``, exact) times the farthest that point can
be from the joint's axis (``pair_weights``: the translations of the joints
after it, at their longest, plus the body's reach, the farthest point of
its spheres from its carrier's origin; 1 for a prismatic joint). Two bodies
``d`` apart at one instant cannot touch before the joints have moved them,
together, by ``d``. So each pair is checked at instants chosen so that this
bound stays below the distance at the last instant: its least sphere
distance where that is enough (on a grid, one batch call), its exact
distance (FCL) where not. A pair that comes within ``RESOLUTION`` is in
contact there; it is then checked each time it has moved by its depth
(which it must, to come apart), ``CONTACT_MOTION`` at least, until it is
clear again. A graze shallower than ``RESOLUTION`` counts as a contact.
"""

from dataclasses import dataclass, field

import numpy as np

from ..algebra.dual_quaternion import matrix_from_dq, position
from ..algebra.errors import InputError

GRID_STEP = 0.01       # s between the instants of the sphere bounds
RESOLUTION = 1e-4      # m: closer than this is a contact
CONTACT_MOTION = 1e-3  # m: the least a pair in contact moves between checks
SAFETY = 0.95          # of a pair's distance, what one step may use up
# A pair whose least sphere distance at a grid instant lets it advance less
# than this many grid steps asks FCL for its exact distance there.
SPHERES_ENOUGH = 1.0
# m: the sphere bounds are walked no farther (a pair farther apart takes
# this as its distance: more steps of cheap arithmetic, not of FCL)
SPHERE_CAP = 0.3
# instants tried at once inside a grid step, where a pair's budget runs out
SUB_STEPS = 32


@dataclass
class Contact:
    pair: tuple            # (body, body) names
    start: float           # s: first instant within RESOLUTION
    end: float             # s: last instant within it
    depth: float           # m: the deepest penetration seen (0: touching)
    deepest_at: float      # s


@dataclass
class Sweep:
    contacts: list         # [Contact], by start time
    nearest: list          # [(distance, time, pair)]: each pair's least exact distance
    exact_checks: int      # exact pair distances asked of FCL
    sphere_checks: int     # configurations whose sphere bounds were computed
    # (time, distance, pair) of every exact distance; (times, least sphere
    # bound, scene) of each stretch's grid
    checked: list = field(default_factory=list)
    grids: list = field(default_factory=list)


def pair_weights(tree, a, b):
    """``(n,)``: how far (m) bodies ``a`` and ``b`` (``placement.Body``)
    can move apart or together per unit of each commanded joint's travel."""
    weights = np.zeros(len(tree.joint_names))
    paths = [_path(tree, body.carrier) if body.moving else [] for body in (a, b)]
    shared = 0
    while shared < min(len(p) for p in paths) and paths[0][shared] is paths[1][shared]:
        shared += 1
    for body, path in zip((a, b), paths):
        if body.moving:
            _add_weights(tree, weights, path[shared:], _reach(body))
    return weights


def _path(tree, link):
    """The joints from the root to ``link``, root first."""
    parent_joint = {j.child: j for j in tree.joints}
    path = []
    while link in parent_joint:
        path.append(parent_joint[link])
        link = path[-1].parent
    return path[::-1]


def _reach(body):
    """The farthest any of the body's spheres reaches from its carrier's origin."""
    centres, radii = (np.asarray(x, dtype=float) for x in body.spheres)
    m = matrix_from_dq(body.pose)
    moved = centres @ m[:3, :3].T + m[:3, 3]
    return float((np.linalg.norm(moved, axis=1) + radii).max())


def _add_weights(tree, weights, joints, reach):
    column = {n: i for i, n in enumerate(tree.joint_names)}
    # beyond joint k: the translations of the joints after it, at their longest
    lengths = [float(np.linalg.norm(position(j.origin))) for j in joints]
    for k, joint in enumerate(joints):
        if joint.type == "fixed":
            continue
        arm = 1.0
        if joint.type != "prismatic":
            arm = reach + sum(lengths[k + 1:])
            for later in joints[k + 1:]:
                if later.type == "prismatic":
                    arm += max(abs(later.lower), abs(later.upper))
        name, factor = joint.name, 1.0
        if joint.mimic:
            name, factor = joint.mimic[0], abs(joint.mimic[1])
        if name not in column:
            raise InputError(f"{tree.source}: joint {joint.name!r} mimics {name!r}, "
                             f"which no configuration gives")
        if not np.isfinite(arm):
            raise InputError(f"{tree.source}: joint {joint.name!r}: a prismatic joint "
                             f"after it has no limits, so how far its links move "
                             f"cannot be bounded")
        weights[column[name]] += factor * arm


def sweep(model, motion, stretches, backend=None):
    """The ``Sweep`` of ``motion`` (a ``Motion`` in ``model.tree``'s
    commanded joints) through ``stretches``, ``[(start, end, scene)]``
    (``CollisionModel.scenes_along``); ``backend``: of the sphere checks."""
    found = Sweep([], [], 0, 0)
    for start, end, scene in stretches:
        start, end = max(start, motion.start), min(end, motion.end)
        if end < start:
            continue
        _Stretch(model, motion, scene, start, end, found, backend).run()
    found.contacts.sort(key=lambda c: c.start)
    return found


class _Stretch:
    def __init__(self, model, motion, scene, start, end, found, backend):
        self.model, self.motion, self.scene, self.found = model, motion, scene, found
        self.start, self.end = start, end
        count = max(2, int(np.ceil((end - start) / GRID_STEP - 1e-9)) + 1)
        self.grid = np.linspace(start, end, count)
        self.pairs = model.checked_pairs(scene)
        self.weights = np.array([pair_weights(model.tree, a, b) for a, b in self.pairs])
        q = motion.at(self.grid)
        self.bounds = model.pair_bounds(q, scene, SPHERE_CAP, backend) if self.pairs \
            else np.zeros((count, 0))
        found.sphere_checks += count
        # each pair's motion budget used since the start, on the grid (G, P)
        self.used = motion.travel(self.grid) @ self.weights.T
        found.grids.append((self.grid, self.bounds.min(axis=1, initial=np.inf), scene))

    def run(self):
        for p in range(len(self.pairs)):
            self._pair(p)

    def _used(self, t, p):
        return float(self.motion.travel([t])[0] @ self.weights[p])

    def _exact(self, t, p):
        self.found.exact_checks += 1
        d = float(self.model.pair_distances(self.motion.at([t])[0], [p], self.scene)[0])
        self.found.checked.append((t, d, tuple(b.name for b in self.pairs[p])))
        return d

    def _pair(self, p):
        names = tuple(b.name for b in self.pairs[p])
        nearest, contact = (np.inf, self.start), None
        t, g = self.start, 0
        while t is not None:
            d, exact = self._distance(p, t, g)
            if exact:
                nearest = min(nearest, (d, t))
            if d <= RESOLUTION:
                if contact is None:
                    contact = Contact(names, t, t, 0.0, t)
                    self.found.contacts.append(contact)
                contact.end = t
                if -d > contact.depth:
                    contact.depth, contact.deepest_at = -d, t
                # to come apart, the pair must move by its depth at least
                budget = max(-d, CONTACT_MOTION)
            else:
                contact, budget = None, SAFETY * d
            t, g = self._advance(p, t, g, budget)
        if not np.isfinite(nearest[0]):   # never near: its exact distance where least
            g = int(np.argmin(self.bounds[:, p]))
            nearest = (self._exact(float(self.grid[g]), p), float(self.grid[g]))
        self.found.nearest.append((nearest[0], nearest[1], names))

    def _distance(self, p, t, g):
        """``(a lower bound on pair p's distance at t, whether it is exact)``:
        at grid instant ``g`` its sphere distance where that lets it advance
        a grid step, else FCL's."""
        if g is not None:
            d = self.bounds[g, p]
            step = self.used[min(g + 1, len(self.grid) - 1), p] - self.used[g, p]
            if d >= SPHERES_ENOUGH * step and d > RESOLUTION:
                return d, False
        return self._exact(t, p), True

    def _advance(self, p, t, g, budget):
        """``(the last instant after t by which pair p has moved less than
        budget, its grid index or None)``; ``(None, None)`` where the
        stretch ends first."""
        used = self.used[:, p]
        target = (used[g] if g is not None else self._used(t, p)) + budget
        if used[-1] < target:
            return None, None
        ahead = int(np.searchsorted(used, target, side="left")) - 1
        if ahead >= 0 and self.grid[ahead] > t:
            return float(self.grid[ahead]), ahead
        return self._when_used(p, t, target), None

    def _when_used(self, p, t, budget):
        """An instant after ``t`` (before the next grid instant) by which
        pair ``p`` has used less than ``budget``: the last of ``SUB_STEPS``
        tried at once, narrowed until one is."""
        end = float(self.grid[min(np.searchsorted(self.grid, t, side="right"),
                                  len(self.grid) - 1)])
        while True:
            tried = np.linspace(t, end, SUB_STEPS + 1)[1:]
            below = np.flatnonzero(self.motion.travel(tried) @ self.weights[p] < budget)
            if below.size:
                return float(tried[below[-1]])
            end = float(tried[0])
