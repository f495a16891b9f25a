"""Self-collision rules: urdf/lirl15.srdf, dq-fk srdf, and SRDF files as MoveIt writes them.

The shipped SRDF disables LIRL15's adjacent links and no pair that
collides: counted here over 3,000 random configurations with FCL asked
directly (the test's meshes, poses and pairs), every pair disabled as
``Never`` collides in none of them, and the pairs that collide most are
checked. A hand-written MoveIt-style SRDF reads back the same rules, and
``dq-fk srdf`` keeps its other elements when it writes the file again.
"""

import os
import shutil
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from collision_oracle import (LINKS, ROOT, fcl_mesh, fcl_transform, link_frames,
                              link_meshes, random_configurations, srdf_disabled)

from dq_fk.algebra.errors import InputError
from dq_fk.cli import main
from dq_fk.description.srdf import read_srdf, srdf_rules

SRDF = os.path.join(ROOT, "urdf", "lirl15.srdf")
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
ADJACENT = [("base_link", "link_1"), ("link_1", "link_2"), ("link_2", "link_3"),
            ("link_3", "link_4"), ("link_4", "link_5"), ("link_5", "link_6")]

MOVEIT_STYLE = """<?xml version="1.0" encoding="UTF-8"?>
<!--This does not replace URDF, and is not an extension of URDF.-->
<robot name="lirl15">
    <group name="manipulator">
        <chain base_link="base_link" tip_link="tool0" />
    </group>
    <group_state name="home" group="manipulator">
        <joint name="joint_1" value="0" />
        <joint name="joint_5" value="1.5708" />
    </group_state>
    <end_effector name="flange" parent_link="tool0" group="manipulator" />
    <virtual_joint name="fixed_base" type="fixed" parent_frame="world" child_link="base_link" />
    <disable_collisions link1="base_link" link2="link_1" reason="Adjacent" />
    <disable_collisions link1="link_1" link2="link_2" reason="Adjacent" />
    <disable_collisions link1="base_link" link2="link_2" reason="Never" />
    <disable_collisions link1="link_4" link2="link_6" reason="User" />
</robot>
"""


def test_the_shipped_srdf_disables_the_adjacent_links():
    rules = read_srdf(SRDF)
    for a, b in ADJACENT:
        assert (a, b, "Adjacent") in rules
    assert all(reason in ("Adjacent", "Default", "Always", "Never") for _, _, reason in rules)


def test_no_disabled_pair_collides_and_the_pairs_that_collide_are_checked():
    fcl = pytest.importorskip("fcl")
    meshes = link_meshes()
    objects = {name: fcl.CollisionObject(fcl_mesh(*meshes[name])) for name in LINKS}
    q = random_configurations(3000, 99)
    frames = link_frames(q)
    counts = {frozenset(p): 0 for p in
              [(a, b) for i, a in enumerate(LINKS) for b in LINKS[i + 1:]]}
    adjacent = {frozenset(p) for p in ADJACENT}
    for i in range(len(q)):
        for k, name in enumerate(LINKS):
            objects[name].setTransform(fcl_transform(frames[i, k]))
        for pair in counts:
            if pair in adjacent:
                continue
            a, b = sorted(pair)
            if fcl.collide(objects[a], objects[b], fcl.CollisionRequest(), fcl.CollisionResult()):
                counts[pair] += 1
    rules = {frozenset((a, b)): reason for a, b, reason in read_srdf(SRDF)}
    for pair, reason in rules.items():
        if reason == "Never":
            assert counts[pair] == 0, sorted(pair)
    colliding = sorted((n, sorted(p)) for p, n in counts.items() if n and p not in adjacent)
    assert colliding, "no pair collides in 3,000 configurations: the check checks nothing"
    for n, pair in colliding:
        assert frozenset(pair) not in rules, (pair, n)


def test_a_moveit_style_srdf_reads_back_the_same_rules():
    rules = srdf_rules(MOVEIT_STYLE.encode(), "moveit.srdf", set(LINKS + ["tool0"]))
    assert rules == [("base_link", "link_1", "Adjacent"), ("link_1", "link_2", "Adjacent"),
                     ("base_link", "link_2", "Never"), ("link_4", "link_6", "User")]


def test_an_srdf_naming_a_link_the_robot_lacks_is_refused():
    text = MOVEIT_STYLE.replace('link2="link_6"', 'link2="gripper"')
    with pytest.raises(InputError, match=r"moveit.srdf: line \d+: <disable_collisions>: "
                                         r"link2 'gripper' is not a link of the robot"):
        srdf_rules(text.encode(), "moveit.srdf", set(LINKS))


def test_dq_fk_srdf_writes_the_rules_and_keeps_the_other_elements(tmp_path, capsys):
    pytest.importorskip("fcl")
    output = tmp_path / "lirl15.srdf"
    output.write_text(MOVEIT_STYLE)
    assert main(["srdf", "--urdf", URDF, "--samples", "300", "--output", str(output)]) == 0
    assert "wrote" in capsys.readouterr().out
    root = ElementTree.parse(output).getroot()
    for tag in ("group", "group_state", "end_effector", "virtual_joint"):
        assert root.find(tag) is not None, tag
    written = {(e.get("link1"), e.get("link2"), e.get("reason"))
               for e in root.iter("disable_collisions")}
    for a, b in ADJACENT:
        assert (a, b, "Adjacent") in written
    assert ("link_4", "link_6", "User") not in written   # replaced by what was computed
    # the model reads its own rules back
    assert srdf_disabled(str(output)) == {frozenset(r[:2]) for r in written}


def test_the_collision_model_takes_its_rules_from_the_srdf_beside_the_urdf(tmp_path):
    from dq_fk import CollisionModel
    for name in ("urdf", "meshes", "config", "package.xml"):
        source = os.path.join(ROOT, name)
        (shutil.copytree if os.path.isdir(source) else shutil.copy)(source, tmp_path / name)
    (tmp_path / "urdf" / "lirl15.srdf").write_text(MOVEIT_STYLE)
    model = CollisionModel.from_urdf(str(tmp_path / "urdf" / "lirl15.urdf"))
    assert frozenset(("link_4", "link_6")) in model.disabled
    assert ("link_4", "link_6") not in model.pair_names()
    assert ("link_2", "link_4") in model.pair_names()
    np.testing.assert_equal(model.spheres.count(), CollisionModel.from_urdf(URDF).spheres.count())
