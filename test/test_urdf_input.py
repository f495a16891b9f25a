"""A URDF as text or bytes: what comes before the root, hostile XML, numbers.

The node's robot_description is a Python string, a file is bytes; both go
through ``KinematicTree.from_urdf_string``. Each case here is given both
ways. Expected values come from the text of the case itself (the origin it
states), checked with the matrix oracle.
"""

import numpy as np
import pytest

from dq_fk import InputError, KinematicTree
from oracle import matrix_of_dq
from urdf_oracle import MatrixURDF

BODY = ('<robot name="r"><link name="a"/><link name="b"/>'
        '<joint name="j" type="continuous"><parent link="a"/><child link="b"/>'
        '<origin xyz="0.1 -0.2 0.3" rpy="0.4 -0.5 0.6"/><axis xyz="0 1 0"/></joint></robot>')
DEEP = 100_000


def both(text):
    """The case as the parameter's string and as the file's bytes."""
    return [("text", text), ("bytes", text.encode("utf-8"))]


@pytest.mark.parametrize("prefix", [
    '<?xml version="1.0" encoding="utf-8"?>\n',
    '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n',
    "<?xml version='1.0' encoding='ascii'?>",
    '\ufeff<?xml version="1.0" encoding="utf-8"?>\r\n',
    '\ufeff',
    '\n\n  <?xml version="1.0"?>\n',          # blank lines first: urdfdom takes them
    '<?xml version="1.0"?><!-- a --><?pi x?>\n<!-- b -->\n',
])
def test_what_comes_before_the_root(prefix):
    text = prefix + BODY
    expected = MatrixURDF(BODY).link_poses({"j": 0.7})["b"]
    for kind, data in both(text):
        tree = KinematicTree.from_urdf_string(data, source="t.urdf")
        np.testing.assert_allclose(matrix_of_dq(tree.fk([0.7])[1]), expected, atol=1e-12,
                                   err_msg=kind)
        assert tree.urdf_warnings == []


def test_a_default_namespace_is_read_as_urdfdom_reads_it():
    tree = KinematicTree.from_urdf_string(BODY.replace('<robot name="r">',
                                                       '<robot name="r" xmlns="urn:x">'))
    assert tree.link_names == ["a", "b"] and tree.joint_names == ["j"]


@pytest.mark.parametrize("data, expected", [
    ('<robot name="r"><link name="a"/>' + "<x>" * DEEP + "</x>" * DEEP + "</robot>",
     "not a valid URDF: elements nested more than 256 levels deep, line 1"),
    ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
     + "".join(f'<!ENTITY e{i} "{(f"&e{i - 1};" if i else "&a;") * 10}">' for i in range(10))
     + ']>\n<robot name="&e9;"><link name="a"/></robot>', "not a valid URDF: "),
    ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY z SYSTEM "file:///etc/passwd">]>\n'
     '<robot name="r"><link name="&z;"/></robot>', "not a valid URDF: "),
    ('<!DOCTYPE r [<!ENTITY n "b">]><robot name="r"><link name="a"/></robot>',
     "not a valid URDF: it declares entities (<!ENTITY>), which a URDF may not"),
    ('<robot name="r"><link name="a"/></robot><robot name="s"/>', "not a valid URDF: Extra content"),
    ("", "not a valid URDF: "),
    ('<robt name="r"><link name="a"/></robt>', "not a URDF: the root element is <robt>, not <robot>"),
    ('<robot><link name="a"/></robot>', "<robot> has no name"),
    ('<robot name="r"/>', "no <link> (a URDF needs at least one)"),
])
def test_hostile_and_broken_documents_are_one_line(data, expected):
    for kind, given in both(data):
        with pytest.raises(InputError) as error:
            KinematicTree.from_urdf_string(given, source="t.urdf")
        message = str(error.value)
        assert message.startswith(f"t.urdf: {expected}"), (kind, message)
        assert message.splitlines() == [message] and len(message) < 300, kind


def test_bytes_follow_their_declaration_and_text_is_already_decoded():
    latin = '<?xml version="1.0" encoding="ISO-8859-1"?>\n<robot name="caf\u00e9"><link name="a"/></robot>'
    assert KinematicTree.from_urdf_string(latin.encode("latin-1")).name == "caf\u00e9"
    assert KinematicTree.from_urdf_string(latin).name == "caf\u00e9"
    with pytest.raises(InputError, match="^t.urdf: not a valid URDF: "):
        KinematicTree.from_urdf_string('<?xml version="1.0" encoding="no-such-code"?>'
                                       '<robot name="r"/>'.encode(), source="t.urdf")
    with pytest.raises(InputError, match="^t.urdf: expected the URDF as text or bytes, got int"):
        KinematicTree.from_urdf_string(42, source="t.urdf")


@pytest.mark.parametrize("xyz, accepted", [
    ("1 2 3", True), ("  1  2   3 ", True), ("+1 .5 1.", True), ("1e-320 0 -1E+2", True),
    ("1 2", False), ("1 2 3 4", False), ("", False), ("1,2,3", False), ("nan 0 0", False),
    ("inf 0 0", False), ("1e309 0 0", False), ("0x10 0 0", False), ("1_0 0 0", False),
    ("1d0 0 0", False), ("1 2 3junk", False), ("\u0661 0 0", False),
])
def test_numbers_are_read_as_urdfdom_reads_them(xyz, accepted):
    """(Each verdict is check_urdf's, urdfdom 3.0.1, on the same origin.)"""
    text = BODY.replace('xyz="0.1 -0.2 0.3"', f'xyz="{xyz}"')
    if accepted:
        expected = [float(v) for v in xyz.split()]
        tree = KinematicTree.from_urdf_string(text)
        np.testing.assert_allclose(matrix_of_dq(tree.fk([0.0])[1])[:3, 3], expected,
                                   rtol=1e-15, atol=1e-12)
    else:
        with pytest.raises(InputError, match=r"joint 'j': <origin> xyz: expected 3 numbers"):
            KinematicTree.from_urdf_string(text)
