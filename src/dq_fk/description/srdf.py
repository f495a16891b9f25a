"""SRDF files: the self-collision rules, read and written as MoveIt's are.

Only ``<disable_collisions link1="a" link2="b" reason="Adjacent"/>``
matters here; the rest of a MoveIt config package's SRDF (groups, group
states, end effectors, virtual joints) is kept when the file is written
again and skipped when it is read. A reason is free text in MoveIt; the
Setup Assistant writes ``Adjacent``, ``Default``, ``Always``, ``Never`` (and
``User``), and so does ``dq-fk srdf``. A link the robot does not have is an
``InputError`` naming the file, the line and the link.
"""

import os

from ..algebra.errors import InputError
from .files import MIB, read_limited, write_atomically
from .urdf_xml import parse_xml

MAX_SRDF_BYTES = 8 * MIB


def read_srdf(path, links=None):
    """``[(link1, link2, reason)]`` of an SRDF file; ``links``: the robot's
    link names, each named link checked against them."""
    return srdf_rules(read_limited(path, MAX_SRDF_BYTES, "SRDF"), str(path), links)


def srdf_rules(data, source, links=None):
    root = parse_xml(data, source, MAX_SRDF_BYTES, "SRDF")
    if root.tag != "robot":
        raise InputError(f"{source}: not an SRDF: the root element is <{root.tag}>, "
                         f"not <robot>")
    rules = []
    for element in root.iter("disable_collisions"):
        where = f"{source}: line {element.sourceline}: <disable_collisions>"
        pair = [element.get("link1"), element.get("link2")]
        for key, name in zip(("link1", "link2"), pair):
            if not name:
                raise InputError(f"{where}: no {key}")
            if links is not None and name not in links:
                raise InputError(f"{where}: {key} {name!r} is not a link of the robot")
        rules.append((pair[0], pair[1], element.get("reason") or ""))
    return rules


def srdf_text(robot, rules, keep=None, note=""):
    """An SRDF of ``rules``; ``keep``: an SRDF's text whose other elements stay."""
    from lxml import etree
    if keep is not None:
        root = parse_xml(keep, "SRDF", MAX_SRDF_BYTES, "SRDF")
        for element in list(root.iter("disable_collisions")):
            element.getparent().remove(element)
    else:
        root = etree.Element("robot", name=robot)
    if note:
        root.insert(0, etree.Comment(" " + note.replace("--", "- -") + " "))
    for link1, link2, reason in rules:
        etree.SubElement(root, "disable_collisions", link1=link1, link2=link2,
                         reason=reason)
    etree.indent(root, space="  ")
    return '<?xml version="1.0" ?>\n' + etree.tostring(root, encoding="unicode") + "\n"


def write_srdf(path, robot, rules, note=""):
    """Write ``rules`` to ``path``, keeping the other elements of the SRDF there."""
    keep = None
    if path != "-" and os.path.exists(path):
        keep = read_limited(path, MAX_SRDF_BYTES, "SRDF")
    text = srdf_text(robot, rules, keep, note)
    write_atomically(path, text)
    return text
