"""Mesh files read into ``collision.geometry.Mesh``: COLLADA (.dae), STL, OBJ.

trimesh reads them (pycollada under it for COLLADA), with the file's own
node transforms and units applied, as RViz shows them; coincident vertices
are merged, so that a closed surface is seen to be closed. A URDF's
``scale`` multiplies the vertices. Without trimesh the message says what
to install; the sphere model, read from its YAML, needs no mesh files.

A file read once is kept, keyed by its path, size and modification time.
"""

import os

import numpy as np

from ..algebra.errors import InputError, one_line
from ..collision.geometry import Mesh
from .files import MIB, read_limited

# A collision mesh is a few thousand triangles; the cap bounds a read's time.
MAX_MESH_BYTES = 64 * MIB
FORMATS = {".dae": "dae", ".stl": "stl", ".obj": "obj"}
INSTALL = ("pip install -r tools/requirements.txt (trimesh==5.2.5 and "
           "pycollada==0.9.3; ./run setup does it in .ws/venv)")

_cache = {}


def trimesh_missing():
    """Why mesh files cannot be read here, or None."""
    try:
        import trimesh  # noqa: F401
    except ImportError:
        return f"reading mesh files needs trimesh: {INSTALL}"
    return None


def read_mesh(path, scale=(1.0, 1.0, 1.0), where=None, uri=None):
    """The ``Mesh`` of the file at ``path`` (a local path), scaled; ``uri``:
    how the file was named (``package://...``), kept for displays."""
    where = where or str(path)
    extension = os.path.splitext(str(path))[1].lower()
    if extension not in FORMATS:
        raise InputError(f"{where}: {path}: unknown mesh format {extension or '(none)'!r}; "
                         f"expected {', '.join(FORMATS)}")
    try:
        info = os.stat(path)
    except OSError as error:
        raise InputError(f"{where}: mesh file {path} cannot be read: "
                         f"{error.strerror}") from None
    key = (os.path.abspath(path), info.st_size, info.st_mtime_ns)
    if key not in _cache:
        _cache[key] = _load(path, FORMATS[extension], where)
    vertices, triangles = _cache[key]
    scale = tuple(float(v) for v in scale)
    return Mesh(vertices * np.asarray(scale), triangles, where=where,
                uri=uri or f"file://{os.path.abspath(path)}", scale=scale)


def _load(path, kind, where):
    missing = trimesh_missing()
    if missing:
        raise InputError(f"{where}: {missing}")
    import io
    import trimesh
    data = read_limited(path, MAX_MESH_BYTES, "mesh file")
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=kind, force="mesh",
                              process=False)
    except ImportError as error:   # pycollada, for COLLADA
        raise InputError(f"{where}: {path}: {error}; {INSTALL}") from None
    except Exception as error:     # the readers raise anything on a bad file
        raise InputError(one_line(f"{where}: {path}: not a readable {kind.upper()} "
                                  f"file: {error}")) from None
    if not isinstance(loaded, trimesh.Trimesh) or not len(loaded.faces):
        raise InputError(f"{where}: {path}: holds no triangles")
    loaded.merge_vertices()
    return np.array(loaded.vertices, dtype=float), np.array(loaded.faces, dtype=np.int64)
