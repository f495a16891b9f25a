"""`dq-fk render` as a user runs it: the files it writes, and every way it fails.

Each run is a child process in a session of its own. While it runs, the
test notes every process below it (from /proc); when it has exited, none of
them may be left. Failures must give one clear line on stderr and a
non-zero exit: a bad trajectory file or output folder (2, before anything
starts), Xvfb or RViz not installed, Xvfb failing, RViz crashing (1), Ctrl-C
and SIGTERM (128 + the signal).
"""

import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
DEADLINE = 180.0           # s for a whole render run
SIZE = "320x240"

SHORT_TRAJECTORY = """\
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: quintic
waypoints:
  - {time_from_start: 0.0, positions: [-30, 20, 10, 0, 40, 0]}
  - {time_from_start: 2.0, positions: [30, 20, 10, 0, 40, 0]}
"""


def workspace_or_skip():
    if shutil.which("rospack") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True, timeout=60).returncode:
        pytest.skip("needs the catkin workspace: run through ./run test")


def _table():
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stream:
                    stat = stream.read()
            except OSError:
                continue
            fields = stat[stat.rfind(")") + 2:].split()
            table[int(entry)] = (int(fields[1]), fields[19], fields[0],
                                 stat[stat.find("(") + 1:stat.rfind(")")])
    return table


def below(pid):
    """{pid: (start time, name)} of the living processes below ``pid``."""
    table = _table()
    found, stack = {}, [pid]
    while stack:
        parent = stack.pop()
        for child, (ppid, start, state, name) in table.items():
            if ppid == parent and child not in found and state != "Z":
                found[child] = (start, name)
                stack.append(child)
    return found


def alive(processes):
    table = _table()
    return {pid: name for pid, (start, name) in processes.items()
            if pid in table and table[pid][1] == start and table[pid][2] != "Z"}


class Run:
    """``dq-fk render ...`` in the background, its stderr read line by line."""

    def __init__(self, *args, env=None, tmp=None):
        env = dict(os.environ if env is None else env)
        if tmp is not None:          # the logs a failed render keeps go there
            env["TMPDIR"] = str(tmp)
        env["PYTHONPATH"] = os.pathsep.join(
            [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
        self.process = subprocess.Popen(
            [sys.executable, "-m", "dq_fk", "render", *args], env=env,
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True, start_new_session=True)
        self.lines, self.seen = [], {}
        self.stdout = ""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.process.stderr:
            self.lines.append(line.rstrip("\n"))

    def watch(self):
        self.seen.update(below(self.process.pid))

    def wait_for_line(self, text, deadline=DEADLINE):
        end = time.monotonic() + deadline
        while time.monotonic() < end:
            self.watch()
            if any(text in line for line in self.lines):
                return
            if self.process.poll() is not None:
                break
            time.sleep(0.1)
        self.kill()
        pytest.fail(f"no line with {text!r} from dq-fk render: {self.lines}")

    def find(self, name, deadline=30.0):
        end = time.monotonic() + deadline
        while time.monotonic() < end:
            self.watch()
            for pid, (_, comm) in below(self.process.pid).items():
                if comm == name:
                    return pid
            time.sleep(0.1)
        self.kill()
        pytest.fail(f"no {name} process below dq-fk render")

    def finish(self, deadline=DEADLINE):
        end = time.monotonic() + deadline
        while self.process.poll() is None:
            self.watch()
            if time.monotonic() > end:
                self.kill()
                pytest.fail(f"dq-fk render still running after {deadline:g} s: {self.lines}")
            time.sleep(0.1)
        self.stdout = self.process.stdout.read()
        self._reader.join(timeout=10)
        left = {}
        for _ in range(20):          # a killed process may take a moment to go
            left = alive(self.seen)
            if not left:
                break
            time.sleep(0.1)
        assert not left, f"processes left behind: {left}"
        return self.process.returncode

    def kill(self):
        for pid in list(alive(self.seen)) + [self.process.pid]:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass

    @property
    def errors(self):
        return [line for line in self.lines if "error" in line]


def run_to_end(*args, env=None, tmp=None):
    run = Run(*args, env=env, tmp=tmp)
    return run, run.finish()


@pytest.fixture
def short_trajectory(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text(SHORT_TRAJECTORY)
    return str(path)


def path_without(folder, *names):
    """A folder of links to every program on PATH except ``names``."""
    os.makedirs(folder, exist_ok=True)
    for directory in os.environ.get("PATH", "").split(os.pathsep):
        if not os.path.isdir(directory):
            continue
        for entry in os.listdir(directory):
            target = os.path.join(directory, entry)
            link = os.path.join(folder, entry)
            if entry in names or os.path.lexists(link) or os.path.isdir(target) \
                    or not os.access(target, os.X_OK):
                continue
            os.symlink(target, link)
    return str(folder)


# ------------------------------------------------------------ it works

def test_render_writes_the_two_pictures_and_the_gif(tmp_path, short_trajectory):
    """(Over a picture already there, since --force is given.)"""
    workspace_or_skip()
    from PIL import Image, ImageSequence
    output = tmp_path / "out"
    output.mkdir()
    (output / "sweep_initial.png").write_text("an older picture")
    run, status = run_to_end("--trajectory", short_trajectory, "--output", str(output),
                             "--size", SIZE, "--fps", "5", "--force", tmp=tmp_path)
    assert status == 0, run.lines
    names = sorted(os.listdir(output))
    assert names == ["sweep_initial.png", "sweep_motion.gif", "sweep_trail.png"], names
    assert any("recording" in line for line in run.lines), "no progress shown"
    initial = np.asarray(Image.open(output / "sweep_initial.png").convert("RGB"))
    trail = np.asarray(Image.open(output / "sweep_trail.png").convert("RGB"))
    assert initial.shape == trail.shape == (240, 320, 3)
    gif = Image.open(output / "sweep_motion.gif")
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(gif)]
    assert gif.size == (320, 240) and len(frames) >= 5
    assert gif.info.get("loop") == 0

    def teal(pixels):   # RViz's link trail: (0, 0.5, 0.5), the flange's hue
        p = pixels.astype(int)
        return int(((p[..., 0] < 40) & (p[..., 1] > 60) & (abs(p[..., 1] - p[..., 2]) < 25)).sum())
    assert teal(trail) > teal(initial) + 30, "no trail drawn after the motion"
    assert np.any(frames[0] != frames[-1]), "the arm did not move in the GIF"


# ------------------------------------------------------------ bad input, before anything starts

def test_a_trajectory_that_does_not_load_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SHORT_TRAJECTORY.replace("joint_6]", "joint_9]"))
    started = time.monotonic()
    run, status = run_to_end("--trajectory", str(bad), "--output", str(tmp_path / "out"))
    assert status == 2
    assert len(run.lines) == 1 and "joint_9" in run.lines[0] and str(bad) in run.lines[0], run.lines
    assert not run.seen, f"started processes for a bad file: {run.seen}"
    assert time.monotonic() - started < 30


def test_a_missing_trajectory_file_is_one_line_and_exit_2(tmp_path):
    run, status = run_to_end("--trajectory", str(tmp_path / "none.yaml"),
                             "--output", str(tmp_path / "out"))
    assert status == 2 and len(run.lines) == 1 and "cannot read" in run.lines[0], run.lines


def test_an_output_folder_that_cannot_be_written_is_one_line_and_exit_2(tmp_path,
                                                                       short_trajectory):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    run, status = run_to_end("--trajectory", short_trajectory,
                             "--output", str(blocker / "out"))
    assert status == 2, run.lines
    assert len(run.lines) == 1 and "cannot write to the output folder" in run.lines[0], run.lines
    assert not run.seen


def test_pictures_already_there_are_kept_without_force(tmp_path, short_trajectory):
    output = tmp_path / "out"
    output.mkdir()
    (output / "sweep_trail.png").write_text("a committed picture")
    run, status = run_to_end("--trajectory", short_trajectory, "--output", str(output))
    assert status == 2, run.lines
    assert len(run.lines) == 1 and "sweep_trail.png: already there" in run.lines[0] \
        and "--force" in run.lines[0], run.lines
    assert (output / "sweep_trail.png").read_text() == "a committed picture"
    assert sorted(os.listdir(output)) == ["sweep_trail.png"]
    assert not run.seen, f"started processes although nothing may be written: {run.seen}"


@pytest.mark.parametrize("args, expected", [
    (["--size", "10x10"], "--size: 10x10 is outside"),
    (["--size", "big"], "expected WIDTHxHEIGHT"),
    (["--fps", "0"], "--fps: expected above 0"),
    (["--video", "mp4", "--size", "321x240"], "even width and height"),
    (["--distance", "-1"], "--distance: must be above 0"),
    (["--pitch", "2"], "--pitch: expected within"),
])
def test_bad_options_are_one_line_and_exit_2(tmp_path, short_trajectory, args, expected):
    run, status = run_to_end("--trajectory", short_trajectory,
                             "--output", str(tmp_path / "out"), *args)
    assert status == 2 and len(run.lines) == 1 and expected in run.lines[0], run.lines


# ------------------------------------------------------------ what is missing

@pytest.mark.parametrize("program, package", [("Xvfb", "xvfb"), ("rviz", "rviz")])
def test_without_a_program_it_says_what_to_install(tmp_path, short_trajectory, program,
                                                   package):
    workspace_or_skip()
    env = dict(os.environ, PATH=path_without(tmp_path / "bin", program))
    run, status = run_to_end("--trajectory", short_trajectory,
                             "--output", str(tmp_path / "out"), env=env, tmp=tmp_path)
    assert status == 1, run.lines
    assert len(run.lines) == 1, run.lines
    assert f"not installed: {program} (Debian package {package})" in run.lines[0]
    assert f"apt-get install {package}" in run.lines[0]


def test_an_xvfb_that_fails_is_one_line_and_exit_1(tmp_path, short_trajectory):
    workspace_or_skip()
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "Xvfb").write_text("#!/bin/sh\necho 'Fatal server error: no screens found' >&2\n"
                               "exit 1\n")
    (fake / "Xvfb").chmod(0o755)
    env = dict(os.environ, PATH=f"{fake}{os.pathsep}{os.environ['PATH']}")
    run, status = run_to_end("--trajectory", short_trajectory,
                             "--output", str(tmp_path / "out"), env=env, tmp=tmp_path)
    assert status == 1, run.lines
    assert run.errors and "Xvfb did not start" in run.errors[0] \
        and "no screens found" in run.errors[0], run.lines
    assert len(run.errors) == 1


# ------------------------------------------------------------ failing and stopping mid-way

def test_rviz_crashing_is_one_line_exit_1_and_nothing_left(tmp_path, short_trajectory):
    workspace_or_skip()
    run = Run("--trajectory", short_trajectory, "--output", str(tmp_path / "out"),
              "--size", SIZE, tmp=tmp_path)
    run.wait_for_line("_initial.png")
    os.kill(run.find("rviz"), signal.SIGSEGV)
    status = run.finish()
    assert status == 1, run.lines
    assert len(run.errors) == 1 and "RViz died (killed by SIGSEGV)" in run.errors[0], run.lines


@pytest.mark.parametrize("signum, when", [(signal.SIGINT, "recording"),
                                          (signal.SIGTERM, "starting RViz")])
def test_a_signal_stops_it_cleanly(tmp_path, short_trajectory, signum, when):
    workspace_or_skip()
    run = Run("--trajectory", short_trajectory, "--output", str(tmp_path / "out"),
              "--size", SIZE, tmp=tmp_path)
    run.wait_for_line(when)
    run.find("Xvfb")
    os.killpg(run.process.pid, signum)      # as a terminal's Ctrl-C does
    status = run.finish(deadline=60)
    assert status == 128 + signum, run.lines
    name = signal.Signals(signum).name
    assert run.errors == [f"dq-fk render: error: stopped by {name}"], run.lines
