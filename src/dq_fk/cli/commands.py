"""The ``dq-fk`` commands: each reads its files, calls the library, prints.

``fk``, ``urdf``, ``check``, ``render``, ``plot`` (of a trajectory, or of
a bag: ``render.tracking_plot``), and ``ik`` and ``jacobian``
(``task_space``). Bad input is an ``InputError``, which
``main`` prints as one line.
"""

import json
import os
import re
import sys

import numpy as np

from ..algebra.errors import InputError, shown
from ..description.dh_yaml import load_dh_table
from ..description.files import write_atomically
from ..description.joint_limits_file import limits_for
from ..description.model_check import compare
from ..description.urdf_from_dh import generator_tolerance, urdf_from_dh
from ..kinematics.dh_convention import REVOLUTE
from ..kinematics.kinematic_tree import KinematicTree
from ..kinematics.trajectory import JointTrajectory
from .pose_report import format_pose, limit_warnings, overflow, pose_record

# A robot name that may become a file name: no folders, no "..".
SAFE_FILE_NAME = re.compile(r"(?!\.\.?$)[A-Za-z0-9_.-]+")


def _configuration(args, chain):
    if args.named is not None:
        if args.named not in chain.named_configurations:
            names = ", ".join(chain.named_configurations) or "none"
            raise InputError(f"{args.dh}: no named configuration "
                             f"{args.named!r} (the file has: {names})")
        return chain.named_configurations[args.named]
    if len(args.q) != chain.dof:
        raise InputError(f"--q: {chain.name} has {chain.dof} joints "
                         f"({', '.join(chain.joint_names)}), got "
                         f"{len(args.q)} values")
    q = np.array(args.q)
    if args.deg:
        revolute = np.array([j.type == REVOLUTE for j in chain.joints])
        q = np.where(revolute, np.radians(q), q)
    return q


def command_fk(args):
    chain = load_dh_table(args.dh)
    q = _configuration(args, chain)
    for warning in limit_warnings(chain.joints, q, degrees=args.deg):
        print(f"dq-fk: warning: {warning}", file=sys.stderr)
    poses = []
    if args.all:
        poses = [(f"frame {i + 1} ({joint.name})", dq)
                 for i, (joint, dq) in enumerate(zip(chain.joints, chain.fk_all(q)))]
    poses.append(("tool", chain.fk(q)))
    problem = overflow(chain.joints, q, poses)
    if problem:
        raise InputError(f"{'--named ' + args.named if args.named else '--q'}: {problem}")
    records = [pose_record(name, dq) for name, dq in poses]
    if args.json:
        print(json.dumps({"robot": chain.name, "dh": args.dh,
                          "convention": chain.convention,
                          "joints": chain.joint_names, "q": q.tolist(),
                          "poses": records}, indent=2, allow_nan=False))
        return 0
    values = "  ".join(f"{v:+.4f}" for v in q)
    print(f"{chain.name} ({chain.convention} DH, {args.dh})"
          + (f", {args.named}" if args.named else ""))
    print(f"q (rad | m): {values}")
    print("poses in the base frame:")
    print("\n".join(format_pose(r) for r in records))
    return 0


def command_urdf(args):
    chain = load_dh_table(args.dh)
    if args.output is None and not SAFE_FILE_NAME.fullmatch(chain.name):
        raise InputError(f"{args.dh}: robot: {shown(chain.name)} cannot name "
                         f"a file in urdf/; give --output")
    output = args.output or os.path.join("urdf", f"{chain.name}.urdf")
    search = [os.getcwd()] + ([os.path.dirname(os.path.abspath(output))]
                              if output != "-" else [])
    tolerance = generator_tolerance(chain, args.dh)
    text = urdf_from_dh(chain, args.dh, args.meshes, search)
    tree = KinematicTree.from_urdf_string(text, source=f"generated {output}")
    failures = [e for e in compare(chain, tree, samples=200)
                if e.worst() > tolerance]
    if failures:
        raise InputError(f"{args.dh}: internal error, the generated URDF "
                         f"disagrees at {failures[0].frame}")
    if output == "-":
        sys.stdout.write(text)
    else:
        write_atomically(output, text)
        print(f"wrote {output}: {len(tree.link_names)} links, "
              f"{len(tree.joints)} joints ({chain.convention} DH, "
              f"{'meshes ' + args.meshes if args.meshes else 'no meshes'})")
    return 0


def command_check(args):
    from ..description.urdf_reader import read_urdf_file, report
    if args.frames and not args.dh:
        raise InputError("--frames: names the DH frames, so needs --dh")
    chain = load_dh_table(args.dh) if args.dh else None
    document = read_urdf_file(args.urdf)
    summary, warnings = report(document, args.require_meshes)
    if chain is None:
        print("\n".join([summary] + (warnings or ["no warnings"])))
        return 0
    errors = compare(chain, document.tree, frames=args.frames, samples=args.samples,
                     seed=args.seed)
    print(f"{args.urdf} against {args.dh}: {args.samples} configurations "
          f"(seed {args.seed}), tolerance {args.tolerance:g}")
    print(f"  {'frame':<16} {'position (m)':>14} {'rotation (rad)':>15}")
    for e in errors:
        flag = "  DISAGREES" if e.worst() > args.tolerance else ""
        print(f"  {e.frame:<16} {e.position_error:14.3e} "
              f"{e.rotation_error:15.3e}{flag}")
    bad = [e for e in errors if e.worst() > args.tolerance]
    if not bad:
        print(f"all {len(errors)} frames agree within {args.tolerance:g}")
    if warnings:
        print("\n".join(warnings))
    if not bad:
        return 0
    first = bad[0]
    q = " ".join(f"{v:+.4f}" for v in first.worst_q)
    print(f"dq-fk check: {len(bad)} frame(s) disagree; first {first.frame}: "
          f"position {first.position_error:.3e} m, rotation "
          f"{first.rotation_error:.3e} rad, worst at q = [{q}]", file=sys.stderr)
    return 1


def command_render(args):
    from ..render.command import job_from_arguments, run_render
    from ..render.errors import EXIT_SIGNAL_BASE, RenderError, exit_status
    job = job_from_arguments(args)
    try:
        paths = run_render(job)
    except RenderError as error:
        print(f"dq-fk render: error: {error}", file=sys.stderr)
        return exit_status(error)
    except KeyboardInterrupt:      # before the render's signal guard is up
        print("dq-fk render: error: stopped by SIGINT", file=sys.stderr)
        return EXIT_SIGNAL_BASE + 2
    print("\n".join(paths.values()))
    return 0


def command_plot(args):
    from ..render.plot import plot_trajectory
    source, kind = (args.bag, "_tracking.png") if args.bag else (args.trajectory, "_plot.png")
    output = args.output or os.path.splitext(os.path.basename(source))[0] + kind
    if os.path.lexists(output) and not args.force:   # as dq-fk render
        raise InputError(f"{output}: already there; give --force to overwrite, or "
                         f"another --output")
    chain = load_dh_table(args.dh)
    if args.bag:
        return _plot_tracking(args, chain, output)
    limits = limits_for(args.limits, chain.name, chain.joints, [args.dh, args.trajectory])
    trajectory = JointTrajectory.from_file(args.trajectory, chain.joints, model=chain,
                                           limits=limits)
    states = None
    if args.scene:
        from .verify import path_states_of
        states = path_states_of(args, trajectory, limits)
    summary = plot_trajectory(chain, trajectory, output, samples=args.samples,
                              states=states)
    low, high = summary["lower"], summary["upper"]
    print(f"wrote {output}: {summary['samples']} samples over "
          f"{trajectory.duration:g} s, tool path {summary['length']:.3f} m, "
          f"x {low[0]:+.3f}..{high[0]:+.3f}  y {low[1]:+.3f}..{high[1]:+.3f}  "
          f"z {low[2]:+.3f}..{high[2]:+.3f} m")
    return 0


def _plot_tracking(args, chain, output):
    from ..render.tracking_plot import plot_tracking
    s = plot_tracking(chain, args.bag, output, args.goal)
    print(f"wrote {output}: trajectory {s['goal']} of {s['goals']}, {s['points']} points "
          f"over {s['duration']:g} s, {s['states']} joint states; largest joint error "
          f"{s['joint_error']:+.6f} {s['unit']} ({s['joint']}, at {s['joint_error_time']:.3f} s); "
          f"tool off its path by at most {1000 * s['off_path']:.6f} mm, "
          f"{1000 * s['lag']:.6f} mm from where the plan has it")
    return 0


def command_task_space(args):
    """dq-fk ik and dq-fk jacobian (``task_space``)."""
    from . import task_space as report
    model = report.Model(args.dh, args.urdf, args.link)
    if args.command == "jacobian":
        outcome = report.jacobian_report(model, args.q, args.frame, args.deg)
    else:
        outcome = (report.ik_all_report if args.all else report.ik_report)(
            model, args.pose, args.rpy, args.seed, args.deg)
    record, text, warnings, status = outcome
    for warning in warnings:
        print(f"dq-fk: warning: {warning}", file=sys.stderr)
    # (allow_nan=False: never Infinity or NaN, which are not JSON)
    print(json.dumps(record, indent=2, allow_nan=False) if args.json else text)
    return status
