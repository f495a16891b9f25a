"""The names of the frames in the URDF that ``dq-fk urdf`` writes for a DH table.

DH frame 0 is ``base_link``, DH frame i is ``link_i``, the tool is ``tool0``,
and ``base`` is the robot's base when the table places frame 0 with
``base``. The model comparison and the transform publisher's DH mode look
for these names.
"""

BASE_LINK = "base_link"
TOOL_LINK = "tool0"
ROOT_LINK = "base"          # only when the DH table places frame 0 by ``base``
FIXED_SUFFIX = "_hx"        # the fixed joint of a row's h_x factor


def link_name(index):
    """The link of DH frame ``index``."""
    return BASE_LINK if index == 0 else f"link_{index}"


def dh_frame_index(link, dof):
    """``i`` if ``link`` is ``link_i`` for ``1 <= i <= dof``, else None."""
    if link.startswith("link_") and link[5:].isdigit() and \
            1 <= int(link[5:]) <= dof:
        return int(link[5:])
    return None
