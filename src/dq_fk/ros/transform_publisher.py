"""What the dual quaternion transform publisher sends, without ROS.

``TransformPublisher`` takes joint states (names, positions, stamp) and
returns the transforms to broadcast, as ``robot_state_publisher`` would, and
refuses what would put invalid data on ``/tf``:

* a message whose names and positions differ in length, that is empty, or
  whose stamp is not finite, is dropped; unknown joints are ignored; a joint
  named twice, or whose value is NaN or Inf, is left out of the message;
* a joint is published only when its stamp is later than the one it was last
  published with (so tf2 never sees TF_REPEATED_DATA) and, unless
  ``ignore_timestamp``, at least ``1 / publish_frequency`` later; a mimic
  joint follows its master under the same rule (masters first, whatever the
  URDF's order), and not when its value overflows;
* a joint state held back by that interval is not lost: the newest is kept,
  and ``flush`` publishes it, with its own stamp, when the node calls it
  ``Update.trailing_in`` seconds later (the trailing edge of the throttle:
  the last state of a motion reaches /tf). That is one interval after it
  falls due, so that while states keep coming the next one is published
  instead, as before, and /tf never carries more than one state per
  interval;
* a zero stamp is replaced by the current time; when the clock jumps
  backwards (a bag or simulation restarted) the stamps are forgotten;
* a value outside the joint's limits is published (the robot is where it
  says) with a warning; a transform that is not finite is never published.

Every problem becomes a warning whose key names the joint, for the node to
rate-limit; the joints a robot does not have share one key, and one warning
per message, however many there are. Two models: a URDF tree, or a DH chain
whose frames come from the paper's factors ``h_z`` (eq. 10, moving) and
``h_x`` (eq. 12, fixed), with the frame names of the URDF that ``dq-fk urdf``
writes for it (``description.dh_urdf_names``).
"""

import math
from collections import Counter
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..algebra.dual_quaternion import dq_equal, orientation, position
from ..algebra.errors import InputError
from ..algebra.quaternion import PRINTED_MARGIN, SignMemory, rpy_from_quat, wrap_rpy
from ..description.dh_urdf_names import FIXED_SUFFIX, TOOL_LINK, dh_frame_index, link_name
from ..description.model_check import compare, default_frames
from ..description.urdf_from_dh import USABLE_TOLERANCE
from ..kinematics.dh_convention import h_x, moved, screw, screw_components, z_screw

# The node refuses a DH table and URDF that disagree by more than this.
AGREEMENT_TOLERANCE = USABLE_TOLERANCE
# Stamps come as float seconds (rospy's to_sec), which at today's epoch hold
# a stamp to about 0.24 us, while robot_state_publisher compares integer
# nanoseconds: two joint states exactly 1 / publish_frequency apart can
# differ by a hair less in float seconds. A joint is due this much early.
STAMP_RESOLUTION = 5e-7


@dataclass
class Update:
    """The result of one joint state: transforms to send and what went wrong."""

    stamp: float = 0.0
    transforms: list = field(default_factory=list)   # (parent, child, dq)
    warnings: list = field(default_factory=list)     # (key, message)
    # s after which ``flush`` should publish the joints held back, or None
    trailing_in: float = None


class TransformPublisher:
    """Joint states in, ``(parent, child, dq_parent_child)`` transforms out."""

    def __init__(self, tree, chain=None, publish_frequency=50.0,
                 ignore_timestamp=False, tf_prefix=""):
        self.tree = tree
        self.chain = chain
        self.interval = 0.0 if ignore_timestamp or publish_frequency <= 0 \
            else 1.0 / publish_frequency
        self.prefix = tf_prefix.strip("/")
        self._joint_index = {n: i for i, n in enumerate(tree.movable_joint_names)}
        mimics = {j.name: j.mimic for j in tree.movable_joints if j.mimic}

        def depth(name):   # (the tree refused cycles)
            return 1 + depth(mimics[name][0]) if name in mimics else 0
        # masters before the mimics that follow them, whatever the URDF's order
        self._mimics = dict(sorted(mimics.items(), key=lambda m: depth(m[0])))
        self._frames = [(self.frame(j.parent), self.frame(j.child))
                        for j in tree.movable_joints]
        self._last_stamp = {}
        self._held = {}        # joint -> (value, stamp) held back by the interval
        self._last_now = -math.inf
        if chain is not None:
            self._dh_screws = self._dh_mode_screws(chain, tree)
        # {joint: value} of the latest joint states, read by the node's timer
        # threads while ``update`` runs in its subscriber thread: a read-only
        # snapshot, replaced whole (one reference assignment), so a reader
        # that takes it once sees one consistent set of values.
        self.latest_positions = MappingProxyType({})

    def frame(self, link):
        return f"{self.prefix}/{link}" if self.prefix else link

    # -- fixed frames ------------------------------------------------------

    def fixed_transforms(self):
        """``(parent, child, dq)`` of every fixed joint, for ``/tf_static``."""
        transforms = []
        for joint, dq in self.tree.fixed_transforms():
            if self.chain is not None and joint.name in self._dh_fixed:
                dq = self._dh_fixed[joint.name]
            transforms.append((self.frame(joint.parent), self.frame(joint.child), dq))
        return transforms

    # -- joint states ------------------------------------------------------

    def update(self, names, positions, stamp, now):
        """Transforms for one JointState (``stamp`` and ``now`` in seconds)."""
        result = Update(stamp=stamp)
        warn = result.warnings.append
        if len(names) != len(positions):
            if not positions:
                warn(("no positions", f"ignored a JointState about "
                      f"{_listed(names)} without positions"))
            else:
                warn(("lengths", f"ignored a JointState with {len(names)} names "
                      f"and {len(positions)} positions"))
            return result
        if not names:
            warn(("empty", "ignored an empty JointState"))
            return result
        if now < self._last_now:
            warn(("clock", "the clock moved backwards: forgetting the stamps "
                  "published so far"))
            self._last_stamp.clear()
            self._held.clear()
        self._last_now = now
        if not math.isfinite(stamp):
            warn(("stamp", f"ignored a JointState stamped {stamp}"))
            return result
        if stamp == 0.0:
            warn(("zero stamp", "a JointState has stamp 0; using the current time"))
            stamp = result.stamp = now

        values = self._valid_values(names, positions, warn)
        due, held, interval = {}, self._held, self.interval
        last_stamps = self._last_stamp
        for name, value in values.items():
            last = last_stamps.get(name)
            if last is None or (stamp > last and
                                stamp - last >= interval - STAMP_RESOLUTION):
                due[name] = value
            elif stamp > last:   # the newest held back: for ``flush``
                held[name] = (value, stamp)
                wait = last + 2.0 * interval - stamp   # due, plus an interval
                if result.trailing_in is None or wait > result.trailing_in:
                    result.trailing_in = wait
        if held:
            for name in due:
                held.pop(name, None)
        self._publish(due, values, stamp, interval, warn, result)
        return result

    def flush(self):
        """``Update``s publishing the joint states held back (see the
        module's docstring), one per stamp, oldest first."""
        held, self._held = self._held, {}
        by_stamp = {}
        for name, (value, stamp) in held.items():
            by_stamp.setdefault(stamp, {})[name] = value
        updates = []
        for stamp in sorted(by_stamp):
            result = Update(stamp=stamp)
            values = by_stamp[stamp]
            self._publish(dict(values), values, stamp, 0.0, result.warnings.append,
                          result)
            updates.append(result)
        return updates

    def _publish(self, due, values, stamp, interval, warn, result):
        """The transforms of the joints ``due`` (of ``values``, this state's)
        and of the mimics that follow them, into ``result``; their stamps and
        the positions remembered. ``interval``: the mimics' throttle."""
        for mimic, (master, multiplier, offset) in self._mimics.items():
            if mimic not in values and master in due and \
                    self._due(mimic, stamp, interval):
                value = multiplier * due[master] + offset
                if math.isfinite(value):   # (a huge master can overflow it)
                    due[mimic] = value
                else:
                    warn((f"nan {mimic}", f"ignored mimic joint {mimic!r}: "
                          f"its position {value} is not finite"))
        if not due:
            return
        result.transforms = self._transforms(due, warn)
        for name in due:
            self._last_stamp[name] = stamp
        self.latest_positions = MappingProxyType({**self.latest_positions, **due})

    def _valid_values(self, names, positions, warn):
        counts = Counter(names)
        values, unknown = {}, []
        for name, value in zip(names, positions):
            if counts[name] > 1:
                continue
            index = self._joint_index.get(name)
            if index is None:
                unknown.append(name)
                continue
            try:
                value = float(value)
            except (TypeError, ValueError):
                value = math.nan
            if not math.isfinite(value):
                warn((f"nan {name}", f"ignored joint {name!r}: position "
                      f"{value} is not finite"))
                continue
            joint = self.tree.movable_joints[index]
            if not joint.lower <= value <= joint.upper:
                warn((f"limits {name}", f"joint {name!r} at {value:.6g} is "
                      f"outside its limits [{joint.lower:.6g}, {joint.upper:.6g}]"))
            values[name] = value
        if unknown:
            # One warning, whatever the count: a key per name would make a
            # JointState of thousands of strangers thousands of log lines
            # (seconds of work) and grow the node's rate limiter for ever.
            count = f" ({len(unknown)} names)" if len(unknown) > 5 else ""
            warn(("unknown", f"ignored {_listed(unknown)}{count}: not a "
                  f"movable joint of {self.tree.name}"))
        for name in sorted(n for n, c in counts.items() if c > 1):
            warn((f"twice {name}", f"ignored joint {name!r}: named "
                  f"{counts[name]} times in one JointState"))
        return values

    def _due(self, name, stamp, interval):
        last = self._last_stamp.get(name)
        return last is None or (stamp > last and
                                stamp - last >= interval - STAMP_RESOLUTION)

    def _transforms(self, due, warn):
        """``(parent, child, dq)`` of the joints in ``due`` (name -> value).

        Each ``dq`` is 8 Python floats: a handful of transforms per message
        costs less on floats than in numpy.
        """
        dqs = self._dh_moving(due) if self.chain is not None else {}
        if len(dqs) < len(due):   # joints the DH table does not give
            movable = [0.0] * len(self._frames)
            for name, value in due.items():
                movable[self._joint_index[name]] = value
            from_tree = self.tree.joint_transforms(movable).tolist()
            for name in due:
                if name not in dqs:
                    dqs[name] = from_tree[self._joint_index[name]]
        transforms = []
        isfinite = math.isfinite
        for name in due:
            dq = dqs[name]
            if not all(map(isfinite, dq)):
                warn((f"overflow {name}", f"ignored joint {name!r}: its "
                      f"transform is not finite"))
                continue
            parent, child = self._frames[self._joint_index[name]]
            transforms.append((parent, child, dq))
        return transforms

    # -- DH mode -------------------------------------------------------------

    def _dh_mode_screws(self, chain, tree):
        """Check the DH table against the URDF; ``{URDF joint name: its DH
        row's z screw}`` (``dh_convention.z_screw``, made once here rather
        than per joint state).

        Raises ``InputError`` naming the first frame that disagrees.
        """
        for error in compare(chain, tree, frames=default_frames(chain, tree),
                             samples=200):
            if error.worst() > AGREEMENT_TOLERANCE:
                raise InputError(
                    f"the DH table and the URDF disagree at frame "
                    f"{error.frame}: position {error.position_error:.3g} m, "
                    f"rotation {error.rotation_error:.3g} rad")
        screws = {}
        self._dh_fixed = {}
        q = np.random.default_rng(0).uniform(-1.0, 1.0, (8, chain.dof))
        for i, joint in enumerate(chain.joints):
            screws[joint.name] = z_screw(joint)
            urdf_joint = tree.joints_by_name[joint.name]
            movable = np.zeros((len(q), len(tree.movable_joints)))
            movable[:, self._joint_index[joint.name]] = q[:, i]
            urdf = tree.joint_transforms(movable)[:, self._joint_index[joint.name]]
            h_z = screw("z", *moved(screws[joint.name], q[:, i]))
            if not np.all(dq_equal(h_z, urdf,
                                   AGREEMENT_TOLERANCE)):
                raise InputError(
                    f"URDF joint {joint.name!r} (child frame {urdf_joint.child}) "
                    f"is not h_z of DH row {i + 1}; was the URDF written by "
                    f"dq-fk urdf for this table?")
            fixed = tree.joints_by_name.get(f"{joint.name}{FIXED_SUFFIX}")
            if fixed is not None:
                factor = h_x(joint.a, joint.alpha)
                if not dq_equal(factor, fixed.origin, AGREEMENT_TOLERANCE):
                    raise InputError(
                        f"URDF joint {fixed.name!r} (child frame {fixed.child}) "
                        f"is not h_x of DH row {i + 1}")
                self._dh_fixed[fixed.name] = factor
        return screws

    def _dh_moving(self, due):
        """``h_z(theta_i, d_i)`` (eq. 10) of the DH joints in ``due``, 8 floats each.

        The arithmetic of ``dh_convention.screw``: numpy's cos and sin on one
        array of the half angles (so the same values to the bit), the rest
        on floats.
        """
        names, theta, d = [], [], []
        for name, value in due.items():
            row_screw = self._dh_screws.get(name)
            if row_screw is None:
                continue
            angle, distance = moved(row_screw, value)
            names.append(name)
            theta.append(angle)
            d.append(distance)
        if not names:
            return {}
        half = 0.5 * np.array(theta)
        return {name: screw_components("z", c, s, d_i)
                for name, c, s, d_i in zip(names, np.cos(half).tolist(),
                                           np.sin(half).tolist(), d)}

    # -- the printed pose ----------------------------------------------------

    def default_print_frame(self):
        """``tool0`` if the URDF has it, else the last DH frame or leaf link."""
        if TOOL_LINK in self.tree.link_names:
            return TOOL_LINK
        if self.chain is not None:
            return link_name(self.chain.dof)
        return self.tree.link_names[-1]

    def pose_of(self, link, positions=None):
        """Pose of ``link`` in the root at ``positions`` (a snapshot of
        ``latest_positions``; by default the latest).

        In DH mode a DH frame or the tool comes from the chain, the product
        of eq. 17 links (eq. 18); other links come from the tree.
        """
        latest = self.latest_positions if positions is None else positions
        if self.chain is not None:
            q = [latest.get(n, 0.0) for n in self.chain.joint_names]
            if link == TOOL_LINK:
                return self.chain.fk(q)
            index = dh_frame_index(link, self.chain.dof)
            if index is not None:
                return self.chain.fk_all(q)[index - 1]
        q = [latest.get(n, 0.0) for n in self.tree.joint_names]
        return self.tree.fk(q)[self.tree.link_index(link)]


def _listed(names):
    shown = ", ".join(repr(n) for n in list(names)[:5])
    return shown + (", ..." if len(names) > 5 else "") if names else "no joints"


def pose_header(frame, root):
    """Column titles for ``pose_line``, the same width as its lines."""
    return (f"{'t (s)':>10} | {'x':>8} {'y':>8} {'z':>8} (m) | "
            f"{'qw':>7} {'qx':>7} {'qy':>7} {'qz':>7} | "
            f"{'roll':>7} {'pitch':>7} {'yaw':>7} (deg)   {frame} in {root}")


def pose_line(seconds, dq, signs=None):
    """One fixed-width line: position (eq. 19), quaternion (eq. 20), rpy.

    ``seconds`` since the node started. ``signs``: the ``SignMemory`` of the
    lines printed before (the node keeps one), so that where the sign of the
    quaternion is ambiguous it stays the sign of the line before.
    """
    p = position(dq)
    # q and -q are one rotation: the printed digits choose (canonical_sign).
    r = (SignMemory() if signs is None else signs)(orientation(dq))
    rpy = np.degrees(wrap_rpy(rpy_from_quat(r), PRINTED_MARGIN))
    # Rounded before printing, so a -1e-17 shows as 0.0000, not -0.0000.
    p, r, rpy = (np.round(v, digits) + 0.0 for v, digits in ((p, 4), (r, 4), (rpy, 2)))
    return (f"{seconds:10.3f} | {p[0]:+8.4f} {p[1]:+8.4f} {p[2]:+8.4f}     | "
            f"{r[0]:+7.4f} {r[1]:+7.4f} {r[2]:+7.4f} {r[3]:+7.4f} | "
            f"{rpy[0]:+7.2f} {rpy[1]:+7.2f} {rpy[2]:+7.2f}")


def stale_note(age):
    """Said after a ``pose_line`` when the last joint state is ``age`` s old."""
    return f"   stale: last joint state {age:.1f} s ago"
