"""Step 1 of the mesh pipeline: the joint axes of every LIRL15 body, from the DH table.

Run with the project's python (it imports ``dq_fk``); ``make_meshes.sh`` does:

    PYTHONPATH=src .ws/venv/bin/python tools/blender/dh_geometry.py \
        config/lirl15_dh.yaml OUT.json

It writes a JSON file that the Blender step (``make_meshes.py``) reads, so
Blender's own python needs neither ``dq_fk`` nor ``yaml``. Everything is at
q = 0, in metres:

* ``bodies[name]``: for ``base_link`` (DH frame 0) and ``link_i`` (DH frame
  ``i``), expressed in that body's own DH frame:
  - ``prev_axis_point`` / ``prev_axis_dir``: joint ``i``'s axis, i.e. frame
    ``i-1``'s origin and z axis seen from frame ``i`` (the inverse of link
    ``i``'s transform); for ``base_link``, joint 1's axis (origin, +z);
  - ``prev_d``: ``d_i``, so ``prev_axis_point + prev_d * prev_axis_dir`` is
    where the common normal to joint ``i+1``'s axis leaves joint ``i``'s axis;
  - ``next_axis_point`` / ``next_axis_dir``: joint ``i+1``'s axis, frame
    ``i``'s own origin and z axis (for ``link_6``: the flange axis);
* ``frames_in_base[config][k]``: 4x4 pose of DH frame ``k`` (0..6) in
  ``base_link`` for q = 0 (``zero``) and every named configuration of the
  table, for previews.
"""

import json
import sys

import numpy as np

import dq_fk

BODY_NAMES = ["base_link"] + [f"link_{i}" for i in range(1, 7)]


def _vec(values):
    return [round(float(v), 12) + 0.0 for v in values]


def geometry(dh_path):
    chain = dq_fk.DHChain.from_yaml(dh_path)
    if chain.dof != 6:
        raise SystemExit(f"{dh_path}: expected 6 joints, got {chain.dof}")
    q0 = np.zeros(chain.dof)
    links = [dq_fk.matrix_from_dq(dq) for dq in chain.links(q0)]  # frame i in i-1
    bodies = {"base_link": {
        "frame": 0,
        "prev_axis_point": [0.0, 0.0, 0.0], "prev_axis_dir": [0.0, 0.0, 1.0],
        "prev_d": chain.joints[0].d,
        "next_axis_point": [0.0, 0.0, 0.0], "next_axis_dir": [0.0, 0.0, 1.0],
    }}
    for i, (joint, t_prev_i) in enumerate(zip(chain.joints, links), start=1):
        t_i_prev = np.linalg.inv(t_prev_i)                      # frame i-1 in frame i
        bodies[f"link_{i}"] = {
            "frame": i,
            "joint": joint.name,
            "prev_axis_point": _vec(t_i_prev[:3, 3]),
            "prev_axis_dir": _vec(t_i_prev[:3, 2]),
            "prev_d": joint.d,
            "a": joint.a,
            "next_axis_point": [0.0, 0.0, 0.0],
            "next_axis_dir": [0.0, 0.0, 1.0],
        }
    configs = {"zero": q0}
    configs.update(getattr(chain, "named_configurations", {}) or {})
    frames = {}
    for name, q in configs.items():
        poses = [np.eye(4)] + [dq_fk.matrix_from_dq(dq) for dq in chain.fk_all(q)]
        frames[name] = [[_vec(row) for row in pose] for pose in poses]
    return {"source": str(dh_path), "robot": chain.name, "bodies": bodies,
            "frames_in_base": frames}


def main(argv):
    if len(argv) != 3:
        raise SystemExit("usage: dh_geometry.py DH_TABLE.yaml OUT.json")
    with open(argv[2], "w", encoding="utf-8") as out:
        json.dump(geometry(argv[1]), out, indent=1, sort_keys=True)
        out.write("\n")


if __name__ == "__main__":
    main(sys.argv)
