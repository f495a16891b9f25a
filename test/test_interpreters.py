"""After ``source devel/setup.bash``, the README's commands find a python3
that imports rospy, whatever python3 came first on PATH before.

The shell here starts with a fake ``python3`` first on PATH (as a pyenv
shim is on many machines): a link to ``false``, which imports nothing. Sourcing the
workspace's setup.bash must put the venv the workspace was built with
first (env-hooks/50.lirl15_python.sh.develspace.in), so that
``python3``, ``#!/usr/bin/env python3`` programs (Debian's
joint_state_publisher, which ``dq-fk render`` runs), ``dq-fk`` and
``rosrun lirl15 dq-fk`` all work.
"""

import os
import shlex
import shutil
import subprocess

import pytest

from workspace import ROOT, devel_space

DEADLINE = 60.0             # s for one shell


@pytest.fixture
def shell(tmp_path):
    """``run(commands)``: bash with the fake python3 first on PATH; with
    ``source=True`` (the default) after sourcing the workspace."""
    setup = os.path.join(devel_space(), "setup.bash")
    if not os.path.isfile(setup):
        pytest.skip(f"needs the catkin workspace ({setup}): run through ./run test")
    fake = tmp_path / "bin"
    fake.mkdir()
    os.symlink(shutil.which("false"), fake / "python3")    # imports nothing, ever
    env = dict(os.environ, PATH=os.pathsep.join([str(fake), os.environ.get("PATH", "")]))

    def run(commands, source=True):
        script = (f"source {shlex.quote(setup)} && " if source else "") + commands
        return subprocess.run(["bash", "-c", script], env=env, cwd=ROOT, text=True,
                              capture_output=True, stdin=subprocess.DEVNULL,
                              timeout=DEADLINE)
    run.fake = str(fake / "python3")
    return run


def test_the_fake_python3_comes_first_before_sourcing(shell):
    """(So the tests below fail without the env hook.)"""
    result = shell('command -v python3 && python3 -c "import rospy"', source=False)
    assert result.stdout.strip() == shell.fake
    assert result.returncode != 0


def test_python3_imports_rospy_after_sourcing(shell):
    result = shell('python3 -c "import rospy, sys; print(sys.prefix)"')
    assert result.returncode == 0, result.stderr
    assert os.path.isfile(os.path.join(result.stdout.strip(), "pyvenv.cfg")), result.stdout


def test_env_python3_programs_import_rospy(shell):
    """What a ``#!/usr/bin/env python3`` node such as joint_state_publisher runs."""
    result = shell('/usr/bin/env python3 -c "import rospy, yaml, numpy"')
    assert result.returncode == 0, result.stderr


def test_sourcing_twice_keeps_one_venv_entry_in_front(shell):
    result = shell('source "$(dirname "$(command -v dq-fk)")/../setup.bash" && '
                   'echo "$PATH"')
    assert result.returncode == 0, result.stderr
    entries = result.stdout.strip().split(os.pathsep)
    assert os.path.isfile(os.path.join(entries[0], "..", "pyvenv.cfg")), entries[:3]
    assert entries.count(entries[0]) == 1, entries


@pytest.mark.parametrize("command", ["dq-fk --help", "rosrun lirl15 dq-fk --help",
                                     "python3 -m dq_fk --help"])
def test_the_readmes_commands_run(shell, command):
    result = shell(command)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("usage: dq-fk"), result.stdout
