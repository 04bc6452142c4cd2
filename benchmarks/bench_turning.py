"""
Benchmark: the node judging steady turns, beside straight running, over DDS.

Starts ``stability_node`` with ``speed.message_type:=Odometry`` (the ES2 preset with
alpha = 0.1, the default turn table 2-10 m/s), waits for the turn table, then
publishes Odometry messages at 100 Hz: first with no yaw rate (straight running, the
baseline of the same run), then with a yaw rate (lateral acceleration 0.5-4.5 m/s^2,
each one a steady turn from the table).  The latency is the time from publishing a
message to receiving the node's ``~/eigenvalues`` answer (one per message, in order).
Also reports how long the table took and the interpolation error it states.
Target (issue 14): p99 < 10 ms at 100 Hz for turns.

    .venv/bin/python benchmarks/bench_turning.py [--count 1000]
"""

import argparse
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

    exe = shutil.which('stability_node', path=os.path.dirname(sys.executable))
    log = tempfile.NamedTemporaryFile('w', suffix='.log', delete=False)
    node = subprocess.Popen([exe, '--ros-args', '-p', 'speed.message_type:=Odometry',
                             '-p', 'handlebar.inertia_scale:=0.1'],
                            stdout=log, stderr=subprocess.STDOUT)
    rclpy.init()
    client = rclpy.create_node('bench_turning')
    reliable = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
    arrivals, diagnostics, lock = [], {}, threading.Lock()

    def on_eigen(msg):
        with lock:
            arrivals.append(time.monotonic())

    def on_diag(msg):
        for status in msg.status:
            if status.name.startswith('escooter_stability'):
                diagnostics.update({kv.key: kv.value for kv in status.values})

    client.create_subscription(Float64MultiArray, NODE + '/eigenvalues', on_eigen,
                               reliable)
    client.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 10)
    publisher = client.create_publisher(Odometry, '/speed', reliable)
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        start = time.monotonic()
        while diagnostics.get('turn_table') != 'ready':
            if time.monotonic() - start > 600 or node.poll() is not None:
                raise RuntimeError('no turn table within 600 s (log: %s)' % log.name)
            time.sleep(0.1)
        table_wait = time.monotonic() - start
        while publisher.get_subscription_count() == 0:
            time.sleep(0.01)
        time.sleep(0.5)
        results = {}
        for label, turning in (('straight running (yaw rate 0)', False),
                               ('steady turns (table lookup)', True)):
            results[label] = run(publisher, arrivals, lock, args.count, turning, Odometry)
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


def run(publisher, arrivals, lock, count, turning, Odometry):
    """Publish ``count`` messages at 100 Hz; return the latency figures."""
    with lock:
        first = len(arrivals)
    sent = []
    msg = Odometry()
    start = time.monotonic() + 0.05
    for k in range(count):
        v = 3.0 + 6.0 * (k % 97) / 97
        msg.twist.twist.linear.x = v
        # Lateral acceleration 0.5-4.5 m/s^2: yaw rate a / v.
        msg.twist.twist.angular.z = (0.5 + 4.0 * (k % 89) / 89) / v if turning else 0.0
        target = start + k * 0.01
        while time.monotonic() < target:
            time.sleep(max(0.0, target - time.monotonic() - 0.0002))
        sent.append(time.monotonic())
        publisher.publish(msg)
    time.sleep(1.0)
    with lock:
        got = arrivals[first:first + count]
    latency = (np.array(got) - np.array(sent[:len(got)])) * 1e3
    return {'sent': count, 'answered': len(got), 'median': float(np.median(latency)),
            'p99': float(np.percentile(latency, 99)), 'max': float(latency.max())}


if __name__ == '__main__':
    main()
