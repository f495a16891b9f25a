"""A URDF evaluated with 4x4 matrices, reading the XML with ElementTree.

Shares no code with dq_fk or urdf_parser_py: the origin is
``Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)``, a revolute or continuous joint
adds Rodrigues' rotation about its axis, a prismatic joint a translation
along it, and a mimic joint takes ``multiplier * q + offset``.
"""

import xml.etree.ElementTree as ElementTree

import numpy as np

from oracle import axis_angle_matrix, rot_x, rot_y, rot_z, trans


def _vector(element, attribute, default):
    if element is None or element.get(attribute) is None:
        return np.array(default, dtype=float)
    return np.array([float(v) for v in element.get(attribute).split()])


class MatrixURDF:
    def __init__(self, text):
        root = ElementTree.fromstring(text)
        self.joints = []
        for joint in root.findall("joint"):
            origin = joint.find("origin")
            xyz = _vector(origin, "xyz", [0, 0, 0])
            rpy = _vector(origin, "rpy", [0, 0, 0])
            mimic = joint.find("mimic")
            self.joints.append({
                "name": joint.get("name"), "type": joint.get("type"),
                "parent": joint.find("parent").get("link"),
                "child": joint.find("child").get("link"),
                "origin": trans(*xyz) @ rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0]),
                "axis": _vector(joint.find("axis"), "xyz", [1, 0, 0]),
                "mimic": None if mimic is None else (
                    mimic.get("joint"), float(mimic.get("multiplier", 1)),
                    float(mimic.get("offset", 0)))})
        children = {j["child"] for j in self.joints}
        self.root = [l.get("name") for l in root.findall("link")
                     if l.get("name") not in children][0]

    def values(self, independent):
        """Every joint's value from a dict of the independent ones."""
        values = dict(independent)
        by_name = {j["name"]: j for j in self.joints}

        def value(name):
            if name not in values:
                master, multiplier, offset = by_name[name]["mimic"]
                values[name] = multiplier * value(master) + offset
            return values[name]
        for joint in self.joints:
            if joint["type"] != "fixed":
                value(joint["name"])
        return values

    def joint_matrix(self, joint, value):
        if joint["type"] in ("revolute", "continuous"):
            return joint["origin"] @ axis_angle_matrix(joint["axis"], value)
        if joint["type"] == "prismatic":
            u = joint["axis"] / np.linalg.norm(joint["axis"])
            return joint["origin"] @ trans(*(u * value))
        return joint["origin"]

    def link_poses(self, independent):
        """Pose of every link in the root, from a dict of joint values."""
        values = self.values(independent)
        poses = {self.root: np.eye(4)}
        pending = list(self.joints)
        while pending:
            for joint in list(pending):
                if joint["parent"] in poses:
                    poses[joint["child"]] = poses[joint["parent"]] @ self.joint_matrix(
                        joint, values.get(joint["name"], 0.0))
                    pending.remove(joint)
        return poses
