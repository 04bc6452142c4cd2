"""
``escooter-stability monitor``: a live terminal view of a running node, like ``top``.

It subscribes (rclpy) to the node's latched results and ``/diagnostics`` and
shows the measured speed, the verdict, the stability margin, the stable
speed ranges and a table of the modes at that speed: name, eigenvalue,
frequency in Hz (|Im lambda| / 2 pi) and damping ratio (-Re lambda / |lambda|).
It redraws in place whenever something new arrives (at most
``--rate`` times a second) and exits cleanly on Ctrl-C. ``--once`` prints one
table when the results are there and exits (1 if they do not come within
``--timeout`` seconds). When the node's diagnostics (1 Hz while it runs) have not
come for ``--stale`` seconds, the view says the results are STALE and how old;
in a steady turn (the node's ``turning`` diagnostics say so) it shows ``~/turn``:
lean, steer, steer torque and curvature. A bad ``--node``, ``--timeout``,
``--stale`` or ``--rate`` is refused with exit code 2 before rclpy starts.

The table (:func:`modes_rows`, :func:`render`) needs no ROS. The topics, QoS,
status name and decoders are the node's contract
(:mod:`escooter_stability.ros.contract`), imported with rclpy only when the
command runs, so the other subcommands do not need it.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import threading
import time

from . import common
from ..ros.core.status import format_ranges

__all__ = ['Snapshot', 'check_node_name', 'modes_rows', 'register', 'render']

_CLEAR = '\x1b[H\x1b[2J'
#: A full node name: /name or /namespace/.../name, each token letters, digits, _ and
#: not starting with a digit (rcl's rules, checked without rclpy).
_NODE_NAME = re.compile(r'^(/[A-Za-z_][A-Za-z0-9_]*)+$')


class Snapshot:
    """The latest of each thing the monitor shows (None until it arrives)."""

    def __init__(self):
        """Start empty."""
        self.eigenvalues = None  # [(mode name, complex)]
        self.margin = None
        self.is_stable = None
        self.ranges = None  # [(low, high)]
        self.status = None  # (level, message, {key: value})
        self.status_time = None  # time.monotonic() when the status came
        self.turn = None  # {quantity: value} of ~/turn
        self.updated = 0

    def complete(self):
        """Tell whether everything a table needs has arrived."""
        return (self.eigenvalues is not None and self.margin is not None
                and self.is_stable is not None and self.ranges is not None
                and self.status is not None and self.status[2].get('speed', 'none') != 'none')


def modes_rows(eigenvalues, include_trivial=False):
    """
    Return [(name, eigenvalue, frequency Hz, damping ratio or None)], one per mode.

    A complex pair is one mode (the member with the positive imaginary part);
    the trivial zero eigenvalues are left out unless ``include_trivial``.
    """
    rows = []
    for name, z in eigenvalues:
        if z.imag < 0 or (name == 'trivial' and not include_trivial):
            continue
        magnitude = abs(z)
        damping = -z.real / magnitude if magnitude > 0 else None
        rows.append((name, z, abs(z.imag) / (2 * math.pi), damping))
    return rows


def check_node_name(text):
    """Return the full node name of ``--node`` (a leading / added), or raise InputError."""
    name = '/' + text.strip().strip('/')
    if not _NODE_NAME.match(name):
        raise common.InputError(
            '--node %r is not a valid node name: use letters, digits and _ (not first), '
            'in namespaces separated by /, e.g. /escooter_stability' % (text,))
    return name


def _number(kind, minimum, strict):
    """Return an argparse type: a finite number >= (or > with ``strict``) ``minimum``."""
    def convert(text):
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or x < minimum or (strict and x == minimum):
            raise argparse.ArgumentTypeError('%s must be a finite number %s %g, got %r' % (
                kind, '>' if strict else '>=', minimum, text))
        return x
    return convert


def render(snapshot, node, stale=math.inf, now=None):
    """
    Return the monitor's text for ``snapshot`` of ``node``.

    :param stale: age (s) of the last diagnostics after which the results are marked
        STALE; ``now`` is ``time.monotonic()`` (by default the current one).
    """
    lines = ['escooter_stability monitor: %s' % node]
    status = snapshot.status
    kv = status[2] if status else {}
    now = time.monotonic() if now is None else now
    if status is not None and snapshot.status_time is not None \
            and now - snapshot.status_time > stale:
        lines.append('STALE          no diagnostics from %s for %.0f s: the results below '
                     'are old (is the node running?)' % (node, now - snapshot.status_time))
    speed = kv.get('speed', 'none')
    lines.append('speed          %s' % (speed + ' m/s' if speed != 'none' else 'none yet'))
    if snapshot.is_stable is None:
        verdict = 'unknown'
    elif snapshot.is_stable:
        verdict = 'SELF-STABLE'
    else:
        verdict = 'NOT self-stable (%s mode unstable)' % kv.get('dominant_unstable_mode', '?')
    lines.append('verdict        %s' % verdict)
    lines.append('margin         %s' % ('unknown' if snapshot.margin is None else
                                        '%.6g 1/s' % snapshot.margin))
    lines.append('stable ranges  %s' % ('unknown' if snapshot.ranges is None else
                                        format_ranges(snapshot.ranges)))
    if status:
        level = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}.get(status[0], str(status[0]))
        lines.append('diagnostics    %s: %s' % (level, status[1]))
        if kv.get('model_error'):
            lines.append('model error    %s' % kv['model_error'])
    if kv.get('turning') == 'steady turn' and snapshot.turn:
        turn = snapshot.turn
        lines.append('steady turn    lean %.4g rad, steer %.4g rad, steer torque %.4g N m, '
                     'curvature %.4g 1/m' % tuple(turn.get(q, math.nan) for q in (
                         'lean', 'steer', 'steer_torque', 'curvature')))
    lines.append('')
    lines.append('%-18s %-28s %10s %10s' % (
        'mode', 'eigenvalue (1/s)', 'freq (Hz)', 'damping'))
    for name, z, hz, zeta in modes_rows(snapshot.eigenvalues or []):
        lines.append('%-18s %-28s %10.4f %10s' % (
            name, '%.5g %s %.5gi' % (z.real, '+' if z.imag >= 0 else '-', abs(z.imag)),
            hz, 'n/a' if zeta is None else '%.4f' % zeta))
    if snapshot.eigenvalues is None:
        lines.append('(no eigenvalues yet: publish a speed)')
    return '\n'.join(lines) + '\n'


def _watch(node_name, snapshot, changed, context):
    """Create the monitor's rclpy node and its subscriptions in ``context``."""
    import rclpy
    from ..ros import contract

    node = rclpy.create_node('escooter_stability_monitor', context=context,
                             start_parameter_services=False)

    def setter(attribute, convert):
        def set_value(msg):
            with changed:
                setattr(snapshot, attribute, convert(msg))
                snapshot.updated += 1
                changed.notify_all()
        return set_value

    def on_diagnostics(msg):
        status = contract.find_status(msg, node_name)
        if status is not None:
            with changed:
                snapshot.status = contract.status_of(status)
                snapshot.status_time = time.monotonic()
                snapshot.updated += 1
                changed.notify_all()

    def subscribe(topic, attribute, convert):
        node.create_subscription(contract.RESULT_TOPICS[topic],
                                 contract.node_topic(node_name, topic),
                                 setter(attribute, convert), contract.LATCHED_QOS)

    subscribe('eigenvalues', 'eigenvalues', contract.eigenvalues_of)
    subscribe('stability_margin', 'margin', lambda m: m.data)
    subscribe('is_stable', 'is_stable', lambda m: m.data)
    subscribe('stable_speed_ranges', 'ranges', contract.ranges_of)
    subscribe('turn', 'turn', contract.turn_of)
    node.create_subscription(contract.DIAGNOSTICS_TYPE, contract.DIAGNOSTICS_TOPIC,
                             on_diagnostics, contract.DIAGNOSTICS_DEPTH)
    return node


def cmd_monitor(args) -> int:
    """Show the node's results until Ctrl-C (or once, with ``--once``)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    node_name = check_node_name(args.node)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    snapshot, changed = Snapshot(), threading.Condition()
    node = executor = spinner = None
    try:
        node = _watch(node_name, snapshot, changed, context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
        spinner.start()
        if args.once:
            deadline = time.monotonic() + args.timeout
            with changed:
                while not snapshot.complete() and time.monotonic() < deadline:
                    changed.wait(0.1)
                text = render(snapshot, node_name, args.stale)
                complete = snapshot.complete()
            sys.stdout.write(text)
            if not complete:
                raise common.RunError('no complete results from %s within %g s (is the node '
                                      'running and receiving speeds?)' % (node_name, args.timeout))
            return 0
        shown = -1
        while True:
            with changed:
                if snapshot.updated == shown:
                    changed.wait(1.0)
                shown = snapshot.updated
                text = render(snapshot, node_name, args.stale)
            sys.stdout.write(_CLEAR + text)
            sys.stdout.flush()
            time.sleep(1.0 / args.rate)
    except KeyboardInterrupt:
        sys.stdout.write('\n')
        return 0
    finally:
        # Stop and join the spinning thread before the interpreter exits: a thread
        # still waiting in rcl at exit aborts the process.
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=context)
        if spinner is not None:
            spinner.join(timeout=5.0)
        if node is not None:
            node.destroy_node()


def _spin(executor):
    try:
        executor.spin()
    except Exception:  # the context was shut down: the monitor is ending
        pass


def register(sub, shared) -> None:
    """Add the ``monitor`` subcommand to the subparsers ``sub`` (``common`` unused)."""
    p = sub.add_parser('monitor', help='live terminal view of a running stability node '
                       '(rclpy): speed, verdict, margin, stable ranges, modes')
    p.add_argument('--node', default='/escooter_stability',
                   help='full name of the node (default /escooter_stability)')
    p.add_argument('--once', action='store_true',
                   help='print one table when the results are there, then exit')
    p.add_argument('--timeout', type=_number('--timeout', 0.0, False), default=10.0,
                   help='with --once: seconds to wait for the results, >= 0 (default 10)')
    p.add_argument('--rate', type=_number('--rate', 0.0, True), default=5.0,
                   help='most redraws per second, > 0 (default 5)')
    p.add_argument('--stale', type=_number('--stale', 0.0, True), default=3.0,
                   help="seconds without the node's diagnostics (1 Hz) after which the "
                   'results are marked STALE (default 3)')
    p.set_defaults(func=cmd_monitor)
