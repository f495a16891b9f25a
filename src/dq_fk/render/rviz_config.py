"""RViz configuration files: load one (it must have an Orbit view),
``configure`` a copy (camera, window size, displays on or off by name, the
tool's trail), write it, and read its window size and background colour.
The display names that ``dq-fk render``'s options switch are those of
``rviz/render.rviz``."""

import yaml

from ..algebra.errors import InputError
from ..description.dh_urdf_names import TOOL_LINK
from .camera import OrbitView

DEFAULT_SIZE = (640, 480)         # when the config has no Window Geometry

# Display names in rviz/render.rviz that options switch on and off.
TF_DISPLAY = "TF"
MARKER_DISPLAY = "EndEffectorMarker"
ROBOT_DISPLAY = "RobotModel"
TRAIL_LINK = TOOL_LINK
# With the TF display on, the links are drawn see-through, so that the DH
# frames' axes and names inside them show (RViz draws no name on top).
FRAMES_ROBOT_ALPHA = 0.6


def load_rviz_config(path):
    """The parsed ``.rviz`` file; InputError naming ``path`` if it is not one."""
    try:
        with open(path, encoding="utf-8") as stream:
            config = yaml.safe_load(stream)
    except OSError as error:
        raise InputError(f"{path}: cannot read: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise InputError(f"{path}: not an RViz config: {' '.join(str(error).split())}") from None
    if not isinstance(config, dict) or "Visualization Manager" not in config:
        raise InputError(f"{path}: not an RViz config (no 'Visualization Manager')")
    OrbitView.from_config(config)
    return config


def configure(config, view, size, displays=None, trail=None):
    """A copy of ``config`` with the camera, the window size, displays
    switched on or off by name (``{name: bool}``), and the tool trail; the
    robot see-through (``FRAMES_ROBOT_ALPHA``) when the TF display is on."""
    config = yaml.safe_load(yaml.safe_dump(config))
    view.write_into(config)
    width, height = size
    geometry = config.setdefault("Window Geometry", {})
    geometry.update({"Width": int(width), "Height": int(height), "X": 0, "Y": 0,
                     "Hide Left Dock": True, "Hide Right Dock": True})
    manager = config["Visualization Manager"]
    for display in manager.get("Displays", []):
        name = display.get("Name")
        if displays and name in displays:
            display["Enabled"] = display["Value"] = bool(displays[name])
        if displays and displays.get(TF_DISPLAY) and name == ROBOT_DISPLAY:
            display["Alpha"] = FRAMES_ROBOT_ALPHA
        if trail is not None and name == ROBOT_DISPLAY:
            links = display.setdefault("Links", {})
            links.setdefault(TRAIL_LINK, {"Alpha": 1, "Show Axes": False})
            links[TRAIL_LINK]["Show Trail"] = bool(trail)
    return config


def window_size(config):
    """(width, height) of a parsed ``.rviz`` file's Window Geometry."""
    geometry = config.get("Window Geometry") or {}
    try:
        return int(geometry["Width"]), int(geometry["Height"])
    except (KeyError, TypeError, ValueError):
        return DEFAULT_SIZE


def background_colour(config):
    """(r, g, b) of RViz's background, 0..255."""
    text = config["Visualization Manager"].get("Global Options", {}).get(
        "Background Color", "48; 48; 48")
    return tuple(int(v) for v in str(text).split(";"))


def write_rviz_config(config, path):
    with open(path, "w", encoding="utf-8") as stream:
        yaml.safe_dump(config, stream, sort_keys=False, default_flow_style=False)
