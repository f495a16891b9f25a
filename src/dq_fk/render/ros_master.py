"""The scene's ROS master, spoken to through the ROS Master API (XML-RPC,
as documented for ROS 1): its pid, setting a parameter, and whether a node
publishes a topic. No rospy: the render room runs every ROS program as a
child process and only asks the master about them."""

import xmlrpc.client

from .errors import RenderError

CALLER_ID = "/dq_fk_render"


class MasterClient:
    """The master at ``uri``; every failure is a one-line ``RenderError``."""

    def __init__(self, uri):
        self.uri = uri

    def _call(self, method, *args):
        try:
            return getattr(xmlrpc.client.ServerProxy(self.uri), method)(CALLER_ID, *args)
        except (OSError, xmlrpc.client.Error) as error:
            raise RenderError(f"the ROS master stopped answering: {error}") from None

    def pid(self):
        """The master's pid. OSError or xmlrpc.client.Error while it starts."""
        code, _, pid = xmlrpc.client.ServerProxy(self.uri).getPid(CALLER_ID)
        return pid if code == 1 else None

    def set_param(self, name, value):
        code, message, _ = self._call("setParam", name, value)
        if code != 1:
            raise RenderError(f"cannot set {name}: {message}")

    def publishes(self, topic, node):
        """True when the master lists ``node`` as a publisher of ``topic``."""
        try:
            code, _, (publishers, _, _) = self._call("getSystemState")
        except (TypeError, ValueError) as error:
            raise RenderError(f"the ROS master answered getSystemState with "
                              f"{error}") from None
        return code == 1 and any(name == topic and node in nodes
                                 for name, nodes in publishers)
