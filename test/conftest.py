import os
import sys

import pytest
from hypothesis import settings

# Tests import the package from the source tree unless the catkin devel
# space already put it on the path.
_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
if _SRC not in sys.path:
    sys.path.insert(0, _SRC)

# The property and fuzz tests make thousands of models and use each a few
# times: compiling every one with numba would take the best part of an hour.
# They run on the numpy backend; test/test_backends.py runs every kernel on
# both backends against the oracles. (DQ_FK_BACKEND=numba ./run test runs
# everything compiled.)
os.environ.setdefault("DQ_FK_BACKEND", "numpy")

# test/ros/ holds the rostest nodes (run by rostest, under a master of their
# own), never pytest modules, whatever their names.
collect_ignore = ["ros"]

# Seeded: every run tries the same examples, and leaves no database behind.
settings.register_profile("seeded", derandomize=True, deadline=None,
                          database=None, max_examples=200)
settings.load_profile("seeded")


# -- skips fail in CI ------------------------------------------------------------
#
# A test skips when something it needs is missing (the catkin workspace,
# PyKDL, ffmpeg). On a developer's machine that is a skip; in CI, where
# ./run installs everything tools/apt-packages.txt lists, it means the set-up
# is broken, and a skip would turn that into a green run. So with CI set
# (CI=true, as .ci/run and every CI service set it) a skip is a failure
# naming its reason: of a test, of a fixture, or of a whole module
# (pytest.importorskip at import time). Expected failures (xfail) stay as
# they are.

def in_ci():
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def _fail_if_skipped(report):
    if in_ci() and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"skipped in CI (CI={os.environ['CI']}), which must not skip: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_if_skipped(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_if_skipped(outcome.get_result())


# -- LIRL15's collision model ------------------------------------------------------
# Read once a module for the collision and verification tests: LIRL15's
# CollisionModel (urdf/lirl15.urdf with its sphere file and SRDF; the meshes
# read on first use) and its collision meshes as the oracles read them
# (trimesh: collision_oracle.link_meshes). A module with fixtures of its own
# by these names (another robot, another model) uses those.

@pytest.fixture(scope="module")
def model():
    from dq_fk import CollisionModel
    return CollisionModel.from_urdf(os.path.join(os.path.dirname(_SRC), "urdf", "lirl15.urdf"))


@pytest.fixture(scope="module")
def meshes():
    from collision_oracle import link_meshes
    return link_meshes()


# -- the closed form's batch, nudged ------------------------------------------------
# Its answers moved 1e-7 rad off (as rounding near a singularity might leave
# them), their errors 1e-7: the first pass reports them refused by the FK
# check, and ``ClosedForm.all`` asks again without the check, to repair them.

@pytest.fixture
def nudged_batch(monkeypatch):
    import math

    from dq_fk.kinematics import closed_form_batch
    every_solution = closed_form_batch.every_solution

    def nudged(*args):
        found = every_solution(*args)
        checks = args[5]
        if found is None or math.isfinite(checks[0]):
            return None
        q, code, errors, target = found
        return q + 1e-7, code, errors * 0 + 1e-7, target
    monkeypatch.setattr(closed_form_batch, "every_solution", nudged)
