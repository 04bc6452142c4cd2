"""
The live dashboard of a running node: what it reads over ROS, and the bokeh page of it.

:class:`DashboardFeed` is an rclpy participant in a context of its own (no signal
handlers) that subscribes to the node through the node-client contract
(:mod:`escooter_stability.ros.contract`: ``~/eigenvalues``, ``~/stability_margin``,
``~/is_stable``, ``~/stable_speed_ranges`` latched, and ``/diagnostics``), asks the
node for its ``speed.topic``, ``speed.message_type`` and the parameters of the summary
(the standard ``get_parameters`` service), and subscribes to that speed topic as the
node does (:data:`~escooter_stability.ros.speed_subscription.SPEED_TYPES`). It keeps
only the latest of each and the last ``window`` seconds of speed and margin, so a
page that reads it at any rate never falls behind.

:func:`live_document` fills a bokeh document: the eigenvalues in the complex plane
coloured by mode (the imaginary axis marked), the self-stable speed band with the
current speed as a moving marker, the margin and the speed over the last seconds, the
verdict and the parameters' summary; a periodic callback (``rate`` Hz) updates it.
bokeh is imported inside the functions (the ``dashboard`` subcommand needs it; the
node never loads it).
"""

import collections
import math
import threading
import time

from escooter_stability.ros import contract
from escooter_stability.ros.speed_subscription import speed_qos
from escooter_stability.ros.speed_subscription import SPEED_TYPES

__all__ = ['DashboardFeed', 'SUMMARY_PARAMETERS', 'live_document']

#: The node parameters the page summarizes, with their labels.
SUMMARY_PARAMETERS = (('preset', 'preset'), ('handlebar.inertia_scale', 'alpha'),
                      ('suspension.enabled', 'suspension'), ('turning.enabled', 'turning'),
                      ('speed.topic', 'speed topic'), ('speed.message_type', 'speed type'))
#: Time step of the history (s): the speed and margin at most every 20 ms.
HISTORY_STEP = 0.02
#: Colours of the modes (the others grey).
MODE_COLOURS = {'weave': '#d62728', 'capsize': '#1f77b4', 'castering': '#2ca02c',
                'front_suspension': '#9467bd', 'rear_suspension': '#8c564b'}


class DashboardFeed:
    """
    The latest results of node ``node`` and a window of its speed and margin.

    :param node: the node's full name (``/escooter_stability``).
    :param window: seconds of speed and margin history kept.
    """

    def __init__(self, node='/escooter_stability', window=30.0):
        """Create the participant, subscribe and spin in a daemon thread."""
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        self.node_name = node
        self.window = window
        self._lock = threading.Lock()
        self.eigenvalues = None
        self.margin = None
        self.is_stable = None
        self.ranges = None
        self.status = None
        self.speed = None
        self.parameters = {}
        self.answers = 0
        self.history = collections.deque()
        self.started = time.monotonic()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.ros = rclpy.create_node('escooter_stability_dashboard', context=self.context)
        self._subscriptions = []
        self._speed_subscription = None
        for topic, attribute, convert in (
                ('eigenvalues', 'eigenvalues', contract.eigenvalues_of),
                ('stability_margin', 'margin', lambda m: float(m.data)),
                ('is_stable', 'is_stable', lambda m: bool(m.data)),
                ('stable_speed_ranges', 'ranges', contract.ranges_of)):
            self._subscriptions.append(self.ros.create_subscription(
                contract.RESULT_TOPICS[topic], contract.node_topic(node, topic),
                self._setter(attribute, convert), contract.LATCHED_QOS))
        self._subscriptions.append(self.ros.create_subscription(
            contract.DIAGNOSTICS_TYPE, contract.DIAGNOSTICS_TOPIC, self._on_diagnostics,
            contract.DIAGNOSTICS_DEPTH))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.ros)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        self._asked = None
        self.ros.create_timer(1.0, self._ask_parameters)

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # shutdown races end the thread quietly
            pass

    def _setter(self, attribute, convert):
        def set_value(msg):
            value = convert(msg)
            with self._lock:
                setattr(self, attribute, value)
                if attribute == 'margin':
                    self.answers += 1
                    self._remember(margin=value)
        return set_value

    def _remember(self, speed=None, margin=None):
        """
        Note (time, speed, margin) in the history (lock held), at most every HISTORY_STEP.

        Times are seconds since the feed started; entries older than the window go.
        """
        now = time.monotonic() - self.started
        last = self.history[-1] if self.history else (-math.inf, math.nan, math.nan)
        entry = (now, last[1] if speed is None else speed, last[2] if margin is None else margin)
        if now - last[0] < HISTORY_STEP:
            self.history[-1] = (last[0],) + entry[1:]
        else:
            self.history.append(entry)
        while self.history and self.history[0][0] < now - self.window:
            self.history.popleft()

    def _on_diagnostics(self, msg):
        status = contract.find_status(msg, self.node_name)
        if status is not None:
            with self._lock:
                self.status = contract.status_of(status)

    def _on_speed(self, extract, msg):
        try:
            v = float(extract(msg)[0])
        except (AttributeError, TypeError, ValueError):
            return
        with self._lock:
            self.speed = v
            self._remember(speed=v)

    def _ask_parameters(self):
        """Ask the node for the summary's parameters (again until it answers)."""
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python
        if self._asked is not None and not self._asked.done():
            return
        client = getattr(self, '_parameter_client', None)
        if client is None:
            client = self._parameter_client = self.ros.create_client(
                GetParameters, contract.node_topic(self.node_name, 'get_parameters'))
        if not client.service_is_ready():
            return
        names = [name for name, _ in SUMMARY_PARAMETERS]
        self._asked = client.call_async(GetParameters.Request(names=names))

        def done(future):
            try:
                values = [parameter_value_to_python(v) for v in future.result().values]
            except Exception:  # no answer: asked again by the timer
                return
            got = dict(zip(names, values))
            with self._lock:
                changed = (got.get('speed.topic'), got.get('speed.message_type')) != (
                    self.parameters.get('speed.topic'),
                    self.parameters.get('speed.message_type'))
                self.parameters = got
            if changed:
                self._subscribe_speed(got.get('speed.topic'), got.get('speed.message_type'))
        self._asked.add_done_callback(done)

    def _subscribe_speed(self, topic, type_name):
        if self._speed_subscription is not None:
            self.ros.destroy_subscription(self._speed_subscription)
            self._speed_subscription = None
        if not topic or type_name not in SPEED_TYPES:
            return
        import functools
        msg_type, extract = SPEED_TYPES[type_name]
        topic = topic if topic.startswith('/') else '/' + topic
        self._speed_subscription = self.ros.create_subscription(
            msg_type, topic, functools.partial(self._on_speed, extract),
            speed_qos('best_effort'))

    def snapshot(self):
        """Return a consistent copy of everything the page shows (a dict)."""
        with self._lock:
            return {'eigenvalues': self.eigenvalues, 'margin': self.margin,
                    'is_stable': self.is_stable, 'ranges': self.ranges,
                    'status': self.status, 'speed': self.speed,
                    'parameters': dict(self.parameters), 'answers': self.answers,
                    'history': list(self.history)}

    def close(self):
        """Stop spinning and shut the context down."""
        import rclpy
        self.executor.shutdown(timeout_sec=2.0)
        self.ros.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5)


def _verdict(snap):
    """Return (text, colour) of the verdict in ``snap``."""
    status = snap['status']
    if snap['is_stable'] is None:
        return ('waiting for the node: %s' % (status[1] if status else 'no results yet'),
                '#7f7f7f')
    if status is not None and status[0] == 2:
        return status[1], '#7f7f7f'
    if snap['is_stable']:
        return 'self-stable at the measured speed', '#2ca02c'
    mode = status[2].get('dominant_unstable_mode', '') if status else ''
    return 'not self-stable%s' % (' (%s mode unstable)' % mode if mode and mode != 'none'
                                  else ''), '#d62728'


def live_document(doc, feed, rate=20.0, v_max=10.0):
    """
    Fill the bokeh document ``doc`` with the live page of ``feed``; update at ``rate`` Hz.

    Model names for clients of the page (the browser test): ``eigenvalues``,
    ``speed_marker`` (its data ``x`` is the current speed), ``stable_band``, ``history``
    (time, speed, margin), ``verdict``, ``parameters`` and ``frames`` (a counter of
    updates).
    """
    from bokeh.layouts import column
    from bokeh.layouts import row
    from bokeh.models import ColumnDataSource
    from bokeh.models import DataRange1d
    from bokeh.models import Div
    from bokeh.models import LinearAxis
    from bokeh.models import Range1d
    from bokeh.models import Span
    from bokeh.plotting import figure

    eig = ColumnDataSource({'re': [], 'im': [], 'mode': [], 'colour': []}, name='eigenvalues')
    plane = figure(title='eigenvalues (1/s)', width=420, height=380,
                   x_axis_label='Re lambda', y_axis_label='Im lambda',
                   tools='pan,wheel_zoom,reset,hover', tooltips=[('mode', '@mode'),
                                                                 ('lambda', '@re + @im i')])
    plane.add_layout(Span(location=0, dimension='height', line_color='black',
                          line_width=2, line_dash='dashed'))
    plane.add_layout(Span(location=0, dimension='width', line_color='#bbbbbb'))
    plane.scatter('re', 'im', source=eig, size=10, color='colour', legend_field='mode')
    plane.legend.location = 'top_left'

    band = ColumnDataSource({'left': [], 'right': []}, name='stable_band')
    marker = ColumnDataSource({'x': [], 'y': []}, name='speed_marker')
    speeds = figure(title='self-stable speed band (m/s)', width=560, height=150,
                    x_range=Range1d(0, v_max), y_range=Range1d(0, 1), tools='',
                    x_axis_label='speed (m/s)')
    speeds.yaxis.visible = False
    speeds.quad(left='left', right='right', bottom=0, top=1, source=band,
                color='#2ca02c', alpha=0.3)
    speeds.scatter('x', 'y', source=marker, marker='inverted_triangle', size=18,
                   color='black')

    history = ColumnDataSource({'t': [], 'speed': [], 'margin': []}, name='history')
    timeline = figure(title='margin (1/s) and speed (m/s), last %g s' % feed.window,
                      width=560, height=220, x_axis_label='time (s)',
                      x_range=DataRange1d(follow='end', follow_interval=feed.window,
                                          range_padding=0),
                      y_axis_label='margin max Re lambda', tools='pan,wheel_zoom,reset')
    timeline.extra_y_ranges = {'speed': Range1d(0, v_max)}
    timeline.add_layout(LinearAxis(y_range_name='speed', axis_label='speed'), 'right')
    timeline.add_layout(Span(location=0, dimension='width', line_color='black'))
    timeline.line('t', 'margin', source=history, color='#9467bd', line_width=2,
                  legend_label='margin')
    timeline.line('t', 'speed', source=history, color='#1f77b4', y_range_name='speed',
                  legend_label='speed')
    timeline.legend.location = 'top_left'

    verdict = Div(text='waiting for the node', name='verdict',
                  styles={'font-size': '20px', 'font-weight': 'bold'})
    summary = Div(text='', name='parameters')
    frames = Div(text='0', name='frames', styles={'color': '#999999'})
    doc.title = 'escooter_stability %s' % feed.node_name
    doc.add_root(column(Div(text='<h2>%s</h2>' % feed.node_name), verdict, summary,
                        row(plane, column(speeds, timeline)), frames))
    count = [0]
    sent = [-math.inf]  # time of the last history entry sent
    rollover = int(feed.window / HISTORY_STEP) + 10

    def update():
        snap = feed.snapshot()
        count[0] += 1
        text, colour = _verdict(snap)
        if verdict.text != text:
            verdict.text = text
            verdict.styles = {'font-size': '20px', 'font-weight': 'bold', 'color': colour}
        pairs = snap['eigenvalues'] or []
        eig.data = {'re': [z.real for _, z in pairs], 'im': [z.imag for _, z in pairs],
                    'mode': [m or '?' for m, _ in pairs],
                    'colour': [MODE_COLOURS.get(m, '#7f7f7f') for m, _ in pairs]}
        ranges = snap['ranges'] or []
        if list(zip(band.data['left'], band.data['right'])) != ranges:
            band.data = {'left': [a for a, _ in ranges], 'right': [b for _, b in ranges]}
        v = snap['speed']
        marker.data = {'x': [v], 'y': [0.5]} if v is not None else {'x': [], 'y': []}
        if v is not None and v > speeds.x_range.end:
            speeds.x_range.end = timeline.extra_y_ranges['speed'].end = math.ceil(v * 1.2)
        new = [e for e in snap['history'] if e[0] > sent[0]]
        if new:  # only the new part goes to the browser
            sent[0] = new[-1][0]
            history.stream({'t': [t for t, _, _ in new], 'speed': [s for _, s, _ in new],
                            'margin': [m for _, _, m in new]}, rollover=rollover)
        p = snap['parameters']
        text = ' &middot; '.join('%s: <b>%s</b>' % (label, p[name])
                                 for name, label in SUMMARY_PARAMETERS if name in p)
        speed_text = 'speed: <b>%s</b>' % ('%.3f m/s' % v if v is not None else 'none')
        margin = snap['margin']
        margin_text = 'margin: <b>%s</b>' % ('%.4g 1/s' % margin if margin is not None
                                             else 'none')
        text = ' &middot; '.join(t for t in (speed_text, margin_text, text) if t)
        if summary.text != text:
            summary.text = text
        frames.text = str(count[0])

    update()
    doc.add_periodic_callback(update, max(int(1000.0 / rate), 10))
