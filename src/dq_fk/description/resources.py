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
    return ResourceResolver(search_from).resolve(uri)


class ResourceResolver:
    """``resolve_resource`` for many URIs: each package is looked up once.

    (A URDF names hundreds of meshes in a few packages, and each rospkg
    look-up crawls the whole package path.)
    """

    def __init__(self, search_from=()):
        self.search_from = list(search_from)
        self._packages = {}
        self._rospack = None

    def resolve(self, uri):
        if uri.startswith("file://"):
            return uri[len("file://"):]
        if not uri.startswith("package://"):
            return uri
        package, _, rest = uri[len("package://"):].partition("/")
        if package not in self._packages:
            self._packages[package] = self._find(package)
        folder = self._packages[package]
        return None if folder is None else os.path.join(folder, rest)

    def _find(self, package):
        try:
            if self._rospack is None:
                import rospkg
                self._rospack = rospkg.RosPack()
            return self._rospack.get_path(package)
        except Exception:  # rospkg absent, or the package not on its path
            pass
        for start in self.search_from:
            folder = os.path.abspath(start)
            while True:
                manifest = os.path.join(folder, "package.xml")
                if os.path.isfile(manifest) and _package_name(manifest) == package:
                    return folder
                parent = os.path.dirname(folder)
                if parent == folder:
                    break
                folder = parent
        return None


def _package_name(manifest):
    import xml.etree.ElementTree as ElementTree
    try:
        return ElementTree.parse(manifest).getroot().findtext("name")
    except ElementTree.ParseError:
        return None
