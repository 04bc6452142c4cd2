"""
Benchmark: the node judging steady turns, beside straight running, over DDS.

Starts ``stability_node`` with ``speed.message_type:=Odometry`` (the ES2 preset with
alpha = 0.1, the default turn table), sends one turn so that the node builds its turn
table (it does at the first turn) and waits for it, then
publishes Odometry messages at 100 Hz: first with no yaw rate (straight running, the
baseline of the same run), then with a yaw rate (lateral acceleration 0.5-4.5 m/s^2,
each one a steady turn from the table).  The latency is the time from publishing a
message to receiving the node's answer to it: the ``~/eigenvalues`` of that speed when
straight, the ``~/turn`` with that curvature in a turn (the node answers only the
newest of the messages queued while it was busy; those count as not answered).
Also reports how long the table took and the interpolation error it states.
Target (issue 14): p99 < 10 ms at 100 Hz for turns.

    .venv/bin/python benchmarks/bench_turning.py [--count 1000]
"""

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

NODE = '/escooter_stability'


def main(argv=None):
    """Run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--count', type=int, default=1000, help='messages per run')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64MultiArray

    from escooter_stability.model import LinearizedModel
    from escooter_stability.parameters import preset
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    exe = shutil.which('stability_node', path=os.path.dirname(sys.executable))
    log = tempfile.NamedTemporaryFile('w', suffix='.log', delete=False)
    node = subprocess.Popen([exe, '--ros-args', '-p', 'speed.message_type:=Odometry',
                             '-p', 'handlebar.inertia_scale:=0.1'],
                            stdout=log, stderr=subprocess.STDOUT)
    rclpy.init()
    client = rclpy.create_node('bench_turning')
    reliable = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
    arrivals = {'eigenvalues': [], 'turn': []}
    diagnostics, lock = {}, threading.Lock()

    def recorder(topic):
        def record(msg):
            with lock:
                arrivals[topic].append((time.monotonic(), tuple(msg.data)))
        return record

    def on_diag(msg):
        for status in msg.status:
            if status.name.startswith('escooter_stability'):
                diagnostics.update({kv.key: kv.value for kv in status.values})

    for topic in arrivals:
        client.create_subscription(Float64MultiArray, NODE + '/' + topic, recorder(topic),
                                   reliable)
    client.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 10)
    publisher = client.create_publisher(Odometry, '/speed', reliable)
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        start = time.monotonic()
        while publisher.get_subscription_count() == 0:
            if time.monotonic() - start > 60 or node.poll() is not None:
                raise RuntimeError('the node did not subscribe (log: %s)' % log.name)
            time.sleep(0.01)
        # The node builds its turn table at the first turn: send one (5 m/s, 2 m/s^2),
        # again while the table is not being built (it may miss the first ones).
        first_turn = Odometry()
        first_turn.twist.twist.linear.x, first_turn.twist.twist.angular.z = 5.0, 0.4
        sent_at = -math.inf
        while diagnostics.get('turn_table') != 'ready':
            if time.monotonic() - start > 600 or node.poll() is not None:
                raise RuntimeError('no turn table within 600 s (log: %s)' % log.name)
            building = diagnostics.get('turn_table') == 'building the turn table'
            if not building and time.monotonic() - sent_at > 1.0:
                publisher.publish(first_turn)
                sent_at = time.monotonic()
            time.sleep(0.1)
        table_wait = time.monotonic() - start
        time.sleep(0.5)
        results = {}
        for label, turning in (('straight running (yaw rate 0)', False),
                               ('steady turns (table lookup)', True)):
            results[label] = run(publisher, arrivals, lock, args.count, turning, Odometry,
                                 model)
        print('turn table: built in %s (%.1f s from start, shared machine); stated '
              'interpolation error: %s' % (
                  diagnostics.get('turn_table_build_time'), table_wait,
                  ', '.join('%s %s' % (k[len('turn_table_error_'):], v)
                            for k, v in sorted(diagnostics.items())
                            if k.startswith('turn_table_error_'))))
        base = results['straight running (yaw rate 0)']
        for label, r in results.items():
            print('%-32s %d/%d answered, median %.2f ms, p99 %.2f ms, max %.2f ms '
                  '(p99 %.2fx straight)' % (label, r['answered'], r['sent'], r['median'],
                                            r['p99'], r['max'], r['p99'] / base['p99']))
        print('target: p99 < 10 ms at 100 Hz for turns: %s' % (
            'met' if results['steady turns (table lookup)']['p99'] < 10 else 'NOT met'))
    finally:
        executor.shutdown(timeout_sec=2)
        client.destroy_node()
        rclpy.try_shutdown()
        node.terminate()
        node.wait(timeout=20)
        log.close()


def _key(values):
    return tuple(np.round(np.asarray(values, dtype=float)[:8], 7))


def run(publisher, arrivals, lock, count, turning, Odometry, model):
    """Publish ``count`` messages at 100 Hz; return the latency figures."""
    from escooter_stability import analysis
    topic = 'turn' if turning else 'eigenvalues'
    with lock:
        first = len(arrivals[topic])
    sent, expected = [], {}
    msg = Odometry()
    start = time.monotonic() + 0.05
    for k in range(count):
        v = 3.0 + 6.0 * (k % 997) / 997 + 1e-7 * (k // 997)
        msg.twist.twist.linear.x = v
        if turning:   # lateral acceleration 0.5-4.5 m/s^2: yaw rate a / v
            yaw = (0.5 + 4.0 * (k % 89) / 89) / v
            expected[round(yaw / v, 9)] = k
        else:
            yaw = 0.0
            e = analysis.eigenvalues(model, v).eigenvalues
            expected[_key(np.column_stack([e.real, e.imag]).ravel())] = k
        msg.twist.twist.angular.z = yaw
        target = start + k * 0.01
        while time.monotonic() < target:
            time.sleep(max(0.0, target - time.monotonic() - 0.0002))
        sent.append(time.monotonic())
        publisher.publish(msg)
    time.sleep(1.0)
    with lock:
        got = arrivals[topic][first:]
    latency = {}
    for t, data in got:
        k = expected.get(round(data[3], 9) if turning else _key(data))
        if k is not None and k not in latency:
            latency[k] = (t - sent[k]) * 1e3
    values = np.array(list(latency.values()))
    return {'sent': count, 'answered': len(latency), 'median': float(np.median(values)),
            'p99': float(np.percentile(values, 99)), 'max': float(values.max())}


if __name__ == '__main__':
    main()
