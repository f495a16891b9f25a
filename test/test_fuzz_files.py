"""Fuzzing the file readers: mutated DH tables, URDFs and trajectories.

Each test mutates the shipped files (config/*_dh.yaml, urdf/lirl15.urdf,
test/urdf/branchy.urdf, config/trajectories/*) and loads the result. A load
either raises one ``InputError`` whose message is one line starting with the
file's path, or returns an object that is right: a DH chain or URDF tree
whose forward kinematics are finite unit dual quaternions equal to a 4x4
matrix oracle, a trajectory whose values are the file's in radians and
metres within the joint limits. Anything else fails: another exception, or a
load running past ``LOAD_SECONDS`` (a SIGALRM watchdog). The mutations:

* bytes: truncation, flips, insertions, deletions, repeated slices, junk;
* tokens: a number, word or punctuation mark replaced by a nasty one
  (strings for numbers, ``1e400``, a 400-digit integer, ``pi/0``, ``.nan``,
  lists, mappings, line breaks, unicode);
* structure: the parsed document edited and written back (keys and elements
  removed, added, duplicated; values of the wrong type; lengths scaled as by
  a wrong unit, unit names like ``gradians``; joint types, mimic joints and
  cycles in a URDF; header units and decreasing times in a CSV);
* deep nesting (100,000 levels), alias and entity bombs, very large and
  endless files (a sparse 100 GB file, /dev/zero, 64 MiB: over the readers'
  size caps), empty files, directories, symlink loops, binary junk, UTF-16.

Tolerances: unit dual quaternions 1e-9 (real part norm; real/dual
orthogonality relative to the dual part); the oracle 1e-9 times the robot's
reach (1 + the sum of its offsets, m).

The dq-fk command runs on a smaller sample through ``python -m dq_fk``:
exit 0, 1 (``check`` found a disagreement) or 2 with one line on stderr,
never a traceback; ``dq-fk urdf --output F`` leaves F as it was or a
complete URDF that reproduces the table, and no temporary file behind.

Seeded (the conftest's derandomized profile): every run tries the same files.
"""

import contextlib
import copy
import csv
import glob
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from lxml import etree as lxml_etree

from dq_fk import InputError, load_dh_table
from dq_fk.description.files import MAX_LENGTH
from dq_fk.description.model_check import compare
from dq_fk import JointTrajectory
from dq_fk.description.trajectory_files import LIMIT_SLACK
from dq_fk import KinematicTree
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DH_FILES = [os.path.join(ROOT, "config", name)
            for name in ("lirl15_dh.yaml", "ur5_dh.yaml")]
URDF_FILES = [os.path.join(ROOT, "urdf", "lirl15.urdf"),
              os.path.join(HERE, "urdf", "branchy.urdf")]


def _is_program(path):
    """A program of task-space moves (fuzzed in test/test_fuzz_programs.py)."""
    with open(path, encoding="utf-8") as stream:
        return "segments" in yaml.safe_load(stream)


TRAJECTORY_YAML = sorted(
    path for path in glob.glob(os.path.join(ROOT, "config", "trajectories", "*.yaml"))
    if not _is_program(path))
TRAJECTORY_CSV = sorted(glob.glob(os.path.join(ROOT, "config", "trajectories", "*.csv")))
LIRL15_DH = DH_FILES[0]
LIRL15 = load_dh_table(LIRL15_DH)

LOAD_SECONDS = 20.0     # no single load may take longer (it would be a hang)
CLI_SECONDS = 60.0
UNIT = 1e-9             # unit norm of the real part, real/dual orthogonality
DEEP = 100_000


def fuzz(examples):
    """Settings of one fuzz test: ``examples`` files, however slow each is."""
    return settings(max_examples=examples, suppress_health_check=[
        HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])


def _read(path):
    with open(path, "rb") as stream:
        return stream.read()


ORIGINALS = {path: _read(path) for path in
             DH_FILES + URDF_FILES + TRAJECTORY_YAML + TRAJECTORY_CSV}


# -- the watchdog and the outcome of one load ---------------------------------

class Hang(BaseException):
    """Not an Exception, so that no ``except Exception`` in a reader eats it."""


@contextlib.contextmanager
def watchdog(seconds, what):
    def on_alarm(_signal, _frame):
        raise Hang(f"{what} took more than {seconds} s")
    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def load_dh(path):
    return load_dh_table(path)


def load_urdf(path):
    return KinematicTree.from_file(path)


def load_trajectory(path):
    return JointTrajectory.from_file(path, LIRL15.joints)


def outcome(load, path):
    """What ``load(path)`` gave: the object, or None after a good InputError.

    Any other exception, or a load past the watchdog, fails the test.
    """
    with watchdog(LOAD_SECONDS, f"loading {path}"):
        try:
            return load(path)
        except InputError as error:
            message = str(error)
            assert message.startswith(f"{path}: "), message
            assert message.splitlines() == [message], f"not one line: {message!r}"
            return None


# -- what a loaded object must satisfy -----------------------------------------

def assert_unit(dq, what):
    dq = np.asarray(dq, dtype=float)
    assert np.all(np.isfinite(dq)), f"{what}: not finite"
    real, dual = dq[..., :4], dq[..., 4:]
    norm_error = np.abs(np.linalg.norm(real, axis=-1) - 1.0)
    assert np.all(norm_error <= UNIT), f"{what}: real part norm off by {norm_error.max()}"
    dot = np.abs(np.sum(real * dual, axis=-1))
    scale = np.maximum(1.0, np.linalg.norm(dual, axis=-1))
    assert np.all(dot <= UNIT * scale), f"{what}: real and dual parts not orthogonal"


def sample_q(lower, upper, count, seed):
    """Configurations within the limits, clipped to +-10 (rad or m)."""
    low, high = np.clip(lower, -10.0, 10.0), np.clip(upper, -10.0, 10.0)
    q = np.random.default_rng(seed).uniform(low, high, (count, len(low)))
    return np.vstack([np.clip(0.0, low, high)[None], q])


def check_chain(chain, text):
    q = sample_q(chain.lower_limits, chain.upper_limits, 6, seed=1)
    frames, tool = chain.fk_all(q), chain.fk(q)
    assert frames.shape == (len(q), chain.dof, 8) and tool.shape == (len(q), 8)
    assert_unit(frames, "fk_all")
    assert_unit(tool, "fk")
    assert_unit(chain.fk(q[1]), "fk of one configuration")
    assert_unit(chain.links(q), "links")
    assert_unit(chain.base, "base")
    assert_unit(chain.tool, "tool")
    reach = 1.0 + sum(abs(j.d) + abs(j.a) for j in chain.joints) + \
        np.abs(matrix_of_dq(chain.base)[:3, 3]).sum() + np.abs(matrix_of_dq(chain.tool)[:3, 3]).sum()
    rows = [(j.type, j.theta_offset, j.d, j.a, j.alpha) for j in chain.joints]
    base = matrix_of_dq(chain.base)
    for k in (0, 1):
        expected = [base @ m for m in chain_matrices(rows, q[k], chain.convention)]
        for i, m in enumerate(expected):
            np.testing.assert_allclose(matrix_of_dq(frames[k, i]), m, atol=1e-9 * reach)
        np.testing.assert_allclose(matrix_of_dq(tool[k]), expected[-1] @ matrix_of_dq(chain.tool),
                                   atol=1e-9 * reach)
    for name, values in chain.named_configurations.items():
        assert values.shape == (chain.dof,) and np.all(np.isfinite(values)), name
    check_dh_values(chain, yaml.safe_load(text))


def check_dh_values(chain, content):
    """Numbers written as numbers in the file are the chain's, by the file's units."""
    metres = {"m": 1.0, "mm": 1e-3}[content["units"]["length"]]
    radians = {"rad": 1.0, "deg": math.pi / 180}[content["units"]["angle"]]
    assert [j.name for j in chain.joints] == [raw["name"] for raw in content["joints"]]
    for joint, raw in zip(chain.joints, content["joints"]):
        assert joint.type == raw["type"]
        for key, scale in (("d", metres), ("a", metres), ("theta_offset", radians),
                           ("alpha", radians)):
            if isinstance(raw[key], (int, float)):
                assert getattr(joint, key) == pytest.approx(raw[key] * scale, rel=1e-15, abs=0)


def check_tree(tree, text):
    q = sample_q(tree.lower_limits, tree.upper_limits, 5, seed=2)
    links = tree.fk(q)
    assert links.shape == (len(q), len(tree.link_names), 8)
    assert_unit(links, "tree fk")
    assert_unit(tree.fk(q[1]), "tree fk of one configuration")
    movable = tree.movable_positions(q)
    assert np.all(np.isfinite(movable))
    assert_unit(tree.joint_transforms(movable), "joint_transforms")
    for _, dq in tree.fixed_transforms():
        assert_unit(dq, "fixed transform")
    oracle = MatrixURDF(plain_xml(text))
    reach = 1.0 + sum(np.abs(matrix_of_dq(j.origin)[:3, 3]).sum() for j in tree.joints) + \
        len(tree.joints) * np.abs(q).max(initial=0.0) * max(
            [1.0] + [abs(j.mimic[1]) for j in tree.joints if j.mimic])
    for k in (0, 1):
        expected = oracle.link_poses(dict(zip(tree.joint_names, q[k])))
        for i, link in enumerate(tree.link_names):
            np.testing.assert_allclose(matrix_of_dq(links[k, i]), expected[link],
                                       atol=1e-9 * reach, err_msg=link)


def plain_xml(text):
    """What lxml (urdf_parser_py's parser) read, in XML that ElementTree reads too.

    libxml2 takes names that expat refuses (``<\u02a9>``): such tags and
    attributes, comments and processing instructions, which urdf_parser_py
    ignores, are renamed or left out.
    """
    root = lxml_etree.fromstring(text.encode())
    for node in list(root.iter()):
        if not isinstance(node.tag, str):
            node.getparent().remove(node)
            continue
        if not node.tag.isascii():
            node.tag = "unknown"
        for key in [k for k in node.attrib if not k.isascii()]:
            del node.attrib[key]
    return lxml_etree.tostring(root, encoding="unicode")


def check_trajectory(trajectory, text, path):
    times, positions = trajectory.times, trajectory.positions
    assert times.ndim == 1 and len(times) >= 1 and np.all(np.isfinite(times))
    assert times[0] >= 0 and np.all(np.diff(times) > 0)
    assert positions.shape == (len(times), len(trajectory.joint_names))
    assert np.all(np.isfinite(positions))
    joints = {j.name: j for j in LIRL15.joints}
    lower = np.array([joints[n].lower for n in trajectory.joint_names])
    upper = np.array([joints[n].upper for n in trajectory.joint_names])
    assert np.all(positions >= lower - LIMIT_SLACK) and np.all(positions <= upper + LIMIT_SLACK)
    t = np.linspace(-1.0, trajectory.duration + 1.0, 9)
    sampled, velocities = trajectory.sample(t)
    assert np.all(np.isfinite(sampled)) and np.all(np.isfinite(velocities))
    assert np.all(sampled >= lower - LIMIT_SLACK) and np.all(sampled <= upper + LIMIT_SLACK)
    names, expected_times, expected = (expected_yaml(text) if path.endswith(".yaml")
                                       else expected_csv(text))
    assert trajectory.joint_names == names
    np.testing.assert_array_equal(times, expected_times)
    np.testing.assert_allclose(positions, expected, rtol=1e-15, atol=0)


def expected_yaml(text):
    """Names, times and radians of a YAML trajectory, read again here.

    (Checked against the LIRL15, whose joints all turn: only the angle unit applies.)
    """
    content = yaml.safe_load(text)
    scale = {"deg": math.pi / 180, "rad": 1.0}[content["units"]["angle"]]
    waypoints = content["waypoints"]
    return (content["joint_names"], [float(w["time_from_start"]) for w in waypoints],
            [[float(v) * scale for v in w["positions"]] for w in waypoints])


def expected_csv(text):
    rows = [row for row in csv.reader(line for line in text.splitlines()
                                      if line.strip() and not line.lstrip().startswith("#"))]
    header = [re.match(r"\s*(\S+)\s*\[\s*(\S+)\s*\]", cell).groups() for cell in rows[0]]
    scale = [{"deg": math.pi / 180, "rad": 1.0}[unit] for _, unit in header[1:]]
    return ([name for name, _ in header[1:]], [float(row[0]) for row in rows[1:]],
            [[float(v) * s for v, s in zip(row[1:], scale)] for row in rows[1:]])


def check(kind, path, data):
    """Write ``data`` to ``path``, load it, and check whatever came back."""
    with open(path, "wb") as stream:
        stream.write(data)
    load = {"dh": load_dh, "urdf": load_urdf, "trajectory": load_trajectory}[kind]
    result = outcome(load, path)
    if result is None:
        return None
    text = data.decode("utf-8")
    if kind == "dh":
        check_chain(result, text)
    elif kind == "urdf":
        check_tree(result, text)
    else:
        check_trajectory(result, text, path)
    return result


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def target(folder, original):
    """A path in ``folder`` with the extension of ``original``."""
    return str(folder / f"mutated{os.path.splitext(original)[1]}")


# -- mutations -----------------------------------------------------------------

def byte_mutations(original):
    n = len(original)

    def flip(edits):
        data = bytearray(original)
        for where, value in edits:
            data[where] = value
        return bytes(data)
    return st.one_of(
        st.integers(0, n - 1).map(lambda k: original[:k]),
        st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, 255)),
                 min_size=1, max_size=8).map(flip),
        st.tuples(st.integers(0, n), st.binary(min_size=1, max_size=24)).map(
            lambda a: original[:a[0]] + a[1] + original[a[0]:]),
        st.tuples(st.integers(0, n - 1), st.integers(1, 200)).map(
            lambda a: original[:a[0]] + original[a[0] + a[1]:]),
        st.tuples(st.integers(0, n - 1), st.integers(1, 80), st.integers(2, 50)).map(
            lambda a: original[:a[0]] + original[a[0]:a[0] + a[1]] * a[2] + original[a[0]:]),
        st.binary(max_size=300))


YAML_NASTY = [
    "", "~", "null", "true", "no", ".nan", ".inf", "-.inf", "1e400", "-1e400",
    "1" + "0" * 400, "1e308", "-1.7e308", "1e-320", "-0.0", "0x1F", "0o17", "1_000",
    "'0.1'", '"pi/2"', "pi/0", "-pi/0.0", "2*pi/0", "0*pi", "9" * 400 + "*pi",
    "[]", "{}", "[1, 2, 3]", "{a: 1}", "[[[[1]]]]", "gradians", "inches", "deg",
    "mm", "rad", "m", "prismatic", "revolute", "continuous", "modified", "standard",
    "linear", "cubic", "joint_7", '"a\\nb"', '"\\0"', '"\\u2028x"', '"\\ud800"',
    "ö名", "&a x", "*a", "!!binary aGVsbG8=", "!!python/object:os.system",
    "!!set {a, b}", "!!timestamp 2001-12-14", "2001-12-14", "'''", "{", "[", "- ",
    ": ", "? x", "%YAML 1.1", "---", "...", "\t", "#", "|", ">", "@", "`"]
URDF_NASTY = [
    "", " ", "nan", "inf", "-inf", "1e400", "-1e400", "1e308 1e308 1e308",
    "1e300 0 0", "1e9 0 0", "1e10 0 0", "1 2", "1 2 3 4", "a b c", "0 0 0",
    "1e-320 0 0", "0x10 0 0", "1,2,3", " 1  2\t3 ", "3.5", "-1", "0", "1e300",
    "floating", "planar", "fixed", "continuous", "prismatic", "link_1",
    "base_link", "ö", "&amp;", "\n", "&#10;", "<", "\"", "]]>", "<!--"]
CSV_NASTY = [
    "", " ", "nan", "inf", "-inf", "1e400", "1" + "0" * 400, "abc", "0x10", "1_0",
    " 5 ", "1e308", "-0", '"', '"a,b"', "١٢", "1e-320", "9" * 200000,
    "joint_1 [rad]", "joint_1 [deg]", "joint_9 [deg]", "joint_1 [gradians]",
    "joint_1 [inches]", "time_from_start [s]", "time_from_start [ms]", "x [m]", "[deg]",
    "#", "\0"]
TOKEN = re.compile(rb"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|[A-Za-z_][A-Za-z_0-9/]*|[^\sA-Za-z0-9_]")


def token_mutations(original, pool):
    spans = [m.span() for m in TOKEN.finditer(original)]
    replacement = st.one_of(st.sampled_from(pool), st.text(max_size=12)).map(
        lambda s: s.encode("utf-8", "surrogatepass"))

    def apply(edits):
        data = original
        for (start, end), new in sorted(edits, reverse=True):
            data = data[:start] + new + data[end:]
        return data
    return st.lists(st.tuples(st.sampled_from(spans), replacement), min_size=1,
                    max_size=3, unique_by=lambda e: e[0]).map(apply)


SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-2 ** 70, 2 ** 70),
    st.sampled_from([10 ** 400, -10 ** 400, 2 ** 1024, 0, -1]),
    st.floats(), st.text(max_size=12),
    st.sampled_from(["pi", "pi/2", "-pi/0", "2*pi/0.0", "1e999*pi", "m", "mm", "rad",
                     "deg", "gradians", "inches", "standard", "modified", "revolute",
                     "prismatic", "continuous", "quintic", "linear", "cubic",
                     "joint_1", "joint_7", "a\nb", "\u2028", "名前"]))
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=7) | st.dictionaries(
    st.text(max_size=8), inner, max_size=4), max_leaves=10)
UNIT_WORDS = ["m", "mm", "rad", "deg", "gradians", "inches", "cm", "M", "Deg", "rad "]


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _paths(value, prefix + (index,))


def _get(node, path):
    for key in path:
        node = node[key]
    return node


@st.composite
def yaml_tree_mutations(draw, original):
    """The document edited where YAML sees its structure, written back."""
    document = copy.deepcopy(yaml.safe_load(original))
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(list(_paths(document))))
        value = _get(document, path)
        operation = draw(st.sampled_from(
            ["delete", "replace", "wrap", "scale", "scale", "unit", "unit", "number",
             "number", "add key", "duplicate", "empty", "text"]))
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if operation in ("scale", "number") and not number or \
                operation == "unit" and value not in UNIT_WORDS:
            continue    # (the document as it was: no mutation of that kind here)
        if operation == "delete" and path:
            del _get(document, path[:-1])[path[-1]]
            continue
        if operation == "add key" and isinstance(value, dict):
            value[draw(st.text(max_size=8))] = draw(VALUES)
            continue
        if operation == "duplicate" and isinstance(value, list) and value:
            value.insert(draw(st.integers(0, len(value))), copy.deepcopy(
                value[draw(st.integers(0, len(value) - 1))]))
            continue
        if operation == "scale":
            new = value * draw(st.sampled_from([1000, 1e-3, 180 / math.pi, math.pi / 180,
                                                -1, 1e300, 1e-300, 25.4]))
        elif operation == "number":
            new = draw(st.floats(-10, 10))
        elif operation == "unit":
            new = draw(st.sampled_from(UNIT_WORDS))
        elif operation == "wrap":
            new = [value]
        elif operation == "empty":
            new = draw(st.sampled_from([[], {}, "", None]))
        elif operation == "text":
            new = str(value)
        else:
            new = draw(VALUES)
        if path:
            _get(document, path[:-1])[path[-1]] = new
        else:
            document = new
    return yaml.safe_dump(document, allow_unicode=True, sort_keys=False).encode(
        "utf-8", "surrogatepass")


@st.composite
def urdf_tree_mutations(draw, original):
    """The URDF edited element by element, written back."""
    root = ElementTree.fromstring(original)
    for _ in range(draw(st.integers(1, 3))):
        elements = list(root.iter())
        parents = {child: parent for parent in elements for child in parent}
        element = draw(st.sampled_from(elements))
        joints = root.findall("joint")
        names = [j.get("name") for j in joints] + ["nowhere"]
        links = [link.get("name") for link in root.findall("link")] + ["nowhere"]
        operation = draw(st.sampled_from(
            ["remove", "remove attribute", "attribute", "attribute", "duplicate",
             "type", "mimic", "swap", "reparent", "rename link", "nest"]))
        if operation == "remove" and element in parents:
            parents[element].remove(element)
        elif operation == "remove attribute" and element.attrib:
            del element.attrib[draw(st.sampled_from(sorted(element.attrib)))]
        elif operation == "attribute":
            key = draw(st.sampled_from(sorted(element.attrib) + ["xyz", "rpy", "name",
                                                                 "lower", "upper"]))
            element.set(key, draw(st.one_of(st.sampled_from(URDF_NASTY), st.text(max_size=10))))
        elif operation == "duplicate" and element in parents:
            parents[element].append(copy.deepcopy(element))
        elif operation == "type" and joints:
            draw(st.sampled_from(joints)).set("type", draw(st.sampled_from(
                ["fixed", "revolute", "continuous", "prismatic", "floating", "planar",
                 "spherical", ""])))
        elif operation == "mimic" and joints:
            mimic = ElementTree.SubElement(draw(st.sampled_from(joints)), "mimic")
            mimic.set("joint", draw(st.sampled_from(names)))
            for key in ("multiplier", "offset"):
                if draw(st.booleans()):
                    mimic.set(key, draw(st.sampled_from(
                        ["0", "-1", "2.5", "nan", "inf", "1e300", "1e200", "x", ""])))
        elif operation == "swap" and joints:
            joint = draw(st.sampled_from(joints))
            parent, child = joint.find("parent"), joint.find("child")
            if parent is not None and child is not None:
                parent_link, child_link = parent.get("link"), child.get("link")
                parent.set("link", child_link or "")
                child.set("link", parent_link or "")
        elif operation == "reparent" and joints:
            parent = draw(st.sampled_from(joints)).find("parent")
            if parent is not None:
                parent.set("link", draw(st.sampled_from(links)))
        elif operation == "rename link":
            link = draw(st.sampled_from(root.findall("link") or [root]))
            link.set("name", draw(st.sampled_from(links + ["ö", ""])))
        elif operation == "nest" and element in parents:
            home = draw(st.sampled_from(elements))
            if home is not element and element not in home.iter():
                parents[element].remove(element)
                home.append(element)
    return ElementTree.tostring(root, encoding="unicode").encode("utf-8", "surrogatepass")


@st.composite
def csv_tree_mutations(draw, original):
    """The CSV edited cell by cell and line by line, written back."""
    lines = original.decode("utf-8").splitlines()
    for _ in range(draw(st.integers(1, 3))):
        index = draw(st.integers(0, len(lines) - 1))
        cells = next(csv.reader([lines[index]])) if lines[index] else [""]
        operation = draw(st.sampled_from(
            ["cell", "cell", "delete cell", "add cell", "delete line", "duplicate line",
             "swap lines", "unit"]))
        where = draw(st.integers(0, len(cells) - 1))
        if operation == "cell":
            cells[where] = draw(st.one_of(st.sampled_from(CSV_NASTY), st.text(max_size=8)))
        elif operation == "delete cell":
            del cells[where]
        elif operation == "add cell":
            cells.insert(where, draw(st.sampled_from(CSV_NASTY)))
        elif operation == "unit":
            cells[where] = re.sub(r"\[.*\]", "[" + draw(st.sampled_from(
                UNIT_WORDS + ["s", ""])) + "]", cells[where])
        if operation == "delete line" and len(lines) > 1:
            del lines[index]
        elif operation == "duplicate line":
            lines.insert(index, lines[index])
        elif operation == "swap lines":
            other = draw(st.integers(0, len(lines) - 1))
            lines[index], lines[other] = lines[other], lines[index]
        else:
            lines[index] = ",".join(cells)
    return ("\n".join(lines) + "\n").encode("utf-8", "surrogatepass")


# -- the readers under mutation --------------------------------------------------

def original_and(mutations, files):
    """(original path, mutated bytes) for any of ``files``."""
    return st.sampled_from(files).flatmap(
        lambda path: mutations(ORIGINALS[path]).map(lambda data: (path, data)))


@fuzz(150)
@given(original_and(byte_mutations, DH_FILES))
def test_dh_tables_with_mutated_bytes(folder, case):
    check("dh", target(folder, case[0]), case[1])


@fuzz(150)
@given(original_and(lambda o: token_mutations(o, YAML_NASTY), DH_FILES))
def test_dh_tables_with_mutated_tokens(folder, case):
    check("dh", target(folder, case[0]), case[1])


@fuzz(150)
@given(original_and(yaml_tree_mutations, DH_FILES))
def test_dh_tables_with_mutated_structure(folder, case):
    check("dh", target(folder, case[0]), case[1])


@fuzz(60)
@given(original_and(byte_mutations, URDF_FILES))
def test_urdfs_with_mutated_bytes(folder, case):
    check("urdf", target(folder, case[0]), case[1])


@fuzz(60)
@given(original_and(lambda o: token_mutations(o, URDF_NASTY), URDF_FILES))
def test_urdfs_with_mutated_tokens(folder, case):
    check("urdf", target(folder, case[0]), case[1])


@fuzz(150)
@given(original_and(urdf_tree_mutations, URDF_FILES))
def test_urdfs_with_mutated_structure(folder, case):
    check("urdf", target(folder, case[0]), case[1])


@fuzz(80)
@given(original_and(byte_mutations, TRAJECTORY_YAML + TRAJECTORY_CSV))
def test_trajectories_with_mutated_bytes(folder, case):
    check("trajectory", target(folder, case[0]), case[1])


@fuzz(80)
@given(st.one_of(original_and(lambda o: token_mutations(o, YAML_NASTY), TRAJECTORY_YAML),
                 original_and(lambda o: token_mutations(o, CSV_NASTY), TRAJECTORY_CSV)))
def test_trajectories_with_mutated_tokens(folder, case):
    check("trajectory", target(folder, case[0]), case[1])


@fuzz(150)
@given(st.one_of(original_and(yaml_tree_mutations, TRAJECTORY_YAML),
                 original_and(csv_tree_mutations, TRAJECTORY_CSV)))
def test_trajectories_with_mutated_structure(folder, case):
    check("trajectory", target(folder, case[0]), case[1])


def test_the_originals_load_and_pass_the_checks(folder):
    """The checks above accept the unmutated files (so they can tell)."""
    for path in DH_FILES:
        assert check("dh", target(folder, path), ORIGINALS[path]) is not None
    for path in URDF_FILES:
        assert check("urdf", target(folder, path), ORIGINALS[path]) is not None
    for path in TRAJECTORY_YAML + TRAJECTORY_CSV:
        assert check("trajectory", target(folder, path), ORIGINALS[path]) is not None


# -- deep, huge, endless, empty, odd files ---------------------------------------

def _dh_with(joints_value):
    return ("convention: standard\nunits: {length: m, angle: rad}\njoints: "
            + joints_value + "\n").encode()


def _bomb(levels=9):
    """A billion-laughs YAML: aliases that a naive repr would expand 9**9 times."""
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return lines, f"*l{levels - 1}"


def _bomb_dh(field):
    lines, alias = _bomb()
    body = {"convention": "standard", "units": "{length: m, angle: rad}",
            "joints": "[{name: j, type: revolute, theta_offset: 0, d: 0, a: 0, "
                      "alpha: 0, lower: -1, upper: 1}]"}
    body[field] = alias
    # the bomb's anchors sit under a key the reader refuses only after the field
    return ("description:\n" + "".join(f"  {line}\n" for line in lines)
            + "".join(f"{k}: {v}\n" for k, v in body.items())).encode()


DEEP_CASES = {
    "flow sequences": b"[" * DEEP + b"]" * DEEP,
    "flow mappings": b"{a: " * DEEP + b"1" + b"}" * DEEP,
    "block sequences": b"- " * DEEP + b"x\n",
    "joints nested": _dh_with("[" * DEEP + "]" * DEEP),
    "unclosed": b"[" * DEEP,
    "anchor bomb as convention": _bomb_dh("convention"),
    "anchor bomb as joints": _bomb_dh("joints"),
    "anchor bomb as units": _bomb_dh("units"),
    "recursive alias": b"convention: &a [*a]\nunits: {length: m, angle: rad}\njoints: []\n",
    "long line": b"robot: " + b"x" * 5_000_000 + b"\n",
}


@pytest.mark.parametrize("name", sorted(DEEP_CASES))
def test_deep_and_explosive_yaml_is_one_error(folder, name):
    data = DEEP_CASES[name]
    for path in (str(folder / "deep_dh.yaml"), str(folder / "deep_trajectory.yaml")):
        kind = "dh" if "dh" in path else "trajectory"
        assert check(kind, path, data) is None


XML_DEEP = {
    "nested elements": b'<robot name="r"><link name="a"/>' + b"<x>" * DEEP + b"</x>" * DEEP
                       + b"</robot>",
    "nested in a link": b'<robot name="r"><link name="a">' + b"<visual>" * DEEP
                        + b"</visual>" * DEEP + b"</link></robot>",
    "unclosed": b'<robot name="r">' + b"<link>" * DEEP,
    "entity bomb": b'<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
                   + b"".join(b'<!ENTITY %s "%s">' % (f"e{i}".encode(), (f"&e{i - 1};" if i
                              else "&a;").encode() * 10) for i in range(10))
                   + b']>\n<robot name="&e9;"><link name="a"/></robot>',
    "external entity": b'<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY z SYSTEM '
                       b'"file:///dev/zero">]>\n<robot name="&z;"><link name="a"/></robot>',
    "long chain": ('<robot name="r"><link name="l0"/>' + "".join(
        f'<link name="l{i}"/><joint name="j{i}" type="continuous"><parent link="l{i - 1}"/>'
        f'<child link="l{i}"/><origin xyz="0.01 0 0" rpy="0 0.1 0"/><axis xyz="0 0 1"/></joint>'
        for i in range(1, 301)) + "</robot>").encode(),
}


@pytest.mark.parametrize("name", sorted(XML_DEEP))
def test_deep_and_explosive_urdf_is_one_error_or_right(folder, name):
    result = check("urdf", str(folder / "deep.urdf"), XML_DEEP[name])
    assert (result is not None) == (name == "long chain")


def _sparse(path, size):
    with open(path, "wb") as stream:
        stream.truncate(size)
    return str(path)


@pytest.mark.parametrize("load, extension", [
    (load_dh, ".yaml"), (load_urdf, ".urdf"), (load_trajectory, ".yaml"),
    (load_trajectory, ".csv")])
def test_huge_endless_empty_and_odd_files_are_one_error(folder, load, extension):
    odd = folder / f"odd{extension}"
    odd.mkdir(exist_ok=True)
    junk = folder / f"junk{extension}"
    junk.write_bytes(bytes(range(256)) * 64)
    utf16 = folder / f"utf16{extension}"
    utf16.write_bytes("convention: standard\n".encode("utf-16"))
    empty = folder / f"empty{extension}"
    empty.write_bytes(b"")
    loop = folder / f"loop{extension}"
    if not os.path.islink(loop):
        os.symlink(loop, loop)
    cases = [_sparse(folder / f"sparse{extension}", 100 * 10 ** 9),   # 100 GB, no blocks
             _sparse(folder / f"over{extension}", 64 * 2 ** 20),
             str(odd), str(junk), str(utf16), str(empty), str(loop),
             str(folder / f"missing{extension}")]
    for path in cases:
        assert outcome(load, path) is None, path
    # an endless file: the error names the path the caller gave
    with watchdog(LOAD_SECONDS, "reading /dev/zero"):
        with pytest.raises(InputError, match="^/dev/zero: "):
            if load is load_trajectory:
                JointTrajectory.from_file("/dev/zero", LIRL15.joints)
            else:
                load("/dev/zero")


def test_large_files_within_the_caps_load(folder):
    """Comments and whitespace make a file large, not wrong."""
    padding = b"# " + b"x" * 997 + b"\n"
    dh = ORIGINALS[LIRL15_DH] + padding * 900                 # ~0.9 MB
    assert check("dh", str(folder / "large_dh.yaml"), dh) is not None
    urdf = ORIGINALS[URDF_FILES[0]].replace(b"</robot>", b"  " * 4_000_000 + b"</robot>")
    assert check("urdf", str(folder / "large.urdf"), urdf) is not None     # 8 MB
    header, *rows = [line for line in ORIGINALS[TRAJECTORY_CSV[0]].decode().splitlines()
                     if not line.startswith("#")]
    many = [header] + [f"{k * 0.01:.2f}," + ",".join(rows[1].split(",")[1:])
                       for k in range(100_000)]
    assert check("trajectory", str(folder / "large.csv"),
                 ("\n".join(many) + "\n").encode()) is not None       # ~2.6 MB


def test_lengths_beyond_the_limit_are_refused(folder):
    text = ORIGINALS[LIRL15_DH].decode()
    far = folder / "far.yaml"
    for value in (MAX_LENGTH * 1.01, 1e300):
        far.write_text(text.replace("d: 0.450", f"d: {value:.3e}"))   # 1.010e+09
        with pytest.raises(InputError, match=r"joints\[0\] \(joint_1\)\.d: .* beyond"):
            load_dh(str(far))
    assert check("dh", str(folder / "near.yaml"),
                 text.replace("d: 0.450", f"d: {MAX_LENGTH!r}").encode()) is not None
    urdf = ORIGINALS[URDF_FILES[1]].decode().replace('xyz="0.5 -0.2 0.1"', 'xyz="1e300 0 0"')
    with pytest.raises(InputError, match="joint 'world_to_base': origin"):
        KinematicTree.from_urdf_string(urdf)


def test_mimic_multiplier_zero_is_zero():
    """Regression: ``multiplier="0"`` was read as 1 (``0 or 1.0``)."""
    text = ORIGINALS[URDF_FILES[1]].decode().replace(
        'multiplier="5" offset="0.1"', 'multiplier="0" offset="0.1"')
    tree = KinematicTree.from_urdf_string(text)
    q = np.zeros(len(tree.joint_names))
    q[tree.joint_names.index("finger_a_joint")] = 0.03
    movable = dict(zip(tree.movable_joint_names, tree.movable_positions(q)))
    assert movable["finger_c_joint"] == 0.1


def test_a_tree_without_movable_joints_evaluates_in_batches():
    """Regression: the batch kernel of a tree with no movable joints did not compile."""
    tree = KinematicTree.from_urdf_string(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed">'
        '<parent link="a"/><child link="b"/><origin xyz="1 0 0"/></joint></robot>')
    links = tree.fk(np.zeros((3, 0)))
    assert links.shape == (3, 2, 8)
    np.testing.assert_allclose(links[:, 1], [tree.fk([])[1]] * 3, atol=0)


# -- the command line ------------------------------------------------------------

def dq_fk(*args, cwd=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=CLI_SECONDS,
                          stdin=subprocess.DEVNULL)


def assert_clean_exit(result, allowed=(0, 2)):
    assert result.returncode in allowed, (result.returncode, result.stderr)
    assert "Traceback" not in result.stderr + result.stdout, result.stderr
    if result.returncode == 2:
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("dq-fk: error: "), result.stderr
    if result.returncode == 1:
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("dq-fk check: "), result.stderr


def dh_mutations():
    mutations = st.one_of(byte_mutations(ORIGINALS[LIRL15_DH]),
                          token_mutations(ORIGINALS[LIRL15_DH], YAML_NASTY),
                          yaml_tree_mutations(ORIGINALS[LIRL15_DH]))
    return mutations


@fuzz(20)
@given(dh_mutations(), st.sampled_from([["--named", "ready"], ["--q", "0", "0.1", "0.2", "0.3",
                                                             "0.4", "0.5"]]), st.booleans())
def test_cli_fk_on_mutated_tables(folder, data, configuration, as_json):
    path = str(folder / "cli_dh.yaml")
    with open(path, "wb") as stream:
        stream.write(data)
    result = dq_fk("fk", "--dh", path, "--all", *configuration, *(["--json"] if as_json else []))
    assert_clean_exit(result)
    if result.returncode == 0 and not as_json:
        assert "poses in the base frame:" in result.stdout
    if result.returncode == 0 and as_json:
        poses = json.loads(result.stdout)["poses"]
        for pose in poses:
            values = pose["position"] + pose["quaternion_wxyz"]
            assert all(math.isfinite(v) for v in values), pose
            assert abs(math.sqrt(sum(v * v for v in pose["quaternion_wxyz"])) - 1) <= UNIT


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """A folder that looks like the lirl15 package, so the URDF's meshes resolve."""
    home = tmp_path_factory.mktemp("package")
    shutil.copy(os.path.join(ROOT, "package.xml"), home / "package.xml")
    os.symlink(os.path.join(ROOT, "meshes"), home / "meshes")
    (home / "urdf").mkdir()
    return home


AGREE = 1e-11        # the oracles agree within this: check must say 0
DISAGREE = 1e-6      # ... differ by more than this: check must say 1 (tolerance 1e-9)


def oracle_frame_errors(text, configurations=40, seed=9):
    """{frame: worst difference} between the URDF and the LIRL15 table, by the oracles.

    The URDF through urdf_oracle.MatrixURDF (ElementTree, 4x4 matrices), the
    table through oracle.chain_matrices (LIRL15_ROWS), at random
    configurations within the table's limits, as ``dq-fk check`` compares
    them: DH frames 1..6 (``link_1``..``link_6``) and ``tool0`` (DH frame 6)
    in DH frame 0 (``base_link``), URDF joints taken by the DH joints' names,
    the others at zero.
    """
    urdf = MatrixURDF(plain_xml(text))
    rng = np.random.default_rng(seed)
    worst = {}
    for q in rng.uniform(LIRL15.lower_limits, LIRL15.upper_limits, (configurations, 6)):
        poses = urdf.link_poses(dict(zip(LIRL15.joint_names, q)))
        base = np.linalg.inv(poses["base_link"])
        dh = chain_matrices(LIRL15_ROWS, q)
        for frame, expected in [(f"link_{i}", m) for i, m in enumerate(dh, start=1)] + \
                [("tool0", dh[-1])]:
            difference = np.abs(base @ poses[frame] - expected).max()
            worst[frame] = max(worst.get(frame, 0.0), difference)
    return worst


@fuzz(20)
@given(st.one_of(byte_mutations(ORIGINALS[URDF_FILES[0]]),
                 token_mutations(ORIGINALS[URDF_FILES[0]], URDF_NASTY),
                 urdf_tree_mutations(ORIGINALS[URDF_FILES[0]])))
@example(ORIGINALS[URDF_FILES[0]])                                           # agrees: 0
@example(ORIGINALS[URDF_FILES[0]].replace(b'xyz="0.15 0 0"', b'xyz="0.16 0 0"', 1))  # 1
@example(ORIGINALS[URDF_FILES[0]].replace(b"</robot>", b"</robo>"))          # unreadable: 2
def test_cli_check_on_mutated_urdfs(package, data):
    """Exit 2 exactly when the URDF cannot be read or matched to the table;
    otherwise 0 or 1 as two oracles that share no code with dq_fk decide."""
    path = str(package / "urdf" / "mutated.urdf")
    with open(path, "wb") as stream:
        stream.write(data)
    result = dq_fk("check", "--dh", LIRL15_DH, "--urdf", path, "--samples", "20")
    assert_clean_exit(result, allowed=(0, 1, 2))
    event(f"exit {result.returncode}")
    try:   # what the command reads and matches, done here
        compare(LIRL15, KinematicTree.from_file(path), samples=1)
    except InputError as error:
        assert result.returncode == 2, (str(error), result.stdout)
        assert result.stderr.strip() == f"dq-fk: error: {error}"
        return
    assert result.returncode != 2, result.stderr
    worst = oracle_frame_errors(data.decode("utf-8"))
    if max(worst.values()) <= AGREE:
        assert result.returncode == 0, (worst, result.stderr)
    elif max(worst.values()) > DISAGREE:
        assert result.returncode == 1, (worst, result.stdout)
        named = re.search(r"first (\S+):", result.stderr)[1]
        assert worst[named] > 1e-9, (named, worst)


OLD = "<!-- the old content, which a failed write must leave -->\n"


def _leftovers(folder):
    return [name for name in os.listdir(folder) if name.startswith(".dq-fk-")]


@fuzz(20)
@given(dh_mutations())
def test_cli_urdf_output_is_the_old_file_or_a_complete_urdf(folder, data):
    out = folder / "out"
    out.mkdir(exist_ok=True)
    table, output = str(folder / "urdf_dh.yaml"), out / "robot.urdf"
    with open(table, "wb") as stream:
        stream.write(data)
    output.write_text(OLD)
    result = dq_fk("urdf", "--dh", table, "--output", str(output))
    assert_clean_exit(result)
    assert _leftovers(out) == []
    if result.returncode != 0:
        assert output.read_text() == OLD
        return
    chain = load_dh_table(table)
    tree = KinematicTree.from_file(str(output))
    assert all(e.worst() <= 1e-9 for e in compare(chain, tree, samples=20))


def test_cli_urdf_output_that_cannot_be_written(folder):
    """A directory in the way, or a file where a folder should be: one error, no temp file."""
    blocked = folder / "blocked"
    blocked.mkdir(exist_ok=True)
    (blocked / "robot.urdf").mkdir(exist_ok=True)
    (blocked / "file").write_text(OLD)
    for output in (blocked / "robot.urdf", blocked / "file" / "robot.urdf"):
        result = dq_fk("urdf", "--dh", LIRL15_DH, "--output", str(output))
        assert_clean_exit(result)
        assert result.returncode == 2
    assert _leftovers(blocked) == [] and (blocked / "file").read_text() == OLD


def test_write_atomically_leaves_the_old_file_when_the_rename_fails(folder, monkeypatch):
    from dq_fk.description import files
    output = folder / "atomic.urdf"
    output.write_text(OLD)

    def refuse(*_args):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(files.os, "replace", refuse)
    with pytest.raises(InputError, match="No space left"):
        files.write_atomically(str(output), "<robot/>\n")
    assert output.read_text() == OLD and _leftovers(folder) == []


@pytest.mark.parametrize("change, named", [
    (("robot: lirl15", 'robot: "a\\nb"'), "robot: "),
    (("name: joint_1,", 'name: "joint\\u2028one",'), "joints[0].name: "),
    # (libyaml refuses the escape itself, PyYAML's own parser the text)
    (("robot: lirl15", 'robot: "\\ud800"'), ("line 12: found invalid Unicode", "robot: ")),
    (("d: 0.450", "d: 1" + "0" * 400), "joints[0] (joint_1).d: "),
    (("alpha: -pi/2", "alpha: -pi/0"), "joints[0] (joint_1).alpha: "),
    (("  zero: [", '  "a\x1eb": ['), "line 23"),
    (("d: 0.450", "d: 1.0e+10"), "joints[0] (joint_1).d: ")])
def test_cli_regressions_are_one_line(folder, change, named):
    """Found by the fuzzers: a traceback, or an error over two lines, before.

    Each change alone turns the shipped table, which both commands take
    (exit 0), into one line naming the file and the field or line (exit 2).
    """
    path = folder / "regression.yaml"
    commands = (["fk", "--named", "ready", "--all"], ["urdf", "--output", "-"])
    text = ORIGINALS[LIRL15_DH].decode()
    assert change[0] in text
    for content, status in ((text, 0), (text.replace(*change, 1), 2)):
        path.write_text(content)
        for command in commands:
            result = dq_fk(command[0], "--dh", str(path), *command[1:])
            assert_clean_exit(result)
            assert result.returncode == status, (command, result.stderr)
            if status:
                assert result.stderr.startswith(f"dq-fk: error: {path}: "), result.stderr
                assert any(n in result.stderr for n in
                           (named if isinstance(named, tuple) else (named,))), result.stderr
