"""
Test client of the ``escooter_stability`` node, over real DDS (loopback only).

Used by the end-to-end tests ``test_node_*.py``: :func:`start_node` starts the
node as its own process through its console script, :class:`StabilityClient`
is an rclpy participant in a context of its own (no signal handlers) that
talks to it the way ``ros2 param`` and ``ros2 topic`` do: the standard
``rcl_interfaces`` parameter services, the speed topic, every output topic
(transient-local subscriptions, so the latest result is there at once) and
the services. Every wait is on a condition with a deadline and fails with a
message that says what was expected and what was last seen.
"""

import math
import os
import shutil
import subprocess
import sys
import threading
import time

from escooter_stability.ros import contract
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import ParameterValue
from rcl_interfaces.srv import DescribeParameters
from rcl_interfaces.srv import GetParameters
from rcl_interfaces.srv import ListParameters
from rcl_interfaces.srv import SetParameters
from rcl_interfaces.srv import SetParametersAtomically
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64
import yaml

NODE = '/escooter_stability'
#: The node's latched QoS with a history long enough to record every result of a test.
LATCHED = contract.latched_qos(depth=1000)
#: Topics of the node read by the client, with their types (the node's contract).
TOPICS = contract.RESULT_TOPICS


def stability_node_executable():
    """
    Return the path of the ``stability_node`` script under test.

    That is the one next to this Python (the virtualenv's, from
    ``make install``) or else, under ``colcon test`` on a ROS install, the one
    in the package's ``lib/escooter_stability``.
    """
    path = shutil.which('stability_node', path=os.path.dirname(sys.executable))
    if path is None:
        try:
            from ament_index_python.packages import get_package_prefix
            prefix = get_package_prefix('escooter_stability')
        except (ImportError, LookupError, ValueError):
            prefix = None
        if prefix is not None:
            path = shutil.which(
                'stability_node', path=os.path.join(prefix, 'lib', 'escooter_stability'))
    assert path, 'stability_node is not installed next to %s (run make install)' % (
        sys.executable)
    return path


def start_node(start_process, log_path, *ros_args):
    """Start the node process (``--ros-args`` ``ros_args``), output to ``log_path``."""
    command = [stability_node_executable()]
    if ros_args:
        command += ['--ros-args'] + list(ros_args)
    log = open(log_path, 'w')
    process = start_process(command, stdout=log, stderr=subprocess.STDOUT)
    log.close()
    return process


def to_parameter_msg(name, value):
    """Return an ``rcl_interfaces/Parameter`` for a Python value (lists of floats as double[])."""
    if isinstance(value, ParameterValue):
        return ParameterMsg(name=name, value=value)
    if isinstance(value, (list, tuple)) and all(isinstance(v, float) for v in value):
        return Parameter(name, Parameter.Type.DOUBLE_ARRAY, list(value)).to_parameter_msg()
    return Parameter(name, value=value).to_parameter_msg()


def from_parameter_value(value):
    """Return the Python value of an ``rcl_interfaces/ParameterValue``."""
    field = {
        ParameterType.PARAMETER_BOOL: 'bool_value',
        ParameterType.PARAMETER_INTEGER: 'integer_value',
        ParameterType.PARAMETER_DOUBLE: 'double_value',
        ParameterType.PARAMETER_STRING: 'string_value',
        ParameterType.PARAMETER_DOUBLE_ARRAY: 'double_array_value',
        ParameterType.PARAMETER_INTEGER_ARRAY: 'integer_array_value',
        ParameterType.PARAMETER_STRING_ARRAY: 'string_array_value',
        ParameterType.PARAMETER_BOOL_ARRAY: 'bool_array_value',
    }.get(value.type)
    if field is None:
        return None
    result = getattr(value, field)
    return tuple(result) if field.endswith('array_value') else result


#: (numpy array shaped by the layout, [dimension labels]) of an array message.
multiarray = contract.array_of
#: The names of a ``kind:name,name`` dimension label.
label_names = contract.label_names


def diagnostic_values(status):
    """Return the key-values of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in status.values}


class StabilityClient:
    """An rclpy participant of its own that drives and reads the node."""

    def __init__(self, name='stability_test_client', node=NODE):
        """Create the context, the node, its spinning thread and every endpoint."""
        self.target = node
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self._cond = threading.Condition()
        self.messages = {topic: [] for topic in TOPICS}
        self.messages['diagnostics'] = []
        self._subscriptions = []
        for topic, msg_type in TOPICS.items():
            self._subscriptions.append(self.node.create_subscription(
                msg_type, contract.node_topic(node, topic), self._recorder(topic), LATCHED))
        self._subscriptions.append(self.node.create_subscription(
            contract.DIAGNOSTICS_TYPE, contract.DIAGNOSTICS_TOPIC,
            self._recorder('diagnostics'), 100))
        self._services = {
            'set_parameters': (SetParameters, 'set_parameters'),
            'set_parameters_atomically': (SetParametersAtomically,
                                          'set_parameters_atomically'),
            'get_parameters': (GetParameters, 'get_parameters'),
            'describe_parameters': (DescribeParameters, 'describe_parameters'),
            'list_parameters': (ListParameters, 'list_parameters'),
        }
        self._services.update({name: (srv, name) for name, srv in contract.SERVICES.items()})
        self.clients = {key: self.node.create_client(srv, contract.node_topic(node, name))
                        for key, (srv, name) in self._services.items()}
        self._publishers = {}
        self._parameter_client = None
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # shutdown races end the thread quietly
            pass

    def _recorder(self, topic):
        def record(msg):
            with self._cond:
                self.messages[topic].append((time.monotonic(), msg))
                self._cond.notify_all()
        return record

    def close(self):
        """Stop spinning, destroy the node and shut the context down."""
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5)

    # -- waiting -------------------------------------------------------------------------
    def wait_until(self, predicate, timeout, what):
        """Wait until ``predicate()`` is true (checked on every message); fail with ``what``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                result = predicate()
                if result:
                    return result
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise AssertionError('timed out after %.1f s waiting for %s' % (
                        timeout, what() if callable(what) else what))
                self._cond.wait(min(remaining, 0.1))

    def latest(self, topic):
        """Return the latest message on ``topic`` or None."""
        with self._cond:
            return self.messages[topic][-1][1] if self.messages[topic] else None

    def count(self, topic):
        """Return how many messages arrived on ``topic``."""
        with self._cond:
            return len(self.messages[topic])

    def wait_for_message(self, topic, predicate=lambda msg: True, timeout=10.0, after=0):
        """Return the first message on ``topic`` (index >= ``after``) meeting ``predicate``."""
        def find():
            for _, msg in self.messages[topic][after:]:
                if predicate(msg):
                    return (msg,)
            return None

        def what():
            last = self.messages[topic][-1][1] if self.messages[topic] else None
            return 'a matching message on %s/%s (%d received; last: %s)' % (
                self.target, topic, len(self.messages[topic]), _short(last))
        return self.wait_until(find, timeout, what)[0]

    def wait_for_diagnostics(self, predicate, timeout=10.0, after=0):
        """Return the first node DiagnosticStatus (index >= ``after``) meeting ``predicate``."""
        name = contract.status_name(self.target)

        def find():
            for _, msg in self.messages['diagnostics'][after:]:
                for status in msg.status:
                    if status.name == name and predicate(status):
                        return (status,)
            return None

        def what():
            last = None
            for _, msg in self.messages['diagnostics']:
                for status in msg.status:
                    if status.name == name:
                        last = status
            return 'matching diagnostics (last: %r)' % (
                None if last is None else (last.level, last.message,
                                           diagnostic_values(last)),)
        return self.wait_until(find, timeout, what)[0]

    def wait_for_services(self, timeout=30.0):
        """Wait until every service of the node is available."""
        deadline = time.monotonic() + timeout
        for key, client in self.clients.items():
            remaining = max(0.0, deadline - time.monotonic())
            assert client.wait_for_service(timeout_sec=remaining), \
                'service %s/%s not available after %.0f s' % (self.target, key, timeout)

    # -- services ------------------------------------------------------------------------
    def call(self, service, request=None, timeout=30.0):
        """Call ``service`` (a key of ``clients``) and return its response."""
        client = self.clients[service]
        if request is None:
            request = client.srv_type.Request()
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        assert done.wait(timeout), 'no response from %s/%s within %.0f s' % (
            self.target, service, timeout)
        return future.result()

    def call_async(self, service, request=None):
        """Send a request to ``service``; return the rclpy future."""
        client = self.clients[service]
        if request is None:
            request = client.srv_type.Request()
        return client.call_async(request)

    def set_parameters(self, values, timeout=30.0):
        """Set {name: value} through ``set_parameters``; return the list of results."""
        request = SetParameters.Request(
            parameters=[to_parameter_msg(k, v) for k, v in values.items()])
        return self.call('set_parameters', request, timeout).results

    def set_parameter(self, name, value, timeout=30.0):
        """Set one parameter; return its SetParametersResult."""
        return self.set_parameters({name: value}, timeout)[0]

    def set_atomically(self, values, timeout=30.0):
        """Set {name: value} through ``set_parameters_atomically``; return the result."""
        request = SetParametersAtomically.Request(
            parameters=[to_parameter_msg(k, v) for k, v in values.items()])
        return self.call('set_parameters_atomically', request, timeout).result

    def get_parameters(self, names, timeout=30.0):
        """Return {name: Python value} for ``names``."""
        response = self.call('get_parameters', GetParameters.Request(names=list(names)),
                             timeout)
        return {name: from_parameter_value(v) for name, v in zip(names, response.values)}

    def describe(self, names, timeout=30.0):
        """Return {name: ParameterDescriptor}."""
        response = self.call('describe_parameters',
                             DescribeParameters.Request(names=list(names)), timeout)
        return {d.name: d for d in response.descriptors}

    def list_parameters(self, timeout=30.0):
        """Return the names of every parameter of the node."""
        response = self.call('list_parameters', ListParameters.Request(), timeout)
        return list(response.result.names)

    # -- parameter files, as ros2 param dump / load -----------------------------------
    def dump(self, path):
        """
        Write the node's parameters to ``path`` as ``ros2 param dump`` does; return them.

        Jazzy's dump verb: every name from ``list_parameters``, sorted, nested at
        the dots, ``yaml.dump(..., default_flow_style=False)`` (keys sorted).
        """
        names = sorted(self.list_parameters())
        response = self.call('get_parameters', GetParameters.Request(names=names))
        values = {name: parameter_value_to_python(v) for name, v in zip(names, response.values)}
        tree = {}
        for name, value in values.items():
            node = tree
            *groups, leaf = name.split('.')
            for group in groups:
                node = node.setdefault(group, {})
            node[leaf] = value
        with open(path, 'w') as f:
            f.write(yaml.dump({self.target: {'ros__parameters': tree}},
                              default_flow_style=False))
        return values

    def load(self, path, atomic=False, timeout=30.0):
        """
        Load a parameter file as ``ros2 param load`` does; return the results.

        This is the code ``ros2 param load`` runs (Jazzy's ros2param calls
        ``AsyncParameterClient.load_parameter_file``): one ``SetParameters``
        request with the file's parameters in file order, values typed by
        ``rclpy.parameter.get_parameter_value`` (so ``[]`` is a bool array).
        ``atomic``: the same parameters in one ``SetParametersAtomically``.
        """
        if self._parameter_client is None:
            self._parameter_client = AsyncParameterClient(self.node, self.target)
            assert self._parameter_client.wait_for_services(timeout_sec=timeout)
        client = self._parameter_client
        future = (client.load_parameter_file_atomically(path) if atomic
                  else client.load_parameter_file(path))
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        assert done.wait(timeout), 'no answer to loading %s within %.0f s' % (path, timeout)
        response = future.result()
        return [response.result] if atomic else list(response.results)

    # -- speed input ---------------------------------------------------------------------
    def speed_publisher(self, message_type='TwistStamped', topic='/speed', wait=True,
                        qos=10):
        """Return a publisher for speeds (created once per type and topic)."""
        key = (message_type, topic)
        for other in [k for k in self._publishers if k[1] == topic and k != key]:
            # One participant cannot have two types on one topic name.
            self.node.destroy_publisher(self._publishers.pop(other))
        if key not in self._publishers:
            msg_type = {'TwistStamped': TwistStamped, 'Odometry': Odometry,
                        'Float64': Float64}[message_type]
            deadline = time.monotonic() + 5.0
            while True:
                try:
                    self._publishers[key] = self.node.create_publisher(msg_type, topic, qos)
                    break
                except Exception:  # the destroyed writer is released after a spin
                    if time.monotonic() > deadline:
                        raise
                    time.sleep(0.01)
        publisher = self._publishers[key]
        if wait:
            self.wait_until(lambda: publisher.get_subscription_count() > 0, 15.0,
                            'the node to subscribe to %s (%s)' % (topic, message_type))
        return publisher

    @staticmethod
    def speed_message(v, message_type='TwistStamped'):
        """Return a speed message of ``message_type`` carrying ``v``."""
        if message_type == 'TwistStamped':
            msg = TwistStamped()
            msg.twist.linear.x = v
        elif message_type == 'Odometry':
            msg = Odometry()
            msg.twist.twist.linear.x = v
        else:
            msg = Float64(data=v)
        return msg

    def publish_speed(self, v, message_type='TwistStamped', topic='/speed'):
        """Publish one speed message."""
        self.speed_publisher(message_type, topic).publish(
            self.speed_message(v, message_type))

    def drive(self, v, predicate, message_type='TwistStamped', topic='/speed',
              timeout=10.0, topic_out='eigenvalues'):
        """Publish speed ``v`` (again every 0.2 s) until a ``topic_out`` message matches."""
        publisher = self.speed_publisher(message_type, topic)
        deadline = time.monotonic() + timeout
        start = self.count(topic_out)
        while True:
            publisher.publish(self.speed_message(v, message_type))
            try:
                return self.wait_for_message(topic_out, predicate, timeout=0.2, after=start)
            except AssertionError:
                if time.monotonic() > deadline:
                    raise AssertionError(
                        'no %s message matching speed %r within %.0f s (last: %s)' % (
                            topic_out, v, timeout, _short(self.latest(topic_out))))


def _short(msg):
    if msg is None:
        return None
    text = repr(msg)
    return text if len(text) < 400 else text[:400] + '...'


def eigen_pairs(msg):
    """Return (complex eigenvalues, mode names) of an ``~/eigenvalues`` message."""
    data, labels = multiarray(msg)
    return data[:, 0] + 1j * data[:, 1], label_names(labels[0])


def same_eigenvalues(a, b, tol=1e-8):
    """Return whether two eigenvalue sets agree (as multisets), relative ``tol``."""
    a, b = np.asarray(a, dtype=complex), np.asarray(b, dtype=complex)
    if a.shape != b.shape:
        return False
    remaining = list(b)
    for x in a:
        distances = [abs(x - y) for y in remaining]
        i = int(np.argmin(distances))
        if distances[i] > tol * max(1.0, abs(x)):
            return False
        remaining.pop(i)
    return True


def is_close(a, b, tol=1e-9):
    """Return whether floats ``a`` and ``b`` agree to relative ``tol``."""
    return math.isclose(a, b, rel_tol=tol, abs_tol=tol)
