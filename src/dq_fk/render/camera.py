"""RViz's Orbit camera: ``OrbitView`` (read from and written into a parsed
``.rviz`` file, checked as ``dq-fk render``'s camera options) and
``replace_view``."""

from dataclasses import dataclass, replace

import numpy as np

from ..algebra.errors import InputError


@dataclass(frozen=True)
class OrbitView:
    """RViz's Orbit view: the camera at ``focal + distance * (cos(yaw)
    cos(pitch), sin(yaw) cos(pitch), sin(pitch))`` in the fixed frame,
    looking at ``focal`` with z up; ``fov`` is the vertical field of view."""

    distance: float = 3.6
    yaw: float = 0.75
    pitch: float = 0.45
    focal: tuple = (0.35, 0.0, 0.6)
    fov: float = 0.785398
    near_clip: float = 0.01

    @classmethod
    def from_config(cls, config):
        """The current view of a parsed ``.rviz`` file (it must be Orbit)."""
        view = (config.get("Visualization Manager") or {}).get("Views", {}).get("Current")
        if not isinstance(view, dict) or view.get("Class") != "rviz/Orbit":
            raise InputError("rviz config: Views.Current must be an rviz/Orbit view")
        focal = view.get("Focal Point") or {}
        try:
            return cls(distance=float(view["Distance"]), yaw=float(view["Yaw"]),
                       pitch=float(view["Pitch"]),
                       focal=(float(focal["X"]), float(focal["Y"]), float(focal["Z"])),
                       fov=float(view.get("Field of View", cls.fov)),
                       near_clip=float(view.get("Near Clip Distance", cls.near_clip)))
        except (KeyError, TypeError, ValueError) as error:
            raise InputError(f"rviz config: Views.Current: {error!r}") from None

    def check(self):
        """``self`` if RViz can show it; InputError naming the option if not."""
        if not (self.distance > 0 and np.isfinite(self.distance)):
            raise InputError(f"--distance: must be above 0, got {self.distance}")
        if not 0.01 <= self.fov <= 3.0:
            raise InputError(f"--fov: expected 0.01 to 3.0 rad, got {self.fov}")
        if not abs(self.pitch) < 0.5 * np.pi:
            raise InputError(f"--pitch: expected within +-pi/2 rad, got {self.pitch}")
        if not all(np.isfinite(v) for v in (self.yaw, *self.focal)):
            raise InputError("--yaw, --focal: must be finite")
        return self

    def write_into(self, config):
        view = config["Visualization Manager"]["Views"]["Current"]
        view["Distance"] = float(self.distance)
        view["Yaw"] = float(self.yaw)
        view["Pitch"] = float(self.pitch)
        view["Focal Point"] = {"X": float(self.focal[0]), "Y": float(self.focal[1]),
                               "Z": float(self.focal[2])}
        view["Field of View"] = float(self.fov)
        view["Near Clip Distance"] = float(self.near_clip)
        view["Target Frame"] = "<Fixed Frame>"


def replace_view(view, **changes):
    """``view`` with some of its fields changed (``focal`` a 3-tuple)."""
    return replace(view, **changes)
