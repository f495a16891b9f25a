"""Tell a running RViz to load a configuration file: a child program of
``dq-fk render`` (``python -m dq_fk.ros.rviz_load_config SERVICE PATH``),
so that the render room itself never imports rospy.

RViz 1.14 offers ``/rviz/load_config_discarding_changes`` of type
``rviz/SendFilePath`` (request ``std_msgs/String path``, response ``bool
success``). Debian 12's rviz package installs no Python module for that
type, so ``rosservice call`` cannot load it ("Unable to load type") and
``rospy.ServiceProxy`` has no class to take; the type is declared here from
its definition (genpy builds the request and response classes) and rospy
makes the call. Exit status 0 when RViz answers ``success: true``;
otherwise one line on stderr and exit status 1.
"""

import hashlib
import sys

SERVICE_TYPE = "rviz/SendFilePath"
REQUEST_FIELDS = "std_msgs/String path"
RESPONSE_FIELDS = "bool success"
# genpy.dynamic takes a message's text with the text of each type it uses.
_STRING_DEFINITION = "=" * 80 + "\nMSG: std_msgs/String\nstring data\n"


def send_file_path_type():
    """A service class for ``rviz/SendFilePath`` that rospy can call."""
    import genpy.dynamic
    from std_msgs.msg import String

    request = genpy.dynamic.generate_dynamic(
        SERVICE_TYPE + "Request",
        REQUEST_FIELDS + "\n" + _STRING_DEFINITION)[SERVICE_TYPE + "Request"]
    response = genpy.dynamic.generate_dynamic(
        SERVICE_TYPE + "Response", RESPONSE_FIELDS + "\n")[SERVICE_TYPE + "Response"]

    class SendFilePath:
        _type = SERVICE_TYPE
        # genmsg's service checksum: MD5 of the request's and the response's
        # checksum texts, where a field of a message type is "<its md5> <name>".
        _md5sum = hashlib.md5((f"{String._md5sum} path" + RESPONSE_FIELDS)
                              .encode()).hexdigest()
        _request_class = request
        _response_class = response

    return SendFilePath, String


def load(service, path, timeout):
    """True when RViz loaded ``path``; rospy's exceptions pass through."""
    import rospy

    service_type, string = send_file_path_type()
    rospy.wait_for_service(service, timeout=timeout)
    answer = rospy.ServiceProxy(service, service_type)(path=string(data=path))
    return bool(answer.success)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 3):
        print("usage: python -m dq_fk.ros.rviz_load_config SERVICE PATH [TIMEOUT]",
              file=sys.stderr)
        return 2
    service, path = argv[:2]
    timeout = float(argv[2]) if len(argv) == 3 else 20.0
    try:
        loaded = load(service, path, timeout)
    except Exception as error:        # any failure of the call is one line
        print(f"{service}: {type(error).__name__}: "
              f"{' '.join(str(error).split())}", file=sys.stderr)
        return 1
    if not loaded:
        print(f"{service}: RViz answered success: false for {path}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
