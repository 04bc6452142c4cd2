"""
Benchmark of the ``escooter_stability`` node over loopback DDS (not a test).

Three processes: the node (its ``stability_node`` console script), a speed
publisher (this script with ``--publisher``, a child process) and the
receiver (this process). It measures

* the latency from a speed message (``geometry_msgs/TwistStamped`` on
  ``/speed``) to the matching ``~/eigenvalues`` message at 100 Hz input:
  median, p99, max, in rounds: each round runs the relay (below) and the node
  with speeds of their own, the order swapped every round, so that a change
  of the machine's load affects both alike; every round's medians and ratio
  are printed, and the ratio over all rounds (the median of every node latency
  over that of every relay latency), the best-of ratio (the smallest round
  median of each) and the load average. A reply is matched to its speed by
  content (:class:`EigenvalueMatcher`: the eigenvalue set each sent speed must
  give, computed in-process), so a missing answer cannot shift the pairing.
  Each round also prints what the node read, answered and superseded (from the
  counters of its diagnostics, before and after the run: a speed missing from
  the answers was either never read, superseded by a newer one queued behind it,
  or answered and lost on its way) and the CPU share of the relay and the node
  during their runs (from /proc);
  The receiver subscribes to every result topic and ``/diagnostics`` as a real
  client (the monitor) does, so the node really sends what it publishes after
  ``~/eigenvalues``; ``--answer-only-receiver`` also measures each round with
  a receiver of ``~/eigenvalues`` and ``~/stable_speed_ranges`` only, as this
  benchmark had it before;
* at 1 kHz and 5 kHz input, where the node coalesces (answers the newest
  speed, supersedes the ones that arrived while it was busy): the age of each
  published result, from the publish of the speed it answers to its arrival
  (p99), the answers per second and whether any answer came out of order;
* the latency from an accepted parameter update (the standard
  ``set_parameters`` service, as ``ros2 param set`` calls it) to the new
  ``~/stable_speed_ranges``, and the service round trip;
* the baseline, measured in the same run: a bare rclpy relay process that
  answers each speed with a ``Float64MultiArray`` of the same size and QoS as
  ``~/eigenvalues`` and does nothing else. The node's latency is reported as a
  ratio to it, which is what the model and analysis add to rclpy and DDS.

Timestamps are CLOCK_MONOTONIC in every process (one clock on one machine).
Targets (issue 8): at 100 Hz a median <= 1.2x the relay's and a p99 < 5 ms;
at 1 kHz and 5 kHz a p99 age of the newest result < 10 ms with >= 200
answers/s.

Usage::

    .venv/bin/python benchmarks/bench_node.py [--rounds 5] [--count-100 600]
        [--count-1k 5000] [--count-5k 10000] [--answer-only-receiver]
    make bench

DDS stays on this host: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a domain id
of its own (73) unless the environment already sets them.
"""

import argparse
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np

# Before rclpy is imported (it is imported where it is used) and inherited by
# the node and publisher processes.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', '73')

NODE = '/escooter_stability'
ALPHA = 0.1


def speeds_for(count, offset):
    """
    Return ``count`` distinct speeds in 1-9.9 m/s, starting at index ``offset``.

    Any two of the first :data:`DISTINCT_SPEEDS` indices are at least 0.0003 m/s apart, so their
    eigenvalues differ by far more than the matching tolerance.
    """
    k = np.arange(offset, offset + count)
    return 1.0 + (k % 8900) * 0.001 + (k // 8900 % 3) * 0.0003


#: How many indices :func:`speeds_for` keeps distinct.
DISTINCT_SPEEDS = 3 * 8900


class EigenvalueMatcher:
    """
    Finds the speed an ``~/eigenvalues`` message answers, from its content alone.

    The receiver computes the eigenvalues each sent speed must give (analysis
    API, in-process, the model the node was started with). A message is matched
    to the sent speed whose eigenvalues equal its own as a set (order-free: the
    largest distance from any eigenvalue of one to the nearest of the other,
    both ways) within :attr:`TOLERANCE`. The candidates are found first by the
    sum of the real parts, which is tr J(v), a quadratic in v (eq. of J(v) =
    J0 + v J1 + v^2 J2) that grows monotonically over the sent speeds, so this
    amounts to solving for v. The speeds are at least 0.0003 m/s apart, so the
    match is unique; a second candidate within the tolerance counts as
    ambiguous and is not matched.
    """

    #: Largest distance (1/s) between a message's eigenvalues and the expected ones.
    TOLERANCE = 1e-9

    def __init__(self, model, speeds):
        """Compute the expected eigenvalues of every speed in ``speeds``."""
        from escooter_stability import analysis
        rows = [np.asarray(analysis.eigenvalues(model, float(v)).eigenvalues,
                           dtype=np.complex128) for v in speeds]
        self.expected = np.array(rows)
        self.sums = self.expected.real.sum(axis=1)
        self.order = np.argsort(self.sums)
        self.sorted_sums = self.sums[self.order]
        self.ambiguous = 0
        self.worst = 0.0  # the largest distance of an accepted match

    def match(self, data):
        """Return the index of the speed that ``data`` (re, im pairs) answers, or None."""
        values = np.asarray(data, dtype=float)
        z = values[0::2] + 1j * values[1::2]
        if z.shape[0] != self.expected.shape[1]:
            return None
        s = z.real.sum()
        window = self.TOLERANCE * z.shape[0]
        lo = np.searchsorted(self.sorted_sums, s - window, side='left')
        hi = np.searchsorted(self.sorted_sums, s + window, side='right')
        candidates = self.order[lo:hi]
        if candidates.size == 0:
            return None
        d = np.abs(self.expected[candidates][:, :, None] - z[None, None, :])
        distance = np.maximum(d.min(axis=1).max(axis=1), d.min(axis=2).max(axis=1))
        good = candidates[distance <= self.TOLERANCE]
        if good.size != 1:
            self.ambiguous += good.size > 1
            return None
        self.worst = max(self.worst, float(distance[distance <= self.TOLERANCE][0]))
        return int(good[0])


# -- the publisher process --------------------------------------------------------------
def run_publisher(rate, count, offset, topic='/speed'):
    """Publish ``count`` speeds at ``rate`` Hz on ``topic``; print the send times."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from rclpy.qos import QoSProfile
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('bench_speed_publisher')
    publisher = node.create_publisher(TwistStamped, topic, QoSProfile(depth=1000))
    deadline = time.monotonic() + 20
    while publisher.get_subscription_count() == 0:
        assert time.monotonic() < deadline, 'nobody subscribes to %s' % topic
        time.sleep(0.01)
    time.sleep(0.5)  # let discovery settle both ways
    speeds = speeds_for(count, offset)
    msg = TwistStamped()
    sent = []
    period = 1.0 / rate
    start = time.monotonic() + 0.05
    for i, v in enumerate(speeds):
        target = start + i * period
        while True:
            remaining = target - time.monotonic()
            if remaining <= 0:
                break
            if remaining > 0.0003:
                time.sleep(remaining - 0.0002)
        msg.twist.linear.x = float(v)
        now = time.monotonic()
        publisher.publish(msg)
        sent.append(now)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()
    json.dump({'sent': sent}, sys.stdout)


# -- the baseline relay process ---------------------------------------------------------
RELAY_IN, RELAY_OUT = '/bench_relay/speed', '/bench_relay/eigenvalues'


def run_relay():
    """Answer each speed with a message shaped like ``~/eigenvalues``; nothing else."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from rclpy.qos import DurabilityPolicy
    from rclpy.qos import HistoryPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from std_msgs.msg import Float64MultiArray
    from std_msgs.msg import MultiArrayDimension

    rclpy.init()
    node = rclpy.create_node('bench_relay')
    out = node.create_publisher(Float64MultiArray, RELAY_OUT, QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='mode:' + ','.join(['weave'] * 14),
                                          size=14, stride=28),
                      MultiArrayDimension(label='part:re,im', size=2, stride=2)]
    data = [0.0] * 28

    def on_speed(speed):
        data[0] = speed.twist.linear.x
        msg.data = data
        out.publish(msg)

    node.create_subscription(TwistStamped, RELAY_IN, on_speed, QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=100,
        reliability=ReliabilityPolicy.BEST_EFFORT))
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


# -- the receiver (this process) --------------------------------------------------------
class Receiver:
    """
    Records ``~/eigenvalues``, ``~/stable_speed_ranges`` and the relay's replies.

    ``every_topic``: subscribe also to the node's other results and
    ``/diagnostics``, as a real client (the monitor, the test client) does; else
    only to the two above, as this benchmark did before (see
    ``--answer-only-receiver``).
    """

    def __init__(self, every_topic=True):
        """Create the context, the node and its subscriptions; spin in a thread."""
        import rclpy
        from rcl_interfaces.srv import SetParameters
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy
        from rclpy.qos import QoSProfile
        from rclpy.qos import ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from std_msgs.msg import Float64MultiArray

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('bench_receiver', context=self.context)
        qos = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.eigen = []
        self.relay = []
        self.ranges = []
        self.lock = threading.Lock()
        self.node.create_subscription(Float64MultiArray, NODE + '/eigenvalues',
                                      self._on_eigen, qos)
        self.node.create_subscription(Float64MultiArray, NODE + '/stable_speed_ranges',
                                      self._on_ranges, qos)
        self.node.create_subscription(Float64MultiArray, RELAY_OUT, self._on_relay, qos)
        # Like a real client (the monitor, the test client), subscribe to every result
        # and the diagnostics too: the node then really sends them after ~/eigenvalues.
        from escooter_stability.ros import contract
        self.other = 0
        self.counters = (-1.0, None)  # (arrival, the node's diagnostics counters)
        self.pids = {}  # {'node' or 'relay': process id}, for their CPU times
        self.status_name = contract.status_name(NODE.lstrip('/'))
        for name, msg_type in contract.RESULT_TOPICS.items():
            if every_topic and name not in ('eigenvalues', 'stable_speed_ranges'):
                self.node.create_subscription(msg_type, contract.node_topic(NODE, name),
                                              self._on_other, qos)
        if every_topic:
            self.node.create_subscription(
                contract.DIAGNOSTICS_TYPE, contract.DIAGNOSTICS_TOPIC, self._on_diagnostics,
                contract.DIAGNOSTICS_DEPTH)
        self.set_client = self.node.create_client(SetParameters, NODE + '/set_parameters')
        from std_srvs.srv import Trigger
        self.sweep_client = self.node.create_client(Trigger, NODE + '/sweep')
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _on_eigen(self, msg):
        now = time.monotonic()
        with self.lock:
            self.eigen.append((now, msg.data))

    def _on_other(self, msg):
        with self.lock:
            self.other += 1

    def _on_diagnostics(self, msg):
        now = time.monotonic()
        for status in msg.status:
            if status.name == self.status_name:
                counts = {kv.key: kv.value for kv in status.values}
                with self.lock:
                    self.other += 1
                    self.counters = (now, counts)

    def fresh_counters(self, after, timeout=3.0):
        """
        Return the node's counters from diagnostics that arrived after ``after``, or None.

        {counter: int} of :data:`~escooter_stability.ros.core.status.COUNTERS`; None
        for a receiver without the diagnostics or when none came within ``timeout`` s
        (the node publishes them once a second and on every change).
        """
        from escooter_stability.ros.core.status import COUNTERS
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                arrived, counts = self.counters
            if arrived > after:
                return {key: int(counts[key]) for key in COUNTERS}
            time.sleep(0.02)
        return None

    def _on_relay(self, msg):
        now = time.monotonic()
        with self.lock:
            self.relay.append((now, msg.data))

    def _on_ranges(self, msg):
        now = time.monotonic()
        with self.lock:
            self.ranges.append((now, list(msg.data)))

    def set_parameter(self, name, value):
        """Set one double parameter; return (send time, response time, result)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        request = SetParameters.Request(
            parameters=[Parameter(name, value=float(value)).to_parameter_msg()])
        done = threading.Event()
        sent = time.monotonic()
        future = self.set_client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        assert done.wait(10), 'no answer from set_parameters'
        return sent, time.monotonic(), future.result().results[0]

    def sweep(self):
        """Call ``~/sweep``; return (seconds, response)."""
        from std_srvs.srv import Trigger
        done = threading.Event()
        sent = time.monotonic()
        future = self.sweep_client.call_async(Trigger.Request())
        future.add_done_callback(lambda _: done.set())
        assert done.wait(120), 'no answer from ~/sweep'
        return time.monotonic() - sent, future.result()

    def close(self):
        """Shut the receiver down."""
        self.executor.shutdown(timeout_sec=2)
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def wait_until(predicate, timeout, what):
    """Wait for ``predicate()``; raise with ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError('timed out waiting for ' + what)
        time.sleep(0.01)


def latency_run(receiver, model, rate, count, offset, relay=False):
    """
    Publish ``count`` speeds at ``rate`` Hz; return the latency statistics.

    ``relay``: measure the baseline relay instead of the node (replies carry the
    speed itself). The node's replies are matched by :class:`EigenvalueMatcher`.
    """
    speeds = speeds_for(count, offset)
    if relay:
        index = {float(v): k for k, v in enumerate(speeds)}
        matcher = None
    else:
        matcher = EigenvalueMatcher(model, speeds)
    replies = receiver.relay if relay else receiver.eigen
    counters = None if relay else receiver.fresh_counters(time.monotonic())
    with receiver.lock:
        first = len(replies)
    load = os.getloadavg()[0]
    pid = receiver.pids.get('relay' if relay else 'node')
    cpu = cpu_seconds(pid), cpu_seconds(os.getpid()), time.monotonic()
    publisher = subprocess.run(
        [sys.executable, os.path.abspath(__file__), '--publisher', str(rate), str(count),
         str(offset), RELAY_IN if relay else '/speed'],
        capture_output=True, text=True, timeout=count / rate + 60)
    if publisher.returncode != 0:
        raise RuntimeError('publisher failed:\n' + publisher.stderr)
    sent = json.loads(publisher.stdout)['sent']
    # Wait for the stragglers (at most 2 s of silence).
    last = -1
    while True:
        time.sleep(0.5)
        with receiver.lock:
            n = len(replies)
        if n == last:
            break
        last = n
    cpu = [(cpu_seconds(p) - c) / (time.monotonic() - cpu[2])
           for p, c in ((pid, cpu[0]), (os.getpid(), cpu[1]))]
    with receiver.lock:
        received = replies[first:]
    node_counts = {}
    if counters is not None:
        after = receiver.fresh_counters(time.monotonic())
        if after is not None:
            delta = {key: after[key] - counters[key] for key in after}
            node_counts = {
                'node_read': delta['speed_messages'],
                'node_superseded': delta['speeds_superseded'],
                'node_dropped': sum(v for key, v in delta.items() if key.startswith('dropped')),
            }
    latencies = {}
    unknown = 0
    order = []
    for t, data in received:
        k = index.get(float(data[0])) if relay else matcher.match(data)
        if k is None:
            unknown += 1
        elif k not in latencies:
            latencies[k] = t - sent[k]
            order.append(k)
    values = np.array(sorted(latencies.values())) * 1e3
    duration = sent[-1] - sent[0] if len(sent) > 1 else float('nan')
    return {
        'rate_hz': rate, 'sent': len(sent), 'answered': len(latencies),
        'answers_per_s': len(latencies) / duration,
        'out_of_order': int(sum(1 for a, b in zip(order, order[1:]) if b < a)),
        'drops': len(sent) - len(latencies), 'unmatched_replies': unknown,
        'ambiguous_replies': 0 if relay else matcher.ambiguous,
        'worst_match_distance': 0.0 if relay else matcher.worst,
        'median_ms': float(np.median(values)) if values.size else float('nan'),
        'p99_ms': float(np.percentile(values, 99)) if values.size else float('nan'),
        'max_ms': float(values.max()) if values.size else float('nan'),
        'load_average': (load, os.getloadavg()[0]),
        'replies': len(received),
        # speeds the publisher sent less than half a period after the one before
        # (it was late and caught up): the node answers the newest of such a pair
        'close_pairs': int(np.sum(np.diff(sent) < 0.5 / rate)),
        'cpu_share': cpu[0], 'receiver_cpu_share': cpu[1],
        'latencies_ms': values,
        **node_counts,
    }


def cpu_seconds(pid):
    """Return the CPU time (user + system, s) of process ``pid`` so far; nan without one."""
    if pid is None:
        return float('nan')
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def during_sweeps_run(receiver, model, rate, count, offset, step):
    """Like :func:`latency_run`, while ``~/sweep`` runs back to back with ``step``."""
    sent, answered, result = receiver.set_parameter('sweep.step', step)
    assert result.successful, result.reason
    stop = threading.Event()
    sweeps = []

    def sweep_loop():
        while not stop.is_set():
            seconds, response = receiver.sweep()
            assert response.success, response.message
            sweeps.append(seconds)

    thread = threading.Thread(target=sweep_loop, daemon=True)
    thread.start()
    try:
        report = latency_run(receiver, model, rate, count, offset)
    finally:
        stop.set()
        thread.join(timeout=120)
        receiver.set_parameter('sweep.step', 0.01)
    report['sweeps'] = len(sweeps)
    report['sweep_points'] = int(round(10.0 / step)) + 1
    report['sweep_median_s'] = float(np.median(sweeps)) if sweeps else float('nan')
    return report


def parameter_run(receiver, repeats):
    """Return latency stats from accepted set_parameters to the new ranges message."""
    to_ranges, round_trip = [], []
    for i in range(repeats):
        alpha = 0.1 + 0.002 * (i % 50) if i % 2 == 0 else 1.0
        with receiver.lock:
            before = len(receiver.ranges)
        sent, answered, result = receiver.set_parameter('handlebar.inertia_scale', alpha)
        assert result.successful, result.reason
        wait_until(lambda: len(receiver.ranges) > before, 10, 'new stable ranges')
        with receiver.lock:
            arrived = receiver.ranges[before][0]
        to_ranges.append((arrived - sent) * 1e3)
        round_trip.append((answered - sent) * 1e3)
    return {
        'updates': repeats,
        'to_ranges_median_ms': float(np.median(to_ranges)),
        'to_ranges_p99_ms': float(np.percentile(to_ranges, 99)),
        'to_ranges_max_ms': float(np.max(to_ranges)),
        'service_round_trip_median_ms': float(np.median(round_trip)),
    }


def hundred_hz_rounds(receiver_for, model, rounds, count, receivers):
    """
    Measure at 100 Hz, alternating the relay and the node, ``rounds`` times.

    Each round runs the relay and the node with ``count`` speeds each (the
    order swapped every round, so a drift of the machine's load affects both
    alike), for each receiver kind of ``receivers`` ('every topic' and/or
    'answer only'); ``receiver_for(kind)`` returns a receiver of that kind. A
    round's speeds are its own (no stale latched reply can match).
    Return [{kind: {'relay': report, 'node': report}}] per round.
    """
    result = []
    for i in range(rounds):
        this_round = {}
        for j, kind in enumerate(receivers):
            receiver = receiver_for(kind)
            offset = (i * len(receivers) + j) * count
            order = ('relay', 'node') if i % 2 == 0 else ('node', 'relay')
            this_round[kind] = {which: latency_run(receiver, model, 100.0, count, offset,
                                                   relay=which == 'relay')
                                for which in order}
        result.append(this_round)
    return result


def summarise_rounds(rounds, kind):
    """
    Return the 100 Hz figures of receiver ``kind`` over every round.

    ``pooled``: median of every latency of the node over every latency of the
    relay; ``best``: the smallest round median of the node over the smallest of
    the relay; ``median_of_rounds``: the median of the rounds' ratios.
    """
    relay = [r[kind]['relay'] for r in rounds]
    node = [r[kind]['node'] for r in rounds]
    pooled_relay = np.concatenate([r['latencies_ms'] for r in relay])
    pooled_node = np.concatenate([r['latencies_ms'] for r in node])
    ratios = [n['median_ms'] / b['median_ms'] for n, b in zip(node, relay)]
    return {
        'rounds': [{'relay_median_ms': b['median_ms'], 'node_median_ms': n['median_ms'],
                    'ratio': q, 'relay_p99_ms': b['p99_ms'], 'node_p99_ms': n['p99_ms'],
                    'node_answered': n['answered'], 'relay_answered': b['answered'],
                    'sent': n['sent'], 'node_unmatched': n['unmatched_replies'],
                    'node_ambiguous': n['ambiguous_replies'],
                    'load_average': b['load_average'] + n['load_average'],
                    'relay_replies': b['replies'], 'node_replies': n['replies'],
                    'node_close_pairs': n['close_pairs'],
                    'node_read': n.get('node_read'),
                    'node_superseded': n.get('node_superseded'),
                    'node_dropped': n.get('node_dropped'),
                    'relay_cpu': b['cpu_share'], 'node_cpu': n['cpu_share']}
                   for b, n, q in zip(relay, node, ratios)],
        'relay_median_ms': float(np.median(pooled_relay)),
        'node_median_ms': float(np.median(pooled_node)),
        'relay_p99_ms': float(np.percentile(pooled_relay, 99)),
        'node_p99_ms': float(np.percentile(pooled_node, 99)),
        'pooled_ratio': float(np.median(pooled_node) / np.median(pooled_relay)),
        'best_ratio': min(n['median_ms'] for n in node) / min(b['median_ms'] for b in relay),
        'median_of_rounds_ratio': float(np.median(ratios)),
        'node_unmatched': sum(n['unmatched_replies'] for n in node),
        'node_ambiguous': sum(n['ambiguous_replies'] for n in node),
        'worst_match_distance': max(n['worst_match_distance'] for n in node),
    }


KINDS = {'every': 'every topic (like the monitor)',
         'answer': 'only ~/eigenvalues and ~/stable_speed_ranges (the old bench)'}


def main(argv=None):
    """Run the benchmark and print its report."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rounds', type=int, default=5,
                        help='100 Hz rounds, each a relay run and a node run (default 5)')
    parser.add_argument('--count-100', type=int, default=600,
                        help='speed messages per 100 Hz run (default 600: 6 s)')
    parser.add_argument('--count-1k', type=int, default=5000,
                        help='speed messages at 1 kHz (default 5000: 5 s; 0 skips)')
    parser.add_argument('--count-5k', type=int, default=10000,
                        help='speed messages at 5 kHz (default 10000: 2 s; 0 skips)')
    parser.add_argument('--count-sweeps', type=int, default=500,
                        help='speed messages at 100 Hz while 20001-speed sweeps run back to '
                        'back (default 500: 5 s; 0 skips)')
    parser.add_argument('--updates', type=int, default=50,
                        help='parameter updates (default 50; 0 skips)')
    parser.add_argument('--answer-only-receiver', action='store_true',
                        help='also measure every 100 Hz round with a receiver of '
                        '~/eigenvalues and ~/stable_speed_ranges only (as this benchmark '
                        'had until the receiver took every topic): shows what the other '
                        'results cost a client')
    parser.add_argument('--json', action='store_true', help='print JSON only')
    parser.add_argument('--publisher', nargs=4,
                        metavar=('RATE', 'COUNT', 'OFFSET', 'TOPIC'), help=argparse.SUPPRESS)
    parser.add_argument('--relay', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.publisher:
        rate, count, offset, topic = args.publisher
        run_publisher(float(rate), int(count), int(offset), topic)
        return 0
    if args.relay:
        run_relay()
        return 0
    kinds = ('every', 'answer') if args.answer_only_receiver else ('every',)
    base = args.rounds * len(kinds) * args.count_100
    offsets = np.cumsum([base, args.count_1k, args.count_5k, args.count_sweeps])
    if offsets[-1] > DISTINCT_SPEEDS:
        parser.error('at most %d speeds in all (rounds x count-100 x receivers + the '
                     'others)' % DISTINCT_SPEEDS)

    from escooter_stability.model import LinearizedModel
    from escooter_stability.parameters import ScooterParameters
    executable = shutil.which('stability_node', path=os.path.dirname(sys.executable))
    if executable is None:
        print('stability_node not found next to %s; run make install' % sys.executable,
              file=sys.stderr)
        return 1
    node = subprocess.Popen(
        [executable, '--ros-args', '-p', 'handlebar.inertia_scale:=%g' % ALPHA,
         '--log-level', 'warn'],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    relay = subprocess.Popen([sys.executable, os.path.abspath(__file__), '--relay'],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    current = {}

    def receiver_for(kind):
        # One receiver at a time: a client of every topic makes the node send them all.
        if kind not in current:
            for old in current.values():
                old.close()
            current.clear()
            receiver = current[kind] = Receiver(every_topic=kind == 'every')
            receiver.pids.update(node=node.pid, relay=relay.pid)
            wait_until(lambda: receiver.set_client.service_is_ready(), 30, 'the node')
            wait_until(lambda: len(receiver.ranges) > 0, 30, 'the latched stable ranges')
        return current[kind]

    try:
        receiver_for('every')
        model = LinearizedModel(ScooterParameters(handlebar_inertia_scale=ALPHA))
        report = {
            'machine': '%s, %d CPUs, Python %s' % (
                platform.processor() or platform.machine(), os.cpu_count(),
                platform.python_version()),
            'domain_id': os.environ['ROS_DOMAIN_ID'],
            'load_average_at_start': os.getloadavg(),
        }
        rounds = hundred_hz_rounds(receiver_for, model, args.rounds, args.count_100, kinds)
        report['hz100'] = {kind: summarise_rounds(rounds, kind) for kind in kinds}
        receiver = receiver_for('every')
        for rate, count, offset in ((1000.0, args.count_1k, offsets[0]),
                                    (5000.0, args.count_5k, offsets[1])):
            if count:
                name = '%dhz' % rate if rate < 1000 else '%dkhz' % (rate // 1000)
                report['baseline_' + name] = latency_run(receiver, model, rate, count,
                                                         int(offset), relay=True)
                report['speed_' + name] = latency_run(receiver, model, rate, count,
                                                      int(offset))
        if args.count_sweeps:
            report['speed_100hz_during_sweeps'] = during_sweeps_run(
                receiver, model, 100.0, args.count_sweeps, int(offsets[2]), 0.0005)
        if args.updates:
            report['parameter_update'] = parameter_run(receiver, args.updates)
        report['load_average_at_end'] = os.getloadavg()
    finally:
        for receiver in current.values():
            receiver.close()
        for process in (relay, node):
            process.send_signal(signal.SIGINT)
        try:
            code = node.wait(timeout=10)
        except subprocess.TimeoutExpired:
            node.kill()
            code = node.wait()
        try:
            relay.wait(timeout=10)
        except subprocess.TimeoutExpired:
            relay.kill()
    report['node_exit_code'] = code
    for value in report.values():
        if isinstance(value, dict):
            value.pop('latencies_ms', None)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print_report(report, kinds)
    return 0


def print_report(report, kinds):
    """Print the report of :func:`main` as text."""
    print('escooter_stability node benchmark (%s; ROS_DOMAIN_ID=%s, loopback; load average '
          '%.1f at the start, %.1f at the end)' % (
              report['machine'], report['domain_id'], report['load_average_at_start'][0],
              report['load_average_at_end'][0]))
    for kind in kinds:
        h = report['hz100'][kind]
        print('  speed -> matching ~/eigenvalues at 100 Hz, receiver of %s; the relay and '
              'the node alternate, %d rounds:' % (KINDS[kind], len(h['rounds'])))
        for i, r in enumerate(h['rounds']):
            print('    round %d: relay median %.3f ms, node median %.3f ms, ratio %.2f '
                  '(p99 relay %.2f ms, node %.2f ms; %d and %d of %d answered, %d node '
                  'replies unmatched; load %.1f)' % (
                      i + 1, r['relay_median_ms'], r['node_median_ms'], r['ratio'],
                      r['relay_p99_ms'], r['node_p99_ms'], r['relay_answered'],
                      r['node_answered'], r['sent'], r['node_unmatched'],
                      max(r['load_average'])))
            if r['node_read'] is not None:
                print('             the node read %d speeds, answered %d (superseded %d, '
                      'dropped %d; %d speeds were sent < 5 ms after the one before); %d '
                      'replies reached the receiver; CPU: relay %.0f %%, node %.0f %% of one '
                      'core' % (
                          r['node_read'],
                          r['node_read'] - r['node_superseded'] - r['node_dropped'],
                          r['node_superseded'], r['node_dropped'], r['node_close_pairs'],
                          r['node_replies'], 100 * r['relay_cpu'], 100 * r['node_cpu']))
        print('    all rounds: relay median %.3f ms, node median %.3f ms: ratio %.2f (target '
              '<= 1.2); best-of ratio %.2f, median of the round ratios %.2f; p99 node '
              '%.2f ms (target < 5 ms); %d node replies unmatched, %d ambiguous, worst '
              'match distance %.1e 1/s' % (
                  h['relay_median_ms'], h['node_median_ms'], h['pooled_ratio'],
                  h['best_ratio'], h['median_of_rounds_ratio'], h['node_p99_ms'],
                  h['node_unmatched'], h['node_ambiguous'], h['worst_match_distance']))
    for rate in ('1khz', '5khz'):
        if 'speed_' + rate not in report:
            continue
        b, r = report['baseline_' + rate], report['speed_' + rate]
        print('  baseline relay at %4.0f Hz: age of results median %.3f ms, p99 %.3f ms; '
              '%.0f answers/s (%d of %d)' % (
                  b['rate_hz'], b['median_ms'], b['p99_ms'], b['answers_per_s'],
                  b['answered'], b['sent']))
        print('  node (coalescing) at %4.0f Hz: age of the newest result median %.3f ms, '
              'p99 %.3f ms (%.2fx the relay; target < 10 ms); %.0f answers/s (target >= '
              '200), %d of %d speeds answered, the rest superseded; %d out of order; CPU: '
              'node %.0f %%, receiver %.0f %% of one core (relay run: %.0f %% and %.0f %%)' % (
                  r['rate_hz'], r['median_ms'], r['p99_ms'], r['p99_ms'] / b['p99_ms'],
                  r['answers_per_s'], r['answered'], r['sent'], r['out_of_order'],
                  100 * r['cpu_share'], 100 * r['receiver_cpu_share'],
                  100 * b['cpu_share'], 100 * b['receiver_cpu_share']))
    r = report.get('speed_100hz_during_sweeps')
    if r:
        print('  the same at 100 Hz while %d sweeps of %d speeds ran back to back (%.2f s '
              'each): median %.3f ms, p99 %.3f ms, max %.3f ms; %d of %d answered' % (
                  r['sweeps'], r['sweep_points'], r['sweep_median_s'], r['median_ms'],
                  r['p99_ms'], r['max_ms'], r['answered'], r['sent']))
    p = report.get('parameter_update')
    if p:
        print('  set_parameters -> new ~/stable_speed_ranges: median %.2f ms, p99 %.2f ms, '
              'max %.2f ms over %d updates (service round trip median %.2f ms)' % (
                  p['to_ranges_median_ms'], p['to_ranges_p99_ms'], p['to_ranges_max_ms'],
                  p['updates'], p['service_round_trip_median_ms']))
    print('  node exit code after SIGINT: %d' % report['node_exit_code'])


if __name__ == '__main__':
    sys.exit(main())
