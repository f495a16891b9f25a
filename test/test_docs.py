"""The README and docs/*.md print what their commands and examples print.

What is run or checked, on every page:

* Each line of a fenced ``sh`` block that runs ``dq-fk`` (or
  ``rosrun lirl15 dq-fk``, ``python -m dq_fk``, ``python3 -m dq_fk``), in a
  fresh copy of the repository's files in a temporary directory, in the
  environment of a shell that sourced the catkin workspace (as the docs tell
  the user to). It must exit 0, or N where the line's comment says
  ``# exit N``. When a ``text`` or ``json`` block follows the ``sh`` block
  directly (blank lines between at most), the ``sh`` block holds that one
  command and the block shows its output: stdout, then stderr.
* Each ``python`` block is a doctest session (``>>>``; a block without one
  fails): the blocks of a page run in order in one namespace, in this
  (the venv's) python, in a copy of the repository; the lines after an
  example are its output.
* Each launch line, in an ``sh`` block or an inline code span, that starts
  ``roslaunch lirl15 X.launch`` or ``./run demo`` (``roslaunch lirl15
  display.launch rviz:=false`` on a machine without a display): every
  ``name:=value`` names an argument that ``roslaunch --ros-args`` lists for
  the file, ``roslaunch --nodes`` reads the file with those values, and a
  value that names a file of the package (.yaml, .csv, .urdf, .rviz) exists.
* Each table whose first header cell is ```X.launch` argument`` lists the
  file's arguments, all of them, each with the file's default
  (``$(find lirl15)/`` left out).
* Any other line of an ``sh`` block must start with one of ``NOT_RUN``
  (what cannot run here, and why), so a new kind of command fails here
  until it is run or listed.
* CHANGELOG.rst is in catkin's format, newest first, and its newest entry is
  package.xml's version.

How output is compared (commands and examples alike), one rule:

* Both texts are cut into tokens: numbers, ``...``, and each other
  character that is not white space. White space (columns, numpy's padding,
  line breaks) is not compared; every other character is, in order.
* Two numbers agree when they differ by at most 1e-9 of the larger, or
  when both are below 1e-12 in magnitude: rounding noise, which differs
  between CPUs and SIMD paths, passes, and so does a full-precision
  ``0.9100000000000005`` shown as ``0.91``; any difference a reader could
  see fails. Integers are numbers too (so ``6`` never matches ``7``).
* ``...`` in the shown output stands for any run of tokens (none or more),
  for what varies from run to run: times, paths, a long listing cut short.
"""

import doctest
import functools
import os
import re
import shlex
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from workspace import ROOT, sourced_environment

PAGES = ["README.md"] + sorted(
    os.path.join("docs", name) for name in os.listdir(os.path.join(ROOT, "docs"))
    if name.endswith(".md"))
SHELL = ("sh", "bash")
OUTPUT = ("text", "json")
DEADLINE = 300.0            # s for one command (dq-fk render takes about 20)

# Lines of sh blocks that this test does not run, and why.
NOT_RUN = {
    "./run test": "the whole suite, which runs this test (.ci/run runs it)",
    "./run setup": "the set-up that made the workspace this test runs in",
    "./run rostest": "one rostest; the rostests run in ./run test",
    "./run --help": "prints ./run's usage (test/test_run_script.py reads it)",
    "source .ws/catkin/devel/setup.bash": "every command here runs in that environment",
    ".ws/venv/bin/python bench/": "benchmarks: minutes each, figures of one machine "
                                  "(docs/speed.md says which)",
    "bench/setup_peers.sh": "downloads the peers from PyPI",
    "tools/blender/make_meshes.sh": "needs Blender (test/test_meshes.py checks the meshes)",
    "rosparam set robot_description": "needs a master (test/test_urdf_through_rosparam.py)",
    "rostest --text lirl15": "rostests run in ./run test",
    ".ws/venv/bin/python3 -m pytest": "pytest runs this test",
    "rosrun lirl15 trajectory_player": "sends to a running controller "
                                      "(test/ros/program_through_controller.test runs it so)",
    "rosrun lirl15 trajectory_controller_sim": "a node of a running graph "
                                              "(test/ros/program_through_controller.test)",
    "rosbag record": "records a running graph (test/ros/program_through_controller.test "
                     "records one)",
    "rosbag play": "plays into a running graph (test/test_printed_pose_sim_time.py plays "
                   "a stand-in for a bag under use_sim_time)",
}
DQ_FK = (("dq-fk",), ("rosrun", "lirl15", "dq-fk"), ("python", "-m", "dq_fk"),
         ("python3", "-m", "dq_fk"))
LAUNCH_SPAN = re.compile(r"`((?:roslaunch lirl15 |\./run demo)[^`]*)`")
EXIT = re.compile(r"\s#\s*exit (\d+)\b")
FILE_VALUE = re.compile(r"\.(yaml|csv|urdf|rviz)$")
FIND = "$(find lirl15)/"

# -- the pages -----------------------------------------------------------------


def fenced_blocks(page):
    """``(blocks, lines)`` of a page: its lines, and for each fenced block
    ``(language, number of its first line, its lines, follows)``, where
    ``follows`` says it comes right after the block before it, with only
    blank lines between."""
    with open(os.path.join(ROOT, page), encoding="utf-8") as stream:
        lines = stream.read().split("\n")
    spans, i = [], 0          # (language, first body index, end index)
    while i < len(lines):
        if lines[i].startswith("```"):
            language, start = lines[i][3:].strip(), i + 1
            i = start
            while not lines[i].startswith("```"):
                i += 1
            spans.append((language, start, i))
        i += 1
    blocks = []
    for k, (language, start, end) in enumerate(spans):
        follows = k > 0 and not any(text.strip()
                                    for text in lines[spans[k - 1][2] + 1:start - 1])
        blocks.append((language, start + 1, lines[start:end], follows))
    return blocks, lines


def _command_kind(argv):
    if any(tuple(argv[:len(prefix)]) == prefix for prefix in DQ_FK):
        return "dq-fk"
    if argv[:2] == ["roslaunch", "lirl15"] or argv[:2] == ["./run", "demo"]:
        return "launch"
    return None


def _collect():
    commands, launches, sessions, strays, problems = [], [], [], [], []
    for page in PAGES:
        blocks, lines = fenced_blocks(page)
        python = []
        for k, (language, line, body, _) in enumerate(blocks):
            shown = None
            if k + 1 < len(blocks) and blocks[k + 1][0] in OUTPUT and blocks[k + 1][3]:
                shown = "\n".join(blocks[k + 1][2])
            if language in SHELL:
                runs = []
                for offset, text in enumerate(body):
                    argv = shlex.split(text, comments=True)
                    where = f"{page}:{line + offset}"
                    kind = _command_kind(argv)
                    if kind == "dq-fk":
                        match = EXIT.search(text)
                        runs.append((where, text.split(" #")[0].strip(), argv,
                                     int(match.group(1)) if match else 0))
                    elif kind == "launch":
                        launches.append((where, argv))
                    elif argv and not any(text.startswith(p) for p in NOT_RUN):
                        strays.append((where, text))
                if shown is not None and len(runs) != 1:
                    problems.append(f"{page}:{line}: an output block follows a block "
                                    f"of {len(runs)} dq-fk commands (one is needed)")
                for where, text, argv, status in runs:
                    commands.append((where, text, argv, status,
                                     shown if len(runs) == 1 else None))
            elif language == "python":
                if ">>>" not in "\n".join(body):
                    problems.append(f"{page}:{line}: a python block that is not a "
                                    f"doctest session (>>>)")
                python.append((line, "\n".join(body)))
        if python:
            sessions.append((page, python))
        for number, text in enumerate(lines, 1):
            for span in LAUNCH_SPAN.findall(text):
                launches.append((f"{page}:{number}", shlex.split(span)))
    return commands, launches, sessions, strays, problems


COMMANDS, LAUNCHES, SESSIONS, STRAYS, PROBLEMS = _collect()

# -- comparing output ----------------------------------------------------------

_TOKEN = re.compile(r"\.\.\.|[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|\S")
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
RELATIVE = 1e-9
NOISE = 1e-12


def tokens(text):
    return [float(t) if _NUMBER.fullmatch(t) else t for t in _TOKEN.findall(text)]


def _agree(shown, printed):
    if isinstance(shown, float) != isinstance(printed, float):
        return False
    if not isinstance(shown, float):
        return shown == printed
    if abs(shown) < NOISE and abs(printed) < NOISE:
        return True
    return abs(shown - printed) <= RELATIVE * max(abs(shown), abs(printed))


def _run_agrees(want, got, start):
    return start + len(want) <= len(got) and all(
        _agree(w, g) for w, g in zip(want, got[start:start + len(want)]))


def matches(shown, printed):
    """Whether ``printed`` is what ``shown`` shows, by the module's rule."""
    want, got = tokens(shown), tokens(printed)
    runs = [[]]                      # the runs of tokens between the "..."s
    for token in want:
        if token == "...":
            runs.append([])
        else:
            runs[-1].append(token)
    if len(runs) == 1:
        return len(want) == len(got) and _run_agrees(want, got, 0)
    first, *middle, last = runs
    if not _run_agrees(first, got, 0):
        return False
    at = len(first)
    for run in middle:               # each at its first place: as good as any later
        at = next((k for k in range(at, len(got) - len(run) + 1)
                   if _run_agrees(run, got, k)), None)
        if at is None:
            return False
        at += len(run)
    return len(got) - len(last) >= at and _run_agrees(last, got, len(got) - len(last))


class Checker(doctest.OutputChecker):
    def check_output(self, want, got, optionflags):
        return matches(want, got)


# -- the tests -----------------------------------------------------------------


@pytest.fixture
def environment():
    env = sourced_environment()
    if env is None:
        pytest.skip("needs the catkin workspace: run through ./run test (or ./run setup)")
    env.update(ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    return env


def copy_of_the_repository(tmp_path):
    copy = tmp_path / "lirl15"
    shutil.copytree(ROOT, copy, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".ws", "__pycache__", ".pytest_cache", ".hypothesis"))
    return copy


def test_the_pages_follow_the_rules():
    assert not PROBLEMS, "\n".join(PROBLEMS)
    assert not STRAYS, "lines of sh blocks that are neither run nor in NOT_RUN:\n" + \
        "\n".join(f"{where}: {text}" for where, text in STRAYS)
    assert COMMANDS and LAUNCHES and SESSIONS


@pytest.mark.parametrize("where, text, argv, status, shown", COMMANDS,
                         ids=[f"{c[0]} {c[1]}" for c in COMMANDS])
def test_command(where, text, argv, status, shown, environment, tmp_path):
    copy = copy_of_the_repository(tmp_path)
    environment.update(ROS_LOG_DIR=str(tmp_path / "ros_log"), ROS_HOME=str(tmp_path / "ros"))
    result = subprocess.run(argv, cwd=copy, env=environment, capture_output=True,
                            text=True, stdin=subprocess.DEVNULL, timeout=DEADLINE)
    printed = result.stdout + result.stderr
    assert result.returncode == status, (
        f"{where}: `{text}` exited {result.returncode}, the docs say {status}:\n{printed}")
    if shown is not None:
        assert matches(shown, printed), (
            f"{where}: `{text}` printed\n{printed}\nwhere the docs show\n{shown}")


@pytest.mark.parametrize("page, blocks", SESSIONS, ids=[s[0] for s in SESSIONS])
def test_library_examples(page, blocks, tmp_path, monkeypatch):
    monkeypatch.chdir(copy_of_the_repository(tmp_path))
    parser, report = doctest.DocTestParser(), []
    runner = doctest.DocTestRunner(checker=Checker(), optionflags=0)
    namespace = {"__name__": f"docs:{page}"}
    printing = np.get_printoptions()
    try:
        for line, text in blocks:
            test = parser.get_doctest(text, namespace, page, page, line)
            runner.run(test, out=report.append, clear_globs=False)
            namespace = test.globs     # (a DocTest runs in a copy)
    finally:
        np.set_printoptions(**printing)
    failed, tried = runner.summarize(verbose=False)
    assert tried, page
    assert not failed, "".join(report)


@functools.lru_cache(maxsize=None)
def launch_arguments(name):
    """The argument names ``roslaunch --ros-args`` lists for ``name``."""
    env = dict(sourced_environment())
    result = subprocess.run(["roslaunch", "--ros-args", "lirl15", name], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    return {m.group(1) for m in re.finditer(r"^  (\S+?)(?: \(default |:)", result.stdout,
                                            re.MULTILINE)}


def _launch(argv):
    """``(file, [name:=value ...])`` of a launch line."""
    if argv[:2] == ["./run", "demo"]:
        return "display.launch", ["rviz:=false"] + argv[2:]
    words = [word for word in argv[2:] if not word.startswith("-")]
    return words[0], words[1:]


@pytest.mark.parametrize("where, argv", LAUNCHES, ids=[f"{w} {' '.join(a)}" for w, a in LAUNCHES])
def test_launch_line(where, argv, environment):
    name, assignments = _launch(argv)
    assert os.path.isfile(os.path.join(ROOT, "launch", name)), f"{where}: no launch/{name}"
    known = launch_arguments(name)
    for assignment in assignments:
        key, sep, value = assignment.partition(":=")
        assert sep, f"{where}: {assignment!r} is not name:=value"
        assert key in known, f"{where}: {name} has no argument {key!r} ({sorted(known)})"
        if FILE_VALUE.search(value) and not value.startswith(("/", "package://", "$(")):
            assert os.path.isfile(os.path.join(ROOT, value)), f"{where}: no file {value}"
    result = subprocess.run(["roslaunch", "--nodes", "lirl15", name, *assignments],
                            env=environment, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, f"{where}: roslaunch cannot read it:\n{result.stderr}"


def _argument_tables():
    tables = []
    for page in PAGES:
        _, lines = fenced_blocks(page)
        for number, text in enumerate(lines):
            head = re.match(r"\|\s*`([\w.]+\.launch)` argument\s*\|", text)
            if not head:
                continue
            rows = {}
            for row in lines[number + 2:]:
                if not row.startswith("|"):
                    break
                cells = [cell.strip() for cell in row.strip("|").split("|")]
                rows[cells[0].strip("`")] = cells[1].strip("`")
            tables.append((f"{page}:{number + 1}", head.group(1), rows))
    return tables


TABLES = _argument_tables()


@pytest.mark.parametrize("where, name, rows", TABLES, ids=[t[0] for t in TABLES])
def test_launch_argument_table(where, name, rows):
    root = ElementTree.parse(os.path.join(ROOT, "launch", name)).getroot()
    defaults = {arg.get("name"): (arg.get("default") or "").replace(FIND, "")
                for arg in root.findall("arg")}
    assert rows == defaults, f"{where}: the table of {name} against the file"


def test_the_changelog_is_catkins_and_its_newest_entry_is_the_package_version():
    """CHANGELOG.rst as catkin_generate_changelog writes it and
    catkin_prepare_release reads it (catkin_pkg parses every entry, each
    with a date), newest first, the newest being package.xml's version."""
    from catkin_pkg.changelog import get_changelog_from_path
    from catkin_pkg.package import parse_package

    path = os.path.join(ROOT, "CHANGELOG.rst")
    with open(path, encoding="utf-8") as stream:
        headings = re.findall(r"^(\d+\.\d+\.\d+) \((\d{4}-\d\d-\d\d)\)\n-+\n",
                              stream.read(), re.MULTILINE)
    versions = [version for version, _ in headings]
    numbers = [tuple(map(int, version.split("."))) for version in versions]
    assert numbers and numbers == sorted(set(numbers), reverse=True), versions
    assert versions[0] == parse_package(ROOT).version
    changelog = get_changelog_from_path(path, "lirl15")
    parsed = {version: date for version, date, _ in changelog.foreach_version()}
    assert set(parsed) == set(versions)
    assert [parsed[v].strftime("%Y-%m-%d") for v in versions] == [d for _, d in headings]
