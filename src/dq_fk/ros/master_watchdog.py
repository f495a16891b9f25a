"""Registering a node again when the ROS master restarts.

The only module that touches rospy's internals (``rospy.impl``): checked
against rospy 1.15.15 (Debian 12's python3-rospy); each use is marked
"rospy internals". The master is spoken to with XML-RPC calls of its
public API (ROS Master API), through a proxy with a timeout of its own.
"""

import http.client
import threading
import time
import traceback
import xmlrpc.client
from collections import namedtuple

import rosgraph
import rospy
# rospy internals (1.15.15): the node's registrations, as rospy keeps them.
from rospy.impl.registration import (RegManager, get_registration_listeners,
                                     get_service_manager, get_topic_manager)

PERIOD = 1.0       # s between two looks at the master (wall clock)
TIMEOUT = 5.0      # s for one call to the master: a master that hangs is a failed look

# Errors of a master that is down, restarting or answering badly; any
# other error is a bug, logged once with its traceback.
NETWORK_ERRORS = (OSError, http.client.HTTPException, xmlrpc.client.Error)


class MasterRefused(Exception):
    """The master answered a call with an error code, or not as its API says."""


Registrations = namedtuple("Registrations", "uri publications subscriptions services connect")


def node_registrations():
    """What rospy registered for this node with the master at start.

    rospy internals (1.15.15): the RegManager among the registration
    listeners holds the node's XML-RPC URI and ``publisher_update`` (which
    connects a subscription to publishers); the topic and service managers
    list what the node offers.
    """
    manager = next((m for m in get_registration_listeners().listeners
                    if isinstance(m, RegManager)), None)
    if manager is None or not manager.uri:
        raise RuntimeError("rospy has no RegManager with a URI (not a node yet, "
                           "or rospy's internals changed)")
    topics = get_topic_manager()
    return Registrations(manager.uri, topics.get_publications(), topics.get_subscriptions(),
                         get_service_manager().get_services(), manager.publisher_update)


class _Transport(xmlrpc.client.Transport):
    def make_connection(self, host):
        connection = super().make_connection(host)
        connection.timeout = TIMEOUT
        return connection


class MasterWatchdog:
    """Registers the node again when the master restarts.

    rospy registers with the master once, at start: a node that outlives its
    master keeps its connections, but the new master does not know it, so no
    node that starts later finds it, and the parameters are gone. Every
    ``period`` s (wall clock, so that it runs when /clock stops) ``check``
    asks the master for its pid and ``/run_id`` (which roscore sets anew at
    each start, so a new master with the old pid is seen too); when they
    change, it puts back ``params`` where the new master lacks them and
    registers every publisher, subscriber and service of the node, as
    rospy's RegManager did at start. An error of any kind is logged once
    (until the master answers again) and the watch goes on; a registration
    that failed is tried again at the next look.
    """

    def __init__(self, params, master_uri, caller_id, period=PERIOD,
                 registrations=node_registrations):
        self.params = dict(params)
        self.caller_id = caller_id
        self.period = period
        self.registrations = registrations
        self._master = xmlrpc.client.ServerProxy(master_uri, transport=_Transport(),
                                                 allow_none=True)
        self._identity = None    # (pid, run_id) of the master last registered with
        self._announced = None   # the restart last logged
        self._failing = set()    # the kinds of error logged since the last good look

    def start(self):
        threading.Thread(target=self._watch, daemon=True, name="master_watchdog").start()
        return self

    def _watch(self):
        while not rospy.is_shutdown():
            self.check()
            time.sleep(self.period)

    def _call(self, method, *args):
        reply = getattr(self._master, method)(self.caller_id, *args)
        if not (isinstance(reply, (list, tuple)) and len(reply) == 3):
            raise MasterRefused(f"{method}: a reply that is not (code, message, value): "
                                f"{reply!r:.80}")
        code, message, value = reply
        if code != 1:
            raise MasterRefused(f"{method}: {message!r:.200}")
        return value

    def check(self):
        """One look at the master; True when it answered. Never raises."""
        try:
            identity = (self._call("getPid"),
                        self._call("getParam", "/run_id")
                        if self._call("hasParam", "/run_id") else None)
            if self._identity is not None and identity != self._identity:
                if identity != self._announced:   # (once, however many tries it takes)
                    rospy.logwarn(f"{self.caller_id}: the master restarted (pid, run_id "
                                  f"{self._identity} -> {identity}): registering again")
                    self._announced = identity
                self._register()
            self._identity = identity
        except Exception as error:  # every error: logged once, and the watch goes on
            self._failed(error)
            return False
        if self._failing:
            rospy.loginfo(f"{self.caller_id}: the master answers again")
            self._failing.clear()
        return True

    def _failed(self, error):
        kind = type(error).__name__
        if kind in self._failing:
            return
        self._failing.add(kind)
        text = f"{self.caller_id}: master watchdog: {kind}: {error}; trying again " \
               f"every {self.period:g} s"
        if not isinstance(error, NETWORK_ERRORS + (MasterRefused,)):
            text += "\n" + "".join(traceback.format_exception(error))
        rospy.logwarn(text)

    def _register(self):
        for key, value in self.params.items():
            if not self._call("hasParam", key):
                self._call("setParam", key, value)
        node = self.registrations()
        for topic, data_type in node.publications:
            self._call("registerPublisher", topic, data_type, node.uri)
        for topic, data_type in node.subscriptions:
            publishers = self._call("registerSubscriber", topic, data_type, node.uri)
            node.connect(topic, publishers)
        for service, service_uri in node.services:
            self._call("registerService", service, service_uri, node.uri)


def watch_master(keys=()):
    """Start a ``MasterWatchdog`` for this node (after ``init_node``).

    It puts back the parameters ``keys`` and the node's private ones, as
    they were now.
    """
    keys = [rospy.resolve_name(k) for k in keys if k] + [rospy.get_name()]
    params = {k: rospy.get_param(k) for k in keys if rospy.has_param(k)}
    return MasterWatchdog(params, rosgraph.get_master_uri(), rospy.get_name()).start()
