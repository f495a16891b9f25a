"""A free TCP port on the loopback address, for a ROS master of one's own."""

import socket


def free_port(port=0):
    """``port`` on 127.0.0.1 if it is free (any free one if 0).

    OSError (with ``strerror``) if it is taken. The port is free when this
    returns; whoever binds it next races other programs, so a caller that
    starts a server on it checks that the server is its own.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", port))
        return probe.getsockname()[1]
