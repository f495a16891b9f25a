"""The XML side of reading a URDF: the document, and numbers as urdfdom reads them.

A robot description comes as bytes (a file, stdin) or as text (the
``robot_description`` parameter, a Python string). Both may start with what
published descriptions start with: a byte order mark, an XML declaration
naming an encoding (``<?xml version="1.0" encoding="utf-8"?>``), comments
and processing instructions before the root. Bytes are decoded as their
declaration says; text is already decoded, so its declaration is dropped
(lxml refuses text that names an encoding).

The parser expands no entities, reads no DTD and touches no network;
libxml2 caps the nesting at 256 levels and refuses entity amplification.
A document that declares entities is refused outright: no URDF needs them,
and urdfdom (robot_state_publisher's parser) cannot read such a document
either. Comments and processing instructions are dropped.

``urdf_number`` and ``urdf_vector`` read numbers the way urdfdom does, so
that a file robot_state_publisher takes is taken and one it refuses for a
number is refused: decimal, with an optional exponent and leading blank
space; no ``nan``, ``inf``, hexadecimal or trailing characters; finite;
vector components separated by spaces only.
"""

import math
import re

from ..algebra.errors import InputError, one_line

# A declaration at the start (after a byte order mark and blank space, which
# urdfdom tolerates and libxml2 does not).
_TEXT_DECLARATION = re.compile(r"\A\ufeff?\s*<\?xml\s[^>]*\?>")
_BYTES_BEFORE_DECLARATION = re.compile(rb"\A(\xef\xbb\xbf)?\s+(?=<\?xml\s)")
_NUMBER = re.compile(
    r"[ \t\n\r\f\v]*[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
# libxml2 appends where it read the text from, which says nothing here.
_LIBXML_ORIGIN = re.compile(r"\s*\(<string>, line \d+\)$")


def _parser():
    from lxml import etree
    return etree.XMLParser(resolve_entities=False, no_network=True,
                           load_dtd=False, dtd_validation=False,
                           huge_tree=False, remove_comments=True,
                           remove_pis=True)


def parse_xml(data, source, limit, kind="URDF"):
    """The root element of the XML document ``data`` (str or bytes).

    At most ``limit`` bytes (or characters). Every problem is one
    ``InputError`` that starts with ``source`` and names the ``kind`` of
    document expected (an SRDF is read here too).
    """
    from lxml import etree
    if isinstance(data, str):
        text = _TEXT_DECLARATION.sub("", data, count=1).lstrip("\ufeff")
    elif isinstance(data, (bytes, bytearray, memoryview)):
        text = _BYTES_BEFORE_DECLARATION.sub(lambda m: m.group(1) or b"",
                                             bytes(data), count=1)
    else:
        raise InputError(f"{source}: expected the {kind} as text or bytes, got "
                         f"{type(data).__name__}")
    if len(text) > limit:
        raise InputError(f"{source}: too large: over {limit} bytes")
    try:
        root = etree.fromstring(text, _parser())
    except etree.XMLSyntaxError as error:
        raise InputError(f"{source}: not a valid {kind}: "
                         f"{_syntax_message(error)}") from None
    except (ValueError, LookupError) as error:   # e.g. an unknown encoding
        raise InputError(one_line(f"{source}: not a valid {kind}: {error}")) from None
    dtd = root.getroottree().docinfo.internalDTD
    if dtd is not None and any(True for _ in dtd.iterentities()):
        raise InputError(f"{source}: not a valid {kind}: it declares entities "
                         f"(<!ENTITY>), which a {kind} may not")
    _drop_default_namespace(root)
    return root


def _syntax_message(error):
    message = _LIBXML_ORIGIN.sub("", " ".join(str(error).split()))
    if message.startswith("Excessive depth in document"):
        where = message.rpartition(", line ")[2]
        message = f"elements nested more than 256 levels deep, line {where}"
    return one_line(message)


def _drop_default_namespace(root):
    """Tags in a default namespace (``<robot xmlns="...">``) by their names.

    urdfdom reads ``<link>`` there as a link; a prefixed tag
    (``<xacro:property>``) stays in its namespace, so matches no URDF name.
    """
    from lxml import etree
    for element in root.iter():
        if isinstance(element.tag, str) and element.tag.startswith("{") \
                and element.prefix is None:
            element.tag = etree.QName(element).localname


def urdf_number(text):
    """The number ``text`` holds, as urdfdom reads it, or None."""
    if text is None or not _NUMBER.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def urdf_vector(text, size):
    """The ``size`` numbers of ``text`` (separated by spaces), or None."""
    parts = [part for part in (text or "").split(" ") if part]
    values = [urdf_number(part) for part in parts]
    if len(values) != size or None in values:
        return None
    return values
