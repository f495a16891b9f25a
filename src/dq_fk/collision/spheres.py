"""The fast model's geometry: per link, spheres that enclose its collision geometry.

``SphereModel`` holds, for each link name, the centres ``(S, 3)`` (m, in
the link's frame) and radii ``(S,)`` of its spheres, and the excess stated
for it: how far, at most, the spheres reach beyond the link's solid (what
``sphere_fit`` measured when it made them; None when not known, e.g. for
spheres written by hand).

The promise is conservative: where the spheres of two bodies are clear of
each other, their exact geometry is clear; where spheres touch, the exact
model decides. It holds as long as the spheres enclose the geometry, which
``sphere_fit.fit_spheres`` guarantees for the spheres it makes and
``encloses`` checks for any.
"""

import numpy as np

from ..algebra.errors import InputError
from .geometry import Mesh, Sphere
from .sphere_fit import DEFAULT_EXCESS, Solid, fit_spheres, subdivided

# ``encloses`` checks each triangle in pieces this small (m): their corners
# all inside one sphere.
CHECK_PIECE = 0.002


class SphereModel:
    """Spheres per link: ``links[name] = (centres (S, 3), radii (S,))``."""

    def __init__(self, links, excess=None, source="spheres"):
        self.source = str(source)
        self.links = {}
        for name, (centres, radii) in links.items():
            centres = np.array(centres, dtype=float).reshape(-1, 3)
            radii = np.array(radii, dtype=float).reshape(-1)
            if len(centres) != len(radii):
                raise InputError(f"{self.source}: {name}: {len(centres)} centres "
                                 f"but {len(radii)} radii")
            if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii))):
                raise InputError(f"{self.source}: {name}: a centre or radius is NaN or Inf")
            if np.any(radii <= 0):
                k = int(np.flatnonzero(radii <= 0)[0])
                raise InputError(f"{self.source}: {name}[{k}]: radius {radii[k]:g} "
                                 f"is not positive")
            for array in (centres, radii):
                array.flags.writeable = False
            self.links[name] = (centres, radii)
        self.excess = dict(excess or {})

    @classmethod
    def fit(cls, geometry, excess=DEFAULT_EXCESS, source="generated spheres", own=None):
        """Spheres for ``geometry`` (``{link: [Part]}``) made by ``sphere_fit``,
        none reaching more than ``excess`` (m) beyond its link, or ``own[link]``
        for the links ``own`` names (a wrist link near its neighbours)."""
        links, stated = {}, {}
        own = own or {}
        for name, parts in geometry.items():
            if not parts:
                continue
            centres, radii, bound = fit_spheres(parts, own.get(name, excess), name)
            links[name], stated[name] = (centres, radii), bound
        return cls(links, stated, source)

    def count(self):
        return sum(len(r) for _, r in self.links.values())

    def stated_excess(self):
        """The largest excess stated for any link, or None if one is unknown."""
        values = [self.excess.get(name) for name in self.links]
        return None if None in values else max(values, default=0.0)

    def encloses(self, name, parts):
        """``None`` if the spheres of link ``name`` enclose every point of
        ``parts``, else a line saying where not.

        Sufficient, not necessary: each triangle (a mesh's; a box's or a
        cylinder's surface and volume as ``sphere_fit`` cuts them) is cut
        into pieces ``CHECK_PIECE`` across, and a piece is enclosed when
        one sphere holds all its corners.
        """
        centres, radii = self.links.get(name, (np.zeros((0, 3)), np.zeros(0)))
        for part in parts:
            if isinstance(part.shape, Sphere):
                centre = part.matrix()[:3, 3]
                inside = np.linalg.norm(centres - centre, axis=1) + part.shape.radius <= radii
                if not inside.any():
                    return f"{name}: sphere primitive at {centre.round(4).tolist()} is not enclosed"
                continue
            solid = Solid(part)
            size = CHECK_PIECE if isinstance(part.shape, Mesh) else CHECK_PIECE * 10
            for pieces in solid.pieces(size):
                if isinstance(part.shape, Mesh):
                    pieces = subdivided(pieces, CHECK_PIECE)
                held = np.zeros(len(pieces), dtype=bool)
                for centre, radius in zip(centres, radii):
                    far = np.linalg.norm(pieces - centre, axis=-1).max(axis=-1)
                    held |= far <= radius
                if not held.all():
                    point = pieces[~held][0].mean(axis=0)
                    return (f"{name}: the point {point.round(4).tolist()} (link frame) "
                            f"of its {type(part.shape).__name__.lower()} is in no sphere")
        return None


def bounding_sphere(centres, radii):
    """``(centre, radius)`` of a sphere holding the spheres ``centres, radii``."""
    if not len(radii):
        return np.zeros(3), 0.0
    centre = ((centres - radii[:, None]).min(axis=0) + (centres + radii[:, None]).max(axis=0)) / 2
    return centre, float(np.max(np.linalg.norm(centres - centre, axis=1) + radii))

