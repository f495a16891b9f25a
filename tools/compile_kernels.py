"""Compile the numba kernels that a first node or command would compile.

The closed form's compiled module (``kernels/closed_form_numba``: the
kernel vectorised across targets, about a minute of CPU from an empty
cache) and LIRL15's own kernels, each entry point on the argument types
the library passes, into dq_fk's cache (``numba_backend.cache_folder``;
numba's machine code next to it). ``./run setup`` runs it, so that a
node started later (the teleop, the trajectory player) loads them in a
second instead of compiling them past its start-up. Nothing to do with
``DQ_FK_BACKEND=numpy`` or without numba; seconds when they are cached.

    .ws/venv/bin/python tools/compile_kernels.py
"""

import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))
import dq_fk  # noqa: E402
from dq_fk.algebra.backend import cached_default  # noqa: E402


def main():
    if cached_default() != "numba":
        print("kernels: numpy backend, nothing to compile")
        return
    start = time.process_time()
    chain = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    tree = dq_fk.KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    q = np.random.default_rng(0).uniform(chain.lower_limits, chain.upper_limits, (100, 6))
    goal = chain.fk(q)
    chain.ik_all(goal), chain.ik_all(goal, respect_limits=False)
    chain.ik_all(goal[0]), chain.ik(goal[0], q[0]), chain.ik(goal)
    link = tree.end_link()
    tree.ik(tree.fk(q[0], links=[link])[0], q[0])
    print(f"kernels: compiled or loaded in {time.process_time() - start:.1f} s of CPU")


if __name__ == "__main__":
    main()
