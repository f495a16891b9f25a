"""Where ``dq_fk.description`` plugs in the file readers of the models.

Kinematics may not import the room above it, yet ``DHChain.from_yaml`` and
``KinematicTree.from_file`` are the calls users reach for. The description
room registers its readers here when it is imported (``import dq_fk`` does
that first), and the classmethods look them up by kind.
"""

_READERS = {}


def register(kind, reader):
    """Make ``reader`` the function that reads files of ``kind``."""
    _READERS[kind] = reader


def read(kind, *args, **kwargs):
    try:
        reader = _READERS[kind]
    except KeyError:
        raise RuntimeError(f"no reader for {kind} files: import dq_fk "
                           f"(dq_fk.description registers them)") from None
    return reader(*args, **kwargs)
