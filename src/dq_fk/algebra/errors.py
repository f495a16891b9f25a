"""The one exception type the library raises for bad input, and its messages.

Every message is one line: ``one_line`` escapes line breaks and control
characters that a file or a message brought in, ``shown`` quotes a value
shortened (a YAML alias bomb quoted in full would take minutes and
gigabytes), and ``listed`` lists the first few of many.
"""

import reprlib
import unicodedata


class InputError(ValueError):
    """Bad input: the message names the file, field, joint or argument."""


_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 80
_SHOWN.maxlist = _SHOWN.maxtuple = _SHOWN.maxdict = 8
_SHOWN.maxlevel = 3


def shown(value):
    """``repr(value)``, shortened, for a message."""
    return _SHOWN.repr(value)


def listed(items, most=8):
    """``a, b, c``, or the first ``most`` and how many in all: a message
    that lists what a file holds stays short whatever the file holds."""
    items = list(items)
    shown_items = ", ".join(str(item) for item in items[:most])
    return shown_items + (f", ... ({len(items)} in all)" if len(items) > most else "")


def has_control(text):
    """Does ``text`` hold a control character or a line break?"""
    return not text.isprintable() and any(
        unicodedata.category(c) in ("Cc", "Zl", "Zp") for c in text)


def one_line(text):
    """``text`` with control characters and line breaks escaped (``\\n``)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
