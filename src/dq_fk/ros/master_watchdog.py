"""Registering a node again when the ROS master restarts.

The only module that touches rospy's internals (``rospy.impl``): checked
against rospy 1.15 (Debian 12's python3-rospy).
"""

import threading
import time

import rosgraph
import rospy
from rospy.impl.registration import (RegManager, get_registration_listeners,
                                     get_service_manager, get_topic_manager)


class MasterWatchdog:
    """Registers the node again when the master restarts (its pid changes).

    rospy registers with the master once, at start: a node that outlives its
    master keeps its connections, but the new master does not know it, so no
    node that starts later finds it, and the parameters are gone. This puts
    back the parameters the node read (``keys`` and its private ones) where
    the new master lacks them, then registers every publisher, subscriber and
    service of the node, as rospy's RegManager did at start. On the wall
    clock, so that it runs even when /clock stops.
    """

    def __init__(self, keys=(), period=1.0):
        self._master = rosgraph.Master(rospy.get_name())
        self._pid = self._master.getPid()
        keys = [rospy.resolve_name(k) for k in keys if k] + [rospy.get_name()]
        self._params = {k: rospy.get_param(k) for k in keys if rospy.has_param(k)}
        threading.Thread(target=self._watch, args=(period,), daemon=True).start()

    def _watch(self, period):
        while not rospy.is_shutdown():
            time.sleep(period)
            try:
                pid = self._master.getPid()
                if pid != self._pid:
                    rospy.logwarn(f"{rospy.get_name()}: the master restarted (pid "
                                  f"{self._pid} -> {pid}): registering again")
                    self._register()
                    self._pid = pid
            except (OSError, rosgraph.MasterException):   # down: try again later
                continue

    def _register(self):
        for key, value in self._params.items():
            if not self._master.hasParam(key):
                self._master.setParam(key, value)
        manager = next(m for m in get_registration_listeners().listeners
                       if isinstance(m, RegManager))
        for topic, data_type in get_topic_manager().get_publications():
            self._master.registerPublisher(topic, data_type, manager.uri)
        for topic, data_type in get_topic_manager().get_subscriptions():
            publishers = self._master.registerSubscriber(topic, data_type, manager.uri)
            manager.publisher_update(topic, publishers)   # connects to them
        for service, service_uri in get_service_manager().get_services():
            self._master.registerService(service, service_uri, manager.uri)
