"""Which link pairs self-collision skips, computed as MoveIt's Setup Assistant does.

``disabled_pairs(model)`` returns ``[(link1, link2, reason)]`` with the
SRDF's reasons, decided in this order for the links that have collision
geometry:

* ``Adjacent``: the links are parent and child, links without geometry
  between them skipped (``link_1`` and ``link_2`` of a DH URDF, with
  ``link_2_hz`` between them);
* ``Default``: the pair collides at the default configuration (every joint
  at zero, or at the limit nearest to zero);
* ``Always``: it collides in at least ``ALWAYS_FRACTION`` of ``samples``
  random configurations, uniform within the joint limits;
* ``Never``: it collides in none of them.

Every pair not listed is checked. Collisions are the exact model's, each
configuration screened by the spheres first (the pairs whose spheres are
clear cannot collide). Seeded: the same model gives the same list.
"""

import math

import numpy as np

from ..kinematics.trajectory import held_value
from .scene import Scene

SAMPLES = 10000
ALWAYS_FRACTION = 0.95
REASONS = ("Adjacent", "Default", "Always", "Never")


def adjacent_pairs(tree, links):
    """``{frozenset((parent, child))}`` of the links with geometry ``links``
    that no other link with geometry separates."""
    parent = {j.child: j.parent for j in tree.joints}
    with_geometry = set(links)
    pairs = set()
    for link in links:
        above = parent.get(link)
        while above is not None and above not in with_geometry:
            above = parent.get(above)
        if above is not None:
            pairs.add(frozenset((above, link)))
    return pairs


def random_configurations(tree, count, seed=0):
    """``count`` configurations uniform within the joint limits (a
    continuous joint in [-pi, pi])."""
    low, high = tree.lower_limits.copy(), tree.upper_limits.copy()
    low[~np.isfinite(low)], high[~np.isfinite(high)] = -math.pi, math.pi
    return np.random.default_rng(seed).uniform(low, high, (count, len(low)))


def default_configuration(tree):
    return np.array([held_value(j) for j in tree.commanded_joints])


def disabled_pairs(model, samples=SAMPLES, seed=0, progress=None):
    """``[(link1, link2, reason)]`` (see the module), in the order of the links."""
    order = {name: i for i, name in enumerate(model.links)}
    adjacent = adjacent_pairs(model.tree, model.links)
    checking = model.with_disabled(adjacent)
    empty = Scene(source="self-collision")
    decided = {pair: "Adjacent" for pair in adjacent}
    pairs = [frozenset(p) for p in checking.pair_names(empty)]
    at_default = checking.collisions(default_configuration(model.tree), empty)
    for contact in at_default:
        decided[frozenset((contact.a, contact.b))] = "Default"
    counts = dict.fromkeys(pairs, 0)
    q = random_configurations(model.tree, samples, seed)
    for start in range(0, samples, 1000):
        for contacts in checking.collisions(q[start:start + 1000], empty):
            for contact in contacts:
                counts[frozenset((contact.a, contact.b))] += 1
        if progress:
            progress(min(start + 1000, samples), samples)
    for pair, count in counts.items():
        if pair in decided:
            continue
        if count >= ALWAYS_FRACTION * samples:
            decided[pair] = "Always"
        elif count == 0:
            decided[pair] = "Never"
    rows = [tuple(sorted(pair, key=order.get)) + (reason,)
            for pair, reason in decided.items()]
    return sorted(rows, key=lambda r: (order[r[0]], order[r[1]]))
