"""
What the node computes and checks, without ROS: its parameters' specs and configuration.

The node (:mod:`escooter_stability.ros.stability_node`) declares :func:`node_specs`: the
``preset``, the model parameters (:data:`~escooter_stability.parameters.MODEL_SPECS`)
and the analysis and interface parameters (:data:`ANALYSIS_SPECS`). This
module checks a set of values (:class:`Config`), builds the model and its
stable speed ranges for them (:func:`build_analysis`), decides what a
parameter change rebuilds (:func:`candidate`), what the node starts with
(:func:`start_candidate`) and holds the analysis
limits (:data:`RANGE_GRID_POINTS`, ``sweep.max_points`` up to
:data:`~escooter_stability.analysis.MAX_SPEEDS`). It imports no rclpy, so it
is tested without a ROS graph, and another node can reuse it.
"""

import math

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.model import ModelError
from escooter_stability.parameters import MODEL_SPECS
from escooter_stability.parameters import ParameterError
from escooter_stability.parameters import PRESETS
from escooter_stability.parameters import ScooterParameters
from escooter_stability.specs import Spec

__all__ = [
    'ANALYSIS_SPECS', 'Analysis', 'BUILD_ERRORS', 'Candidate', 'Config', 'DEFAULT_PRESET',
    'MODEL_NAMES', 'PRESET', 'PRESET_SPEC',
    'RANGE_GRID_POINTS', 'SPEED_MESSAGE_TYPES', 'SPEED_RELIABILITIES', 'SWEEP_NAMES',
    'TURNING_NAMES', 'TURNING_SPECS',
    'build_analysis', 'candidate', 'node_specs', 'range_stability', 'start_candidate',
]

#: Name of the parameter that selects the preset the model parameters start from.
PRESET = 'preset'
#: Preset used when none is given.
DEFAULT_PRESET = 'seat-exs-es2'

#: The stable speed ranges are found on the sweep grid coarsened to at most this
#: many speeds; every boundary is then refined by root finding.
RANGE_GRID_POINTS = 2001

#: Speed message types accepted by ``speed.message_type`` and the field read.
SPEED_MESSAGE_TYPES = {
    'TwistStamped': 'geometry_msgs/msg/TwistStamped (twist.linear.x)',
    'Odometry': 'nav_msgs/msg/Odometry (twist.twist.linear.x)',
    'Float64': 'std_msgs/msg/Float64 (data)',
}
#: Reliability of the speed subscription.
SPEED_RELIABILITIES = ('best_effort', 'reliable')

PRESET_SPEC = Spec(
    PRESET, 'string', DEFAULT_PRESET, '-',
    'Named parameter set the model parameters take their defaults from, chosen at start. '
    'To switch at run time, load its file: ros2 param load <node> '
    'share/escooter_stability/config/presets/NAME.yaml.', choices=tuple(PRESETS),
    read_only=True)

#: Analysis and interface parameters of the node.
ANALYSIS_SPECS = (
    Spec('sweep.v_min', 'double', 0.0, 'm/s', 'Lowest speed of the ~/sweep service and of '
         'the stable speed ranges.', minimum=-analysis.MAX_SPEED, maximum=analysis.MAX_SPEED,
         constraints='below sweep.v_max'),
    Spec('sweep.v_max', 'double', 10.0, 'm/s', 'Highest speed of the ~/sweep service and '
         'of the stable speed ranges.', minimum=-analysis.MAX_SPEED,
         maximum=analysis.MAX_SPEED, constraints='above sweep.v_min'),
    Spec('sweep.step', 'double', 0.01, 'm/s', 'Speed step of the ~/sweep service. The '
         'stable speed ranges use the same grid, coarsened to at most %d speeds, and refine '
         'every boundary by root finding.' % RANGE_GRID_POINTS, minimum=0.0,
         minimum_exclusive=True),
    Spec('sweep.max_points', 'integer', 20001, '1', 'Largest number of speeds ~/sweep '
         'computes; a larger request is refused with a reason.', minimum=2,
         maximum=analysis.MAX_SPEEDS, read_only=True),
    Spec('speed.topic', 'string', 'speed', '-', 'Topic of the measured forward speed '
         '(relative names resolve in the node namespace).', constraints='a valid topic name'),
    Spec('speed.message_type', 'string', 'TwistStamped', '-', 'Message type on '
         'speed.topic: ' + '; '.join('%s = %s' % kv for kv in SPEED_MESSAGE_TYPES.items())
         + '.', choices=tuple(SPEED_MESSAGE_TYPES)),
    Spec('speed.reliability', 'string', 'best_effort', '-', 'QoS reliability of the speed '
         'subscription: best_effort matches every publisher (sensor data and reliable '
         'ones); reliable matches only reliable publishers.', choices=SPEED_RELIABILITIES),
    Spec('speed.max', 'double', analysis.MAX_SPEED, 'm/s', 'Highest speed answered: a '
         'speed above it, or below 0 (running backwards is not the forward running the '
         'model is linearized about; -0 counts as 0), is refused and counted '
         '(dropped_out_of_range), as a non-finite one is. At most the analysis bound.',
         minimum=0.0, maximum=analysis.MAX_SPEED, minimum_exclusive=True),
    Spec('speed.timeout', 'double', 0.0, 's', 'Age after which the last speed counts as '
         'stale (diagnostics ERROR); 0 disables the check.', minimum=0.0),
    Spec('publish.max_rate', 'double', 0.0, 'Hz', 'Most answers per second: a speed that '
         'comes sooner after the last answer is held and answered (if still the newest) '
         'when the rate allows; 0 answers every newest speed at once.', minimum=0.0),
)

#: Steady-turn parameters (see :mod:`escooter_stability.turning`).
TURNING_SPECS = (
    Spec('turning.enabled', 'bool', True, '-', 'Judge each Odometry speed message as the '
         'steady turn at its speed and yaw rate (twist.twist.angular.z); other message '
         'types carry no yaw rate and stay straight running.'),
    Spec('turning.min_curvature', 'double', 0.002, '1/m', 'Below this |yaw rate / speed| '
         'the straight-running result is published.', minimum=0.0),
    Spec('turning.min_speed', 'double', 3.0, 'm/s', 'Lowest speed of the turn table; below '
         'it (and above sweep.v_max) the straight-running result is published; no table '
         'when it is not below sweep.v_max.', minimum=0.0, minimum_exclusive=True),
    Spec('turning.speed_step', 'double', 0.5, 'm/s', 'Speed step of the turn table, '
         'rebuilt in the background on every model change.', minimum=0.0,
         minimum_exclusive=True),
    Spec('turning.max_lateral_acceleration', 'double', 6.0, 'm/s^2', 'Largest lateral '
         'acceleration v^2 |curvature| of the turn table (13 points from 0); beyond it the '
         'straight-running result is published.', minimum=0.0, minimum_exclusive=True),
)

MODEL_NAMES = frozenset(s.name for s in MODEL_SPECS)
TURNING_NAMES = frozenset(s.name for s in TURNING_SPECS)
SWEEP_NAMES = frozenset(('sweep.v_min', 'sweep.v_max', 'sweep.step'))


def node_specs():
    """Return the specs of every parameter of the node, in declaration order."""
    return (PRESET_SPEC,) + MODEL_SPECS + ANALYSIS_SPECS + TURNING_SPECS


_ANALYSIS = {s.name: s for s in ANALYSIS_SPECS + TURNING_SPECS}
_OPTIONAL = TURNING_NAMES | {'speed.max'}


class Config:
    """
    The analysis and interface parameters, checked against their specs and each other.

    :param values: {name: value} holding every name of :data:`ANALYSIS_SPECS`.
    :param topic_check: optional callable that raises :class:`ValueError` for a
        ``speed.topic`` that is not a valid topic name (the node passes rclpy's check).
    :param changed: the names a request changes: a rule between two parameters
        blames the one changed (``sweep.v_min`` when only it is).
    :raises ParameterError: with a reason naming the parameter.
    """

    __slots__ = ('v_min', 'v_max', 'step', 'max_points', 'topic', 'message_type',
                 'reliability', 'speed_max', 'timeout', 'max_rate', 'turning', 'min_curvature',
                 'turn_min_speed', 'turn_speed_step', 'turn_max_acceleration')

    def __init__(self, values, topic_check=None, changed=()):
        """Check ``values`` and keep them."""
        # The turn parameters and speed.max are optional here (their defaults), for
        # callers that predate them.
        checked = {name: spec.check(values[name] if name in values or name not in
                                    _OPTIONAL else spec.default)
                   for name, spec in _ANALYSIS.items()}
        self.v_min = checked['sweep.v_min']
        self.v_max = checked['sweep.v_max']
        self.step = checked['sweep.step']
        self.max_points = checked['sweep.max_points']
        self.speed_max = checked['speed.max']
        self.timeout = checked['speed.timeout']
        self.max_rate = checked['publish.max_rate']
        self.message_type = checked['speed.message_type']
        self.reliability = checked['speed.reliability']
        self.topic = checked['speed.topic']
        self.turning = checked['turning.enabled']
        self.min_curvature = checked['turning.min_curvature']
        self.turn_min_speed = checked['turning.min_speed']
        self.turn_speed_step = checked['turning.speed_step']
        self.turn_max_acceleration = checked['turning.max_lateral_acceleration']
        if not self.v_max > self.v_min and 'sweep.v_min' in changed \
                and 'sweep.v_max' not in changed:
            raise ParameterError(
                'sweep.v_min = %r m/s is refused: it must be below sweep.v_max = %r m/s; '
                'lower sweep.v_min or raise sweep.v_max' % (self.v_min, self.v_max))
        if not self.v_max > self.v_min:
            raise ParameterError(
                'sweep.v_max = %r m/s is refused: it must be above sweep.v_min = %r m/s; '
                'raise sweep.v_max or lower sweep.v_min' % (self.v_max, self.v_min))
        if topic_check is not None:
            try:
                topic_check(self.topic)
            except ValueError as e:
                raise ParameterError(
                    'speed.topic = %r is refused: not a valid topic name (%s); use letters, '
                    'digits, _ and / (e.g. speed or /vehicle/speed)'
                    % (self.topic, str(e).splitlines()[0])) from None

    def sweep_points(self):
        """Return the number of speeds of the full sweep grid (v_max included)."""
        return analysis.speed_grid_size(self.v_min, self.v_max, self.step)

    def range_step(self):
        """Return the grid step used for the stable speed ranges (<= RANGE_GRID_POINTS)."""
        return max(self.step, (self.v_max - self.v_min) / (RANGE_GRID_POINTS - 1))

    def turn_key(self):
        """Return what decides the turn table (None: no table needed)."""
        if not (self.turning and self.message_type == 'Odometry'
                and self.v_max > self.turn_min_speed):
            return None
        return (self.turn_min_speed, self.v_max, self.turn_speed_step,
                self.turn_max_acceleration)

    def turn_speeds(self):
        """Return the speeds of the turn table: turning.min_speed to sweep.v_max."""
        n = max(int(math.ceil((self.v_max - self.turn_min_speed) / self.turn_speed_step
                              - 1e-9)), 1)
        return [self.turn_min_speed + (self.v_max - self.turn_min_speed) * k / n
                for k in range(n + 1)]

    def speed_key(self):
        """Return what decides the speed subscription."""
        return (self.topic, self.message_type, self.reliability)


def range_stability(model, config):
    """Return :func:`~escooter_stability.analysis.stability` of ``model`` on the range grid."""
    return analysis.stability(model, config.v_min, config.v_max, config.range_step())


def build_analysis(values, config):
    """
    Return (parameters, model, stability) for the model parameters in ``values``.

    :raises ParameterError, ModelError, ValueError, ArithmeticError: when the
        values do not describe a scooter the analysis can handle.
    """
    parameters = ScooterParameters().updated({name: values[name] for name in MODEL_NAMES})
    model = LinearizedModel(parameters)
    return parameters, model, range_stability(model, config)


#: What a model or analysis that cannot be built raises.
BUILD_ERRORS = (ParameterError, ModelError, ValueError, ArithmeticError)


class Analysis:
    """One model with its stable speed ranges on the range grid (immutable)."""

    def __init__(self, parameters, model, stability, config):
        """Keep the parts; ``ranges`` are the stable ranges as float pairs."""
        self.parameters = parameters
        self.model = model
        self.stability = stability
        self.config = config
        self.ranges = [(float(lo), float(hi)) for lo, hi in stability.stable_ranges]


class Candidate:
    """A checked set of values with its analysis (or the reason there is none)."""

    __slots__ = ('values', 'config', 'analysis', 'model_error')

    def __init__(self, values, config, analysis, model_error):
        """Keep the parts."""
        self.values = values
        self.config = config
        self.analysis = analysis
        self.model_error = model_error


def candidate(values, changes, current=None, model_error=None, topic_check=None,
              start=False, analysis_type=Analysis):
    """
    Return the :class:`Candidate` for ``values`` updated with ``changes``.

    Only what the changes touch is rebuilt: a model parameter rebuilds the
    model and its ranges, a sweep bound only the ranges of the ``current``
    model; other changes keep ``current`` (the same object).

    :param start: build everything, and on a model that cannot be built
        return a candidate without analysis and with the reason
        (``model_error``) instead of raising.
    :param analysis_type: the :class:`Analysis` subclass to make (the node
        adds its ready-made messages).
    :raises ParameterError: for values that are refused, with the reason.
    """
    values = dict(values)
    values.update(changes)
    config = Config(values, topic_check, changes)
    if start or any(name in MODEL_NAMES for name in changes):
        try:
            parts = build_analysis(values, config)
        except BUILD_ERRORS as e:
            if not start:
                raise
            return Candidate(values, config, None, ' '.join(str(e).split()))
        return Candidate(values, config, analysis_type(*parts, config), None)
    if current is not None and any(name in SWEEP_NAMES for name in changes):
        current = analysis_type(current.parameters, current.model,
                                range_stability(current.model, config), config)
    return Candidate(values, config, current, model_error)


def start_candidate(values, refusals, topic_check=None, analysis_type=Analysis):
    """
    Return the :class:`Candidate` the node starts with, from the values declared at start.

    A scooter that cannot be built, or a model parameter given at start outside its
    range, gives a candidate without analysis whose ``model_error`` says why: the node
    starts in its "no valid model" state (diagnostics ERROR) and stays up.

    :param values: {name: value} declared; a value refused at start is at its default.
    :param refusals: [(name, reason)] of the values given at start outside their range
        (:class:`~escooter_stability.ros.parameter_callbacks.NodeParameters`).
    :raises ParameterError: for values the node cannot start with at all (an invalid
        configuration, or a refused parameter other than a model parameter), with the
        reason.
    """
    start = candidate(values, {}, topic_check=topic_check, start=True,
                      analysis_type=analysis_type)
    for name, reason in refusals:
        if name not in MODEL_NAMES:
            raise ParameterError(reason)
    if not refusals:
        return start
    return Candidate(start.values, start.config, None, '%s; the node runs with the preset '
                     'value until a model parameter is set'
                     % '; '.join(reason for _, reason in refusals))
