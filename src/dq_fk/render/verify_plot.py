"""A picture of what ``dq-fk verify`` found, with matplotlib (Agg: no display).

Three panels over time, one PNG: the exact clearance (mm; the contacts
shaded red, the warning distance dashed), and each joint's speed and
acceleration as a fraction of its limit (1: at the limit; joints without
one are left out), with every violation marked where it is worst. Takes
the report duck-typed (``verification.report.Report``: ``motion``,
``violations``, ``contacts``, ``limits``) so this room need not import it.
"""

import math

import numpy as np

from ..description.files import atomic_output

FIGURE_SIZE = (12.0, 9.0)     # inches
DPI = 100
SAMPLES = 2000
WARNING_DISTANCE = 0.05       # m, as the collision monitor's ~warning_distance


def plot_verification(report, times, clearance, output):
    """Write the PNG ``output``; ``times``, ``clearance``: the exact
    clearance (m) over the motion (``verification.profile``)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib import pyplot
    figure, (top, middle, bottom) = pyplot.subplots(3, 1, figsize=FIGURE_SIZE, sharex=True)
    figure.suptitle(f"{report.robot}: {report.source}" +
                    (f" in {report.scene}" if report.scene else ""))
    _clearance(top, report, times, clearance)
    motion = report.motion
    samples = np.linspace(motion.start, motion.end, SAMPLES)
    for axes, order, kind in ((middle, 1, "velocity"), (bottom, 2, "acceleration")):
        _against_limits(axes, report, samples, motion.at(samples, order), kind)
    bottom.set_xlabel("time (s)")
    for segment in report.segments:
        for axes in (top, middle, bottom):
            axes.axvline(segment.start, color="0.85", linewidth=0.8, zorder=0)
    figure.tight_layout()
    with atomic_output(output) as path:
        figure.savefig(path, dpi=DPI, format="png")
    pyplot.close(figure)


def _clearance(axes, report, times, clearance):
    axes.set_ylabel("clearance (mm)")
    if np.all(np.isnan(clearance)):
        axes.text(0.5, 0.5, "collisions not checked (no collision geometry)",
                  ha="center", va="center", transform=axes.transAxes)
        return
    axes.plot(times, 1000 * clearance, color="tab:green", linewidth=1.2)
    axes.axhline(1000 * WARNING_DISTANCE, color="tab:orange", linestyle="--", linewidth=0.8,
                 label=f"warning {1000 * WARNING_DISTANCE:g} mm")
    axes.axhline(0.0, color="tab:red", linewidth=0.8)
    for contact in report.contacts:
        axes.axvspan(contact.start, max(contact.end, contact.start + 1e-3), color="tab:red",
                     alpha=0.3)
        axes.plot([contact.deepest_at], [-1000 * contact.depth], "x", color="tab:red")
    least = report.clearance
    if least is not None and least.clearance_time is not None:
        axes.plot([least.clearance_time], [1000 * least.clearance], "o", color="black",
                  label=f"least {1000 * least.clearance:.1f} mm, "
                        f"{' - '.join(least.clearance_pair)}")
    axes.legend(loc="upper right", fontsize="small")


def _against_limits(axes, report, samples, values, kind):
    limits = getattr(report.limits, kind)
    axes.set_ylabel(f"{kind} / limit")
    shown = False
    for i, joint in enumerate(report.motion.joints):
        if not math.isfinite(limits[i]):
            continue
        axes.plot(samples, values[:, i] / limits[i], linewidth=1.0, label=joint.name)
        shown = True
    for bound in (1.0, -1.0):
        axes.axhline(bound, color="tab:red", linestyle="--", linewidth=0.8)
    index = {j.name: i for i, j in enumerate(report.motion.joints)}
    for v in report.violations:
        if v.kind == kind:
            ratio = v.value / limits[index[v.joint]]
            axes.plot([v.time], [np.clip(ratio, -3, 3)], "x", color="tab:red", markersize=9)
    if shown:
        axes.legend(loc="upper right", fontsize="small", ncol=3)
    else:
        axes.text(0.5, 0.5, f"no {kind} limits", ha="center", va="center",
                  transform=axes.transAxes)
