"""The exact clearance over a verified motion, for a picture of it."""

import numpy as np

PROFILE_STEP = 0.02    # s between the instants of the profile


def clearance_profile(report, model, step=PROFILE_STEP):
    """``(times (T,), clearance (T,))``: the exact clearance (m; negative:
    the deepest penetration) at instants ``step`` apart over the motion
    ``report`` (``verify``'s, on the ``CollisionModel`` ``model``) checked;
    NaN throughout where it checked no collisions."""
    motion = report.motion
    count = max(2, int(np.ceil(motion.duration / step)) + 1)
    times = np.linspace(motion.start, motion.end, count)
    clearance = np.full(count, np.nan)
    if report.stretches is None:
        return times, clearance
    q = motion.at(times)
    for k, (start, end, scene) in enumerate(report.stretches):
        last = k == len(report.stretches) - 1
        inside = np.flatnonzero((times >= start) & ((times <= end) if last else (times < end)))
        if inside.size:
            found = model.clearance(q[inside], scene, report.backend)
            clearance[inside] = [c.distance if c.pair is not None else np.nan for c in found]
    return times, clearance
