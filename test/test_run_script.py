"""``./run`` as a user runs it: one test file, one rostest, the demo's exit status.

Issue 21, points 21 and 25: ``./run test ARGS`` always ran every rostest and
the whole test folder (8 min 50 s for one file); there was no way to run
one rostest; ``./run demo`` exited 0 after a configuration error had ended
the launch; the README's example left an ``out/`` folder git did not ignore.
Each case runs ``./run`` itself (its set-up is seconds when nothing changed).
"""

import os
import re
import shutil
import subprocess

import pytest

from dq_fk.system.ports import free_port

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TIMEOUT = 300


def run(*args, env=None):
    return subprocess.run([os.path.join(ROOT, "run"), *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT,
                          stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def ready():
    if not os.path.isfile(os.path.join(ROOT, ".ws", "catkin", "devel", "setup.bash")):
        pytest.skip("needs the set-up: run through ./run test")


def test_help_says_how_to_run_one_file_and_one_rostest():
    result = run("--help")
    assert result.returncode == 0
    assert "./run test FILE... [ARGS]" in result.stdout
    assert "./run rostest NAME [ARGS]" in result.stdout


def test_one_pytest_file_runs_alone(ready):
    result = run("test", "test/test_transform_dual_quaternion.py", "-q")
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "rostest" not in result.stdout       # no rostest ran
    count = subprocess.run(
        [os.path.join(ROOT, ".ws", "venv", "bin", "python3"), "-m", "pytest", "-q",
         "--collect-only", "test/test_transform_dual_quaternion.py"], cwd=ROOT,
        capture_output=True, text=True, timeout=TIMEOUT).stdout
    collected = int(re.search(r"(\d+) tests? collected", count).group(1))
    assert re.search(rf"\b{collected} passed", result.stdout), result.stdout[-500:]


def test_one_rostest_runs_alone(ready):
    result = run("rostest", "test/ros/arm_dh_mode.test")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "SUMMARY" in result.stdout and "RESULT: SUCCESS" in result.stdout


@pytest.mark.parametrize("args, message", [
    (["rostest", "nosuch"], "rostest: no test/ros/nosuch.test; there are: "),
    (["rostest"], "rostest: which? ./run rostest NAME, one of: "),
])
def test_a_rostest_that_is_not_there_is_exit_2(ready, args, message):
    result = run(*args)
    assert result.returncode == 2
    assert message in result.stderr and "faults" in result.stderr


def test_the_demo_passes_a_configuration_error_on(ready, tmp_path):
    if shutil.which("roslaunch") is None:
        pytest.skip("needs ROS")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "ROS_HOSTNAME")}
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}", ROS_IP="127.0.0.1",
               ROS_LOG_DIR=str(tmp_path))
    result = run("demo", "trajectory:=/no/such/trajectory.yaml", env=env)
    assert result.returncode == 2, result.stdout[-2000:] + result.stderr[-2000:]
    assert "/no/such/trajectory.yaml: cannot read" in result.stderr
    assert ("demo: FAILED: a required node stopped (exit code 2), which ended the "
            "launch") in result.stderr


def test_the_readme_s_output_folder_is_ignored_by_git():
    if shutil.which("git") is None or subprocess.run(
            ["git", "rev-parse"], cwd=ROOT, capture_output=True).returncode:
        pytest.skip("not a git checkout")
    for path in ("out/circle_initial.png", "out/pick_and_place_motion.mp4"):
        assert subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0
