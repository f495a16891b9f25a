"""The exact clearance over a verified motion, for a picture of it, and the
state of each instant: clear, near (within a warning distance of the
scene) or bad (in collision, or breaking a limit): the colours of the
planned path in RViz and in ``dq-fk plot``."""

import numpy as np

PROFILE_STEP = 0.02    # s between the instants of the profile
CLEAR, NEAR, BAD = 0, 1, 2


def clearance_profile(report, model, step=PROFILE_STEP, scene_within=None):
    """``(times (T,), clearance (T,))``: the exact clearance (m; negative:
    the deepest penetration) at instants ``step`` apart over the motion
    ``report`` (``verify``'s, on the ``CollisionModel`` ``model``) checked;
    NaN throughout where it checked no collisions. With ``scene_within``
    (m): the clearance to the scene's objects only (a link and a link, such
    as LIRL15's wrist links 2 cm apart, left out), ``inf`` beyond that."""
    motion = report.motion
    count = max(2, int(np.ceil(motion.duration / step)) + 1)
    times = np.linspace(motion.start, motion.end, count)
    clearance = np.full(count, np.nan)
    if report.stretches is None:
        return times, clearance
    q = motion.at(times)
    links = set(model.links)
    for k, (start, end, scene) in enumerate(report.stretches):
        last = k == len(report.stretches) - 1
        inside = np.flatnonzero((times >= start) & ((times <= end) if last else (times < end)))
        if scene_within is not None:
            for i in inside:
                near = [c.distance for c in model.near_pairs(q[i], scene, scene_within,
                                                             report.backend)
                        if not set(c.pair) <= links]
                clearance[i] = min(near, default=np.inf)
        elif inside.size:
            found = model.clearance(q[inside], scene, report.backend)
            clearance[inside] = [c.distance if c.pair is not None else np.nan for c in found]
    return times, clearance


def path_states(report, times, clearance, warning):
    """``(T,)``: ``CLEAR``, ``NEAR`` (clearance below ``warning``) or ``BAD``
    (a contact or a limit violation at that time, the instant nearest each
    one's start included, or a clearance of zero or less) at ``times``."""
    bad = clearance <= 0
    for start, end in [(c.start, c.end) for c in report.contacts] + \
            [(v.start, v.end) for v in report.violations]:
        bad |= (times >= start - 1e-9) & (times <= end + 1e-9)
        bad[np.argmin(np.abs(times - start))] = True   # (an instant between samples)
    return np.where(bad, BAD, np.where(clearance < warning, NEAR, CLEAR))
