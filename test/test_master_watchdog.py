"""The master watchdog against a fake master that fails in every way it can.

The fake is an XML-RPC server on loopback with the calls of the ROS Master
API that the watchdog makes (getPid, hasParam, getParam, setParam,
registerPublisher, registerSubscriber, registerService), and a fault of
choice per call: down (connection refused), an HTTP 500
(xmlrpc.client.ProtocolError), the connection closed without an answer, a
status line that is not HTTP (http.client.BadStatusLine, an HTTPException
that is not an OSError), an XML-RPC Fault, a reply of the wrong shape, an
error code, a hang past the watchdog's timeout. After each, the watchdog
must still be watching: it notices the next restart and registers again.
rospy is imported but no node is started (``node_registrations`` is faked,
except where its own failure is the fault).
"""

import socketserver
import threading
import time
from xmlrpc.server import SimpleXMLRPCRequestHandler, SimpleXMLRPCServer

import pytest

rospy = pytest.importorskip("rospy", reason="needs Debian's python3-rospy (the venv)")
from dq_fk.ros import master_watchdog  # noqa: E402
from dq_fk.ros.master_watchdog import MasterWatchdog, Registrations  # noqa: E402

DEADLINE = 10.0


class FakeMaster:
    """The master API calls the watchdog makes, with faults on demand."""

    def __init__(self):
        self.pid = 100
        self.run_id = "run-1"
        self.params = {}
        self.calls = []
        self.fault = None      # what the next calls do instead of answering
        self.lock = threading.Lock()
        master = self

        class Handler(SimpleXMLRPCRequestHandler):
            def do_POST(self):   # noqa: N802  (http.server's name)
                fault = master.fault
                if fault == "http 500":
                    self.send_error(500, "fake master: internal error")
                elif fault == "closed":
                    self.close_connection = True   # (no answer at all)
                elif fault == "not http":
                    self.wfile.write(b"HELLO THERE\r\n\r\n")
                    self.close_connection = True
                elif fault == "hang":
                    time.sleep(master_watchdog.TIMEOUT + 1.0)
                    self.close_connection = True
                else:
                    super().do_POST()

            def log_message(self, *args):
                pass

        class Server(socketserver.ThreadingMixIn, SimpleXMLRPCServer):
            daemon_threads = True

        self.server = Server(("127.0.0.1", 0), Handler, logRequests=False, allow_none=True)
        self.server.register_instance(self._Api(self))
        self.uri = f"http://127.0.0.1:{self.server.server_address[1]}/"
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    class _Api:
        def __init__(self, master):
            self.master = master

        def _dispatch(self, method, params):
            master = self.master
            with master.lock:
                master.calls.append((method, params[1:]))
            if master.fault == "fault":
                raise RuntimeError("fake master: a Fault")
            if master.fault == "wrong shape":
                return [1, "ok"]
            if master.fault == "error code":
                return [-1, "fake master: no", 0]
            return [1, "", getattr(self, method)(*params[1:])]

        def getPid(self):   # noqa: N802  (the master API's names)
            return self.master.pid

        def hasParam(self, key):   # noqa: N802
            return key == "/run_id" and self.master.run_id is not None \
                or key in self.master.params

        def getParam(self, key):   # noqa: N802
            return self.master.run_id if key == "/run_id" else self.master.params[key]

        def setParam(self, key, value):   # noqa: N802
            self.master.params[key] = value
            return 0

        def registerPublisher(self, topic, data_type, uri):   # noqa: N802
            return []

        def registerSubscriber(self, topic, data_type, uri):   # noqa: N802
            return ["http://127.0.0.1:1/"]

        def registerService(self, service, service_uri, uri):   # noqa: N802
            return 0

    def registrations(self):
        with self.lock:
            return [c for c in self.calls if c[0].startswith("register")]

    def restart(self, same_pid=False):
        """A new master: a new /run_id, and a new pid unless ``same_pid``;
        its parameters and registrations are gone."""
        with self.lock:
            self.pid += 0 if same_pid else 1
            self.run_id = f"run-{self.pid}-{time.monotonic_ns()}"
            self.params = {}
            self.calls = []

    def stop(self):
        self.server.shutdown()
        self.server.server_close()


class Logs:
    def __init__(self, monkeypatch):
        self.warnings, self.infos = [], []
        monkeypatch.setattr(master_watchdog.rospy, "logwarn", self.warnings.append)
        monkeypatch.setattr(master_watchdog.rospy, "loginfo", self.infos.append)


@pytest.fixture
def master():
    fake = FakeMaster()
    yield fake
    fake.stop()


def fake_node(connected):
    return lambda: Registrations(
        "http://127.0.0.1:2/", [["/tf", "tf2_msgs/TFMessage"], ["/rosout", "rosgraph_msgs/Log"]],
        [["/joint_states", "sensor_msgs/JointState"]], [["/node/get_loggers", "rosrpc://x:1"]],
        lambda topic, publishers: connected.append((topic, publishers)))


def watchdog(master, connected, period=0.05):
    return MasterWatchdog({"/robot_description": "<robot/>", "/node": {"print_rate": 2}},
                          master.uri, "/node", period, registrations=fake_node(connected))


def registered_everything(master, connected):
    calls = master.registrations()
    return ({c[0] for c in calls} == {"registerPublisher", "registerSubscriber",
                                      "registerService"}
            and ("/tf", "tf2_msgs/TFMessage", "http://127.0.0.1:2/") in [c[1] for c in calls]
            and master.params == {"/robot_description": "<robot/>", "/node": {"print_rate": 2}}
            and ("/joint_states", ["http://127.0.0.1:1/"]) in connected)


def test_a_restart_is_registered_again(master, monkeypatch):
    Logs(monkeypatch)
    connected = []
    dog = watchdog(master, connected)
    assert dog.check() and not master.registrations()    # the master it started with
    master.restart()
    assert dog.check()
    assert registered_everything(master, connected)
    master.calls.clear()
    assert dog.check() and not master.registrations()    # once per restart


def test_a_restarted_master_with_the_old_pid_is_seen_by_its_run_id(master, monkeypatch):
    Logs(monkeypatch)
    connected = []
    dog = watchdog(master, connected)
    assert dog.check()
    master.restart(same_pid=True)
    assert dog.check()
    assert registered_everything(master, connected)


def test_a_parameter_the_new_master_has_is_left_alone(master, monkeypatch):
    Logs(monkeypatch)
    dog = watchdog(master, [])
    assert dog.check()
    master.restart()
    master.params["/robot_description"] = "<robot name='newer'/>"
    assert dog.check()
    assert master.params["/robot_description"] == "<robot name='newer'/>"


FAULTS = ["http 500", "closed", "not http", "fault", "wrong shape", "error code", "hang"]


@pytest.mark.parametrize("fault", FAULTS)
def test_every_fault_is_logged_once_and_the_watch_goes_on(master, monkeypatch, fault):
    monkeypatch.setattr(master_watchdog, "TIMEOUT", 0.5)   # (a hang: 1.5 s)
    logs = Logs(monkeypatch)
    connected = []
    dog = watchdog(master, connected)
    assert dog.check()
    master.fault = fault
    master.restart()                  # the restart happens while the master misbehaves
    for _ in range(3 if fault != "hang" else 2):
        assert dog.check() is False   # never raises
    assert len(logs.warnings) == 1, logs.warnings
    assert "Traceback" not in logs.warnings[0]
    master.fault = None
    assert dog.check()
    assert registered_everything(master, connected)
    assert any("answers again" in line for line in logs.infos)


def test_a_master_that_is_down_is_logged_once(monkeypatch):
    logs = Logs(monkeypatch)
    fake = FakeMaster()
    uri = fake.uri
    fake.stop()                       # nothing listens there any more
    dog = MasterWatchdog({}, uri, "/node", 0.05, registrations=fake_node([]))
    assert [dog.check() for _ in range(3)] == [False] * 3
    assert len(logs.warnings) == 1 and "ConnectionRefusedError" in logs.warnings[0]


def test_no_reg_manager_is_logged_once_with_its_traceback_and_retried(master, monkeypatch):
    """rospy without a node (or internals that changed): next() finds no
    RegManager. Once rospy has one, the registration goes through."""
    logs = Logs(monkeypatch)
    connected = []
    dog = watchdog(master, connected)
    dog.registrations = master_watchdog.node_registrations   # rospy's own, no node
    assert dog.check()
    master.restart()
    assert dog.check() is False and dog.check() is False
    restarted, *errors = logs.warnings
    assert "the master restarted" in restarted and len(errors) == 1
    assert "RegManager" in errors[0] and "Traceback" in errors[0]
    dog.registrations = fake_node(connected)
    assert dog.check()
    assert registered_everything(master, connected)


def test_the_thread_keeps_watching_through_faults(master, monkeypatch):
    Logs(monkeypatch)
    connected = []
    dog = watchdog(master, connected)
    assert dog.check()   # the master it starts with (a node's is up at its start)
    dog.start()
    end = time.monotonic() + DEADLINE
    for fault in FAULTS[:-1] + [None]:
        master.fault = fault
        master.restart()
        time.sleep(0.2)
    while not registered_everything(master, connected):
        assert time.monotonic() < end, "the watchdog thread stopped watching"
        time.sleep(0.05)

