"""A URDF tree's inverse kinematics in closed form, through its DH chain.

``KinematicTree.ik_all`` and ``ik`` hand the link's serial chain
(``tree_dh.chain_of``) to ``DHChain``'s closed form and give the answers in
the tree's joint order (``joint_names``). The tree's joints outside the
chain (another branch, a joint past the link) do not move the link: they
keep ``q0``'s values, else the middle of their limits (0 without limits),
as the numerical search leaves them, since it starts there and their
Jacobian columns are zero. ``ik`` gives a joint without limits (continuous)
the turn nearest ``q0``'s value.
"""

import numpy as np

from ..algebra.checks import as_array, require_finite
from . import arm_configurations, closed_form_ik, inverse_kinematics, tree_dh
from .closed_form_arms import NoClosedForm


def end_links(joints, leaves):
    """The ``leaves`` where the arm ends: a leaf fixed (through fixed joints
    only) to a link that the tree goes on from to another leaf's mount is a
    frame on the arm, not its end (REP 199's ``base`` on ``base_link`` in
    every ROS-Industrial URDF, a marker frame on ``link_1``)."""
    joint_of = {j.child: j for j in joints}

    def mount(link):
        while link in joint_of and joint_of[link].type == "fixed":
            link = joint_of[link].parent
        return link

    def above(link):
        while link in joint_of:
            link = joint_of[link].parent
            yield link
    carried = {a for leaf in leaves for a in above(mount(leaf))}
    return [leaf for leaf in leaves if mount(leaf) not in carried]


def cached(chains, tree, link):
    """``tree_dh.chain_of(tree, link)`` kept in ``chains``, its
    ``NoClosedForm`` too (raised again on each call); the columns a slice
    where they follow each other (the usual arm: a view, not numpy's
    indexing by a list, some 1 us each time)."""
    if link not in chains:
        try:
            chain, columns = tree_dh.chain_of(tree, link)
            chains[link] = chain, slice(columns[0], columns[-1] + 1) \
                if columns == list(range(columns[0], columns[-1] + 1)) else np.array(columns)
        except NoClosedForm as why:
            chains[link] = why
    if isinstance(chains[link], NoClosedForm):
        raise NoClosedForm(str(chains[link]))
    return chains[link]


def closed_form_or_none(chain_of_link, link):
    """The closed form of ``chain_of_link(link)``'s chain, or None."""
    try:
        return chain_of_link(link)[0].closed_form
    except NoClosedForm:
        return None


def others(problem, q0):
    """``q0`` as the tree takes it (clipped into the limits, ``(1 or N, n)``),
    else the middle of the limits ``(n,)``; ``InputError`` naming ``q0``."""
    if q0 is None:
        return q0, problem.middle
    q0 = require_finite(as_array(q0, len(problem.joint_names), "q0"), "q0")
    return q0, inverse_kinematics.clipped(q0, problem.lower, problem.upper)


def ik_all(chain, columns, problem, target, q0, respect_limits, backend):
    """``closed_form_ik.IKSolutions`` of the chain, rows in the tree's order."""
    q0, fill = others(problem, q0)
    solutions = chain.ik_all(target, None if q0 is None else q0[..., columns],
                             respect_limits, backend)
    fill = fill.reshape(-1, len(problem.joint_names))
    q = np.empty((len(solutions), fill.shape[1]))
    q[...] = fill if len(fill) == 1 else fill[solutions.target]
    q[:, columns] = solutions.q
    solutions.q, solutions.columns = q, columns   # (the chain's answer is this call's own)
    return solutions


def ik(chain, columns, problem, target, q0, configuration, options):
    """``chain.ik`` by its closed form, ``q`` in the tree's order."""
    q0, fill = others(problem, q0)
    asked = {} if configuration is None else arm_configurations.wanted(configuration, 6)
    # a joint without limits has one solution in (-pi, pi]: it is chosen by
    # q0's value there, then given the turn nearest q0 (a drag past pi goes on)
    start = None if q0 is None else q0[..., columns]
    free = chain.closed_form.unlimited if q0 is not None and "turns" not in asked else ()
    if len(free):
        start = start.copy()   # (a view of the caller's ``q0`` where the columns are a slice)
        start[..., free] -= 2 * np.pi * arm_configurations.turns_of(start[..., free])
    result = closed_form_ik.solve(chain.closed_form, target, start, configuration,
                                  **options)
    chosen = result.q
    if len(free):
        chosen[..., free] += 2 * np.pi * np.round(
            (q0[..., columns][..., free] - chosen[..., free]) / (2 * np.pi))
    shape, n = chosen.shape[:-1], len(problem.joint_names)
    fill = fill.reshape(-1, n)
    q = np.empty(shape + (n,))
    q[...] = fill[0] if len(fill) == 1 else fill.reshape(shape + (n,))
    q[..., columns] = chosen
    result.q = q     # (the result is this call's own)
    return result
