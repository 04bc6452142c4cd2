"""
Settings and fixtures shared by the whole test suite of escooter_stability.

At import, before any test runs, DDS is kept on this host: every process a
test starts inherits ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a
test-only ``ROS_DOMAIN_ID`` (42) unless they are already set (``make test``
sets both).

Fixtures:

* ``ros_probe``: an rclpy participant of its own (own context, no signal
  handlers) to look at the ROS graph, e.g. ``ros_probe.wait_for_node(...)``.
* ``start_process``: start a subprocess that is killed at teardown if the
  test left it running.
* ``packet_guard``: the session-wide capture of DDS packets leaving on a
  non-loopback interface (see ``PacketGuard`` and
  ``test_network_isolation.py``); ``PacketGuard`` itself for a capture of
  one's own.
"""

import os
import select
import socket
import struct
import subprocess
import threading
import time

import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', '42')

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4
DDS_MULTICAST = {'239.255.0.1', 'ff1e::ffff:efff:1'}


class RosProbe:
    """An rclpy node in a context of its own, for looking at the ROS graph."""

    def __init__(self, name='test_probe'):
        """Initialise rclpy in a new context (no signal handlers) and create the node."""
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)

    def node_names(self):
        """Return the fully qualified names of the nodes seen now."""
        return {ns.rstrip('/') + '/' + name
                for name, ns in self.node.get_node_names_and_namespaces()}

    def wait_for_node(self, full_name, timeout=30.0, present=True, process=None):
        """
        Wait until node ``full_name`` is (or, with present=False, is not) seen.

        Return whether it happened within ``timeout`` seconds; give up early
        if ``process`` (a Popen, optional) has exited.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if (full_name in self.node_names()) == present:
                return True
            if process is not None and process.poll() is not None:
                return False
            time.sleep(0.1)
        return False

    def close(self):
        """Destroy the node and shut the context down."""
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


@pytest.fixture
def ros_probe():
    """Yield a RosProbe; it is closed at teardown."""
    probe = RosProbe()
    yield probe
    probe.close()


@pytest.fixture
def start_process():
    """Return a function that starts a subprocess.Popen; leftovers are killed at teardown."""
    processes = []

    def start(*args, **kwargs):
        process = subprocess.Popen(*args, **kwargs)
        processes.append(process)
        return process

    yield start
    for process in processes:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)


def interfaces_up(loopback=False):
    """Return the names of the network interfaces that are up (loopback or not)."""
    names = []
    for _, name in socket.if_nameindex():
        try:
            with open('/sys/class/net/%s/flags' % name) as f:
                flags = int(f.read(), 16)
        except OSError:
            continue
        is_loopback = bool(flags & 0x8)
        if flags & 0x1 and is_loopback == loopback:
            names.append(name)
    return names


def describe_dds_frame(frame, domain_id=None):
    """
    Describe an Ethernet frame if it is DDS/RTPS traffic, else return None.

    DDS traffic: UDP whose payload starts with ``RTPS``, or UDP to the DDS
    discovery multicast group, or to ports 7400-7999 (domain 0) or the port
    range of ``domain_id`` (7400 + 250 * domain_id, 250 ports).
    """
    if len(frame) < 14:
        return None
    ethertype, offset = struct.unpack_from('!H', frame, 12)[0], 14
    if ethertype == 0x8100 and len(frame) >= 18:
        ethertype, offset = struct.unpack_from('!H', frame, 16)[0], 18
    if ethertype == 0x0800 and len(frame) >= offset + 20:
        protocol = frame[offset + 9]
        destination = socket.inet_ntop(socket.AF_INET, frame[offset + 16:offset + 20])
        udp = offset + (frame[offset] & 0x0F) * 4
    elif ethertype == 0x86DD and len(frame) >= offset + 40:
        protocol = frame[offset + 6]
        destination = socket.inet_ntop(socket.AF_INET6, frame[offset + 24:offset + 40])
        udp = offset + 40
    else:
        return None
    if protocol != 17 or len(frame) < udp + 8:
        return None
    port = struct.unpack_from('!H', frame, udp + 2)[0]
    rtps = frame[udp + 8:udp + 12] == b'RTPS'
    domain_ports = range(0)
    if domain_id is not None:
        domain_ports = range(7400 + 250 * domain_id, 7400 + 250 * (domain_id + 1))
    if rtps or destination in DDS_MULTICAST or 7400 <= port <= 7999 or port in domain_ports:
        return 'UDP to %s port %d%s' % (destination, port, ' (RTPS)' if rtps else '')
    return None


class PacketGuard:
    """
    Record the outgoing DDS packets on some network interfaces, in a thread.

    Uses AF_PACKET raw sockets, so it needs root (CAP_NET_RAW): ``start``
    returns False and sets ``error`` when that is not permitted.
    """

    def __init__(self, interfaces, domain_id=None):
        """Watch ``interfaces`` (names) for DDS traffic of ``domain_id`` or any RTPS."""
        self.interfaces = list(interfaces)
        self.domain_id = domain_id
        # Outgoing DDS packets only: (interface, description, seconds since start).
        self.packets = []
        self.frames_seen = 0
        self.error = None
        self.started_at = self.stopped_at = None
        self._stop = threading.Event()
        self._thread = None
        self._sockets = []

    def start(self):
        """Open the sockets and start capturing; return whether it works."""
        try:
            for name in self.interfaces:
                sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
                sock.bind((name, 0))
                self._sockets.append(sock)
        except (PermissionError, OSError) as e:
            self.error = 'cannot open an AF_PACKET socket (%s); root is needed' % e
            self._close()
            return False
        self.started_at = time.monotonic()
        self._thread = threading.Thread(target=self._run, name='packet-guard', daemon=True)
        self._thread.start()
        return True

    def _run(self):
        while not self._stop.is_set():
            readable, _, _ = select.select(self._sockets, [], [], 0.1)
            for sock in readable:
                frame, address = sock.recvfrom(65535)
                self.frames_seen += 1
                if address[2] != PACKET_OUTGOING:
                    continue
                description = describe_dds_frame(frame, self.domain_id)
                if description is not None:
                    self.packets.append(
                        (address[0], description, round(time.monotonic() - self.started_at, 1)))

    def stop(self):
        """Stop capturing (reading what is still queued) and close the sockets."""
        if self._thread is not None:
            time.sleep(0.3)
            self._stop.set()
            self._thread.join(timeout=5)
            self._thread = None
            self.stopped_at = time.monotonic()
        self._close()

    def _close(self):
        for sock in self._sockets:
            sock.close()
        self._sockets = []


_PACKET_GUARD = pytest.StashKey()


@pytest.fixture(scope='session', autouse=True)
def packet_guard(request):
    """Watch all non-loopback interfaces that are up, for the whole session."""
    guard = PacketGuard(interfaces_up(), int(os.environ['ROS_DOMAIN_ID']))
    if guard.interfaces:
        guard.start()
    request.config.stash[_PACKET_GUARD] = guard
    yield guard
    guard.stop()


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """Say what the session-wide packet guard saw."""
    guard = config.stash.get(_PACKET_GUARD, None)
    if guard is None:
        return
    if not guard.interfaces:
        line = 'no non-loopback interface is up'
    elif guard.error:
        line = guard.error
    else:
        line = 'watched %s for %.0f s: %d frames, %d DDS packets left' % (
            ', '.join(guard.interfaces), (guard.stopped_at or time.monotonic()) -
            guard.started_at, guard.frames_seen, len(guard.packets))
    terminalreporter.write_line('packet guard: ' + line)


def pytest_collection_modifyitems(config, items):
    """Run the tests marked ``run_last`` (the session packet check) after all others."""
    items.sort(key=lambda item: item.get_closest_marker('run_last') is not None)
