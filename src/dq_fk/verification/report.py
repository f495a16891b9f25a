"""What ``verify`` found, as a person reads it at a glance and as JSON.

``Report.text()`` is a table, one row per segment (its time, least
clearance and the pair, least singular value of the tool's Jacobian), then
every contact and limit violation with the segment, time, joint, value and
limit; ``as_dict()`` holds the same for ``json.dumps``. ``ok``: nothing
collides and no limit is broken (a singularity warning alone is ok).
"""

import math
from dataclasses import dataclass, field

from ..kinematics.trajectory import SampledTrajectory

_UNITS = {"position": "rad", "velocity": "rad/s", "acceleration": "rad/s^2",
          "jerk": "rad/s^3"}


@dataclass
class SegmentReport:
    label: str
    start: float
    end: float
    least_singular_value: float = math.nan
    singular_time: float = math.nan
    manipulability: float = math.nan
    near_singularity: bool = False
    clearance: float = math.inf     # m; negative: the deepest penetration
    clearance_time: float = None
    clearance_pair: tuple = None

    @property
    def duration(self):
        return self.end - self.start


def segments_of(trajectory):
    """A ``SegmentReport`` per segment of a program, or per pair of
    successive waypoints of a joint trajectory."""
    if isinstance(trajectory, SampledTrajectory) and trajectory.segments:
        return [SegmentReport(label, float(t0), float(t1))
                for label, t0, t1 in trajectory.segments]
    times = [float(t) for t in trajectory.times]
    if len(times) == 1:
        return [SegmentReport("waypoints[0] (held)", times[0], times[0])]
    return [SegmentReport(f"waypoints[{k}] to [{k + 1}]", times[k], times[k + 1])
            for k in range(len(times) - 1)]


@dataclass
class Report:
    source: str
    robot: str
    scene: str
    duration: float
    segments: list
    limits: object
    violations: list = field(default_factory=list)
    sweep: object = None            # sweep.Sweep, None: collisions not checked
    seconds: float = 0.0
    # what was checked, for a plot: the motion.Motion, [(start, end, scene)]
    motion: object = None
    stretches: list = None
    backend: str = None             # of the sphere checks

    @property
    def contacts(self):
        return self.sweep.contacts if self.sweep else []

    @property
    def ok(self):
        return not self.violations and not self.contacts

    @property
    def clearance(self):
        """The least clearance's ``SegmentReport`` (None: not checked)."""
        if self.sweep is None:
            return None
        return min(self.segments, key=lambda s: s.clearance)

    def segment_at(self, t):
        """The label of the segment running at ``t`` (the first of those
        meeting there)."""
        for segment in self.segments:
            if segment.start <= t <= segment.end:
                return segment.label
        return self.segments[-1].label if t > self.segments[-1].end else self.segments[0].label

    def as_dict(self):
        least = self.clearance
        return {
            "source": self.source, "robot": self.robot, "scene": self.scene,
            "ok": self.ok, "duration": self.duration,
            "clearance": None if least is None else {
                "distance": _number(least.clearance), "time": least.clearance_time,
                "segment": least.label, "pair": list(least.clearance_pair or ())},
            "segments": [{
                "label": s.label, "start": s.start, "end": s.end, "duration": s.duration,
                "clearance": _number(s.clearance), "clearance_time": s.clearance_time,
                "clearance_pair": list(s.clearance_pair or ()),
                "least_singular_value": s.least_singular_value,
                "singular_time": s.singular_time, "manipulability": s.manipulability,
                "near_singularity": s.near_singularity} for s in self.segments],
            "collisions": [{
                "pair": list(c.pair), "start": c.start, "end": c.end, "depth": c.depth,
                "deepest_at": c.deepest_at, "segment": self.segment_at(c.start)}
                for c in self.contacts],
            "violations": [{
                "kind": v.kind, "joint": v.joint, "segment": self.segment_at(v.start),
                "start": v.start, "end": v.end, "time": v.time, "value": _number(v.value),
                "limit": v.limit, "velocity_step": v.step, "loop_jump": v.jump}
                for v in self.violations],
            "limits_from": dict(self.limits.sources),
            "checks": None if self.sweep is None else {
                "exact": self.sweep.exact_checks,
                "sphere_configurations": self.sweep.sphere_checks},
            "seconds": self.seconds}

    def problems(self):
        """One line per contact, then per limit violation: what the table
        ends with, and what the trajectory player logs."""
        problems = []
        for c in self.contacts:
            problems.append(f"COLLISION {c.pair[0]} - {c.pair[1]} from t = {c.start:.3f} "
                            f"to {c.end:.3f} s ({self.segment_at(c.start)}), deepest "
                            f"{1000 * c.depth:.1f} mm at {c.deepest_at:.3f} s")
        for v in self.violations:
            unit = _UNITS[v.kind]
            what = (f"the velocity steps by {v.step:+.4g} rad/s" if v.step is not None
                    else f"the loop jumps by {v.jump:+.4g} rad from its end to its start"
                    if v.jump is not None else f"{v.value:+.4g} {unit}, limit {v.limit:+.4g}")
            problems.append(f"LIMIT {v.kind} {v.joint} at t = {v.time:.3f} s "
                            f"({self.segment_at(v.start)}; {v.start:.3f} to {v.end:.3f} "
                            f"s): {what}")
        return problems

    def text(self):
        lines = [f"{self.robot}: {self.source}" + (f" in {self.scene}" if self.scene else ""),
                 f"{'segment':<34} {'start s':>8} {'time s':>7} {'clearance mm':>12}  "
                 f"{'closest pair':<22} {'least sv':>8}"]
        for s in self.segments:
            clearance = "-" if self.sweep is None or not math.isfinite(s.clearance) \
                else f"{1000 * s.clearance:.1f}"
            pair = " - ".join(s.clearance_pair) if s.clearance_pair else ""
            flag = "  near a singularity" if s.near_singularity else ""
            lines.append(f"{s.label[:34]:<34} {s.start:8.3f} {s.duration:7.3f} "
                         f"{clearance:>12}  {pair[:22]:<22} {s.least_singular_value:8.3f}{flag}")
        lines.append(f"cycle time {self.duration:.3f} s")
        least = self.clearance
        if least is None:
            lines.append("collisions: not checked (no collision geometry)")
        elif math.isfinite(least.clearance):
            lines.append(f"least clearance {1000 * least.clearance:.1f} mm at t = "
                         f"{least.clearance_time:.3f} s ({least.label}), "
                         f"{' - '.join(least.clearance_pair)}")
        lines += self.problems()
        lines.append("ok: no collision, every limit kept" if self.ok else
                     f"NOT OK: {len(self.contacts)} collision(s), "
                     f"{len(self.violations)} limit violation(s)")
        return "\n".join(lines)


def _number(value):
    """JSON has no inf: None for it."""
    return value if math.isfinite(value) else None
