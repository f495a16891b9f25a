"""The package's rooms, and the one direction of their imports.

Reads the source of src/dq_fk with ``ast`` (nothing is imported), so an
import hidden inside a function counts as much as one at the top.
"""

import ast
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = os.path.join(ROOT, "src", "dq_fk")

# What each room may import of ours (docs/library.md, "The package").
ALLOWED = {
    "algebra": set(),
    "system": set(),
    "kinematics": {"algebra"},
    "collision": {"algebra", "kinematics"},
    "description": {"algebra", "kinematics", "collision"},
    "verification": {"algebra", "kinematics", "collision", "description"},
    "ros": {"algebra", "kinematics", "collision", "description", "verification"},
    "render": {"algebra", "kinematics", "description", "system"},
    "cli": {"algebra", "kinematics", "collision", "description", "verification", "render"},
}
# The top of the package (dq_fk/__init__.py, __main__.py) gathers names.
TOP = "dq_fk"
ROS_RUNTIME = {"rospy", "rosgraph", "tf2_ros", "genpy", "genmsg", "roslib", "std_msgs",
               "geometry_msgs", "sensor_msgs", "visualization_msgs", "tf2_msgs",
               "actionlib", "actionlib_msgs", "trajectory_msgs", "control_msgs", "rosbag"}
MAX_LINES = 400


def _modules():
    """``{dotted name: path}`` of every module of the package."""
    found = {}
    for folder, _, files in os.walk(PACKAGE):
        for name in files:
            if not name.endswith(".py"):
                continue
            path = os.path.join(folder, name)
            parts = os.path.relpath(path, os.path.dirname(PACKAGE))[:-3].split(os.sep)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


MODULES = _modules()


def _is_package(module):
    return MODULES[module].endswith("__init__.py")


def _imports(module):
    """``(ours, theirs)``: dotted names of what ``module`` imports."""
    with open(MODULES[module], encoding="utf-8") as stream:
        tree = ast.parse(stream.read(), MODULES[module])
    package = module if _is_package(module) else module.rpartition(".")[0]
    ours, theirs = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package
                for _ in range(node.level - 1):
                    base = base.rpartition(".")[0]
                base = f"{base}.{node.module}" if node.module else base
            else:
                base = node.module
            # ``from . import x`` imports the submodule x when there is one
            names = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                     for a in node.names]
        else:
            continue
        for name in names:
            (ours if name == TOP or name.startswith(TOP + ".") else theirs).add(name)
    return ours, theirs


def _room(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] != "__main__" else TOP


def test_the_rooms_are_the_ones_the_readme_names():
    rooms = {_room(m) for m in MODULES} - {TOP}
    assert rooms == set(ALLOWED)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _room(m) != TOP))
def test_each_room_imports_only_the_rooms_below_it(module):
    room = _room(module)
    ours, _ = _imports(module)
    wrong = sorted(name for name in ours
                   if _room(name) != room and _room(name) not in ALLOWED[room])
    assert not wrong, (f"{module} ({room}) imports {wrong}; {room} may import "
                       f"only {sorted(ALLOWED[room]) or 'nothing of ours'}")


def test_no_module_imports_itself_back():
    graph = {m: {n for n in _imports(m)[0] if n in MODULES and n != m}
             for m in MODULES}
    state, cycles = {}, []

    def visit(module, path):
        state[module] = "open"
        for other in sorted(graph[module]):
            if state.get(other) == "open":
                cycles.append(path[path.index(other):] + [other])
            elif other not in state:
                visit(other, path + [other])
        state[module] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_only_the_ros_room_imports_rospy(module):
    _, theirs = _imports(module)
    ros = sorted(n for n in theirs if n.split(".")[0] in ROS_RUNTIME)
    if _room(module) != "ros":
        assert not ros, f"{module} imports {ros}"
    internals = sorted(n for n in theirs if n.startswith("rospy.impl"))
    if module != "dq_fk.ros.master_watchdog":
        assert not internals, f"{module} imports rospy internals {internals}"


def test_the_ros_room_can_be_imported_without_rospy():
    # dq_fk.ros.transform_publisher is the ROS-free core: the package's
    # __init__ must not pull rospy in on the way.
    _, theirs = _imports("dq_fk.ros")
    assert not theirs


@pytest.mark.parametrize("module", sorted(MODULES))
def test_modules_are_small_or_say_why_not(module):
    with open(MODULES[module], encoding="utf-8") as stream:
        text = stream.read()
    docstring = ast.get_docstring(ast.parse(text)) or ""
    assert docstring, f"{module} has no docstring"
    lines = text.count("\n")
    assert lines <= MAX_LINES or "one piece" in docstring, (
        f"{module}: {lines} lines; split it, or say in its docstring why it "
        f"must be one piece")


@pytest.mark.parametrize("room", sorted(m for m in MODULES
                                         if _is_package(m) and m != TOP))
def test_every_subpackage_says_what_it_holds_and_where_new_things_go(room):
    with open(MODULES[room], encoding="utf-8") as stream:
        docstring = ast.get_docstring(ast.parse(stream.read())) or ""
    assert "Imports" in docstring or "imports" in docstring, room
    assert "goes here" in docstring or "is a module here" in docstring, room


def test_setup_py_lists_every_subpackage():
    with open(os.path.join(ROOT, "setup.py"), encoding="utf-8") as stream:
        tree = ast.parse(stream.read())
    listed = None
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "packages":
            listed = set(ast.literal_eval(node.value))
    assert listed == {m for m in MODULES if _is_package(m)}
