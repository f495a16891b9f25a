"""Where ``package://`` and ``file://`` resources are on this machine.

Through ROS's package path (rospkg) when it is set, else by walking up from
given folders to a package.xml that names the package. Never through a
shell.
"""

import os


def resolve_resource(uri, search_from=()):
    """Local path of a URDF resource: ``package://``, ``file://`` or a path.

    ``package://NAME/...`` is found through ROS's package path when it is
    set, else in the folders of ``search_from`` and their parents that hold
    a package.xml naming NAME. Returns None when the package is not found.
    """
    if uri.startswith("file://"):
        return uri[len("file://"):]
    if not uri.startswith("package://"):
        return uri
    package, _, rest = uri[len("package://"):].partition("/")
    for folder in _package_candidates(package, search_from):
        return os.path.join(folder, rest)
    return None


def _package_candidates(package, search_from):
    try:
        import rospkg
        yield rospkg.RosPack().get_path(package)
        return
    except Exception:  # rospkg absent, or the package not on its path
        pass
    for start in search_from:
        folder = os.path.abspath(start)
        while True:
            manifest = os.path.join(folder, "package.xml")
            if os.path.isfile(manifest) and _package_name(manifest) == package:
                yield folder
                return
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent


def _package_name(manifest):
    import xml.etree.ElementTree as ElementTree
    try:
        return ElementTree.parse(manifest).getroot().findtext("name")
    except ElementTree.ParseError:
        return None
