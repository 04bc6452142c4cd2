"""
End-to-end tests of the node's ROS interface, over real DDS on loopback.

One node process (the ``stability_node`` console script, with the package's
``config/escooter_params.yaml``) serves the whole module; the pytest process
talks to it through its own rclpy context (:mod:`stability_client`): the
standard ``rcl_interfaces`` parameter services, the speed topic, every output
topic and the services. Every number is checked against the analysis API run
in this process and against the paper's ranges. Each test starts from the
preset's values (``~/reset_parameters``) and the default analysis settings.
"""

import math
import os
import signal
import subprocess
import time

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import parameter_specs
from escooter_stability.parameters import ScooterParameters
from escooter_stability.ros.core.stability_config import ANALYSIS_SPECS
import numpy as np
import pytest
from rcl_interfaces.msg import ParameterType
from support.paths import PACKAGE_ROOT
from support.stability_client import diagnostic_values
from support.stability_client import eigen_pairs
from support.stability_client import label_names
from support.stability_client import multiarray
from support.stability_client import same_eigenvalues
from support.stability_client import stability_node_executable
from support.stability_client import StabilityClient
from support.stability_client import to_parameter_msg

pytestmark = pytest.mark.slow

PARAMS_FILE = os.path.join(PACKAGE_ROOT, 'config', 'escooter_params.yaml')
ANALYSIS_DEFAULTS = {spec.name: spec.default for spec in ANALYSIS_SPECS
                     if not spec.read_only}
SWEEP_CAP = 100001


def model_for(changes=None, base=None):
    """Return the in-process reference model for ES2 (or ``base``) with ``changes``."""
    params = base if base is not None else ScooterParameters()
    return LinearizedModel(params.updated(changes) if changes else params)


def jacobian_is(msg, expected):
    """Return whether a ``~/jacobian`` message holds ``expected``."""
    data = multiarray(msg)[0]
    return data.shape == expected.shape and np.allclose(data, expected, rtol=1e-12,
                                                        atol=1e-12)


def ranges_of(msg):
    """Return the stable ranges of a ``~/stable_speed_ranges`` message as [(lo, hi)]."""
    data, labels = multiarray(msg)
    assert labels == ['range', 'bound:low,high'], labels
    return [tuple(row) for row in data]


def same_ranges(a, b, tol=1e-6):
    """Return whether two lists of ranges agree to ``tol`` m/s."""
    return len(a) == len(b) and all(
        abs(x[0] - y[0]) < tol and abs(x[1] - y[1]) < tol for x, y in zip(a, b))


@pytest.fixture(scope='module')
def node_process(tmp_path_factory):
    """Start the node with the package's params file; stop it at the end of the module."""
    log_path = tmp_path_factory.mktemp('stability_node') / 'stability_node.log'
    log = open(log_path, 'w')
    process = subprocess.Popen(
        [stability_node_executable(), '--ros-args', '--params-file', PARAMS_FILE,
         '-p', 'sweep.max_points:=%d' % SWEEP_CAP],
        stdout=log, stderr=subprocess.STDOUT)
    log.close()
    process.log_path = log_path
    yield process
    if process.poll() is None:
        process.kill()
        process.wait(timeout=10)


@pytest.fixture(scope='module')
def client(node_process):
    """Return a client connected to the module's node (services available)."""
    c = StabilityClient()
    try:
        c.wait_for_services()
    except AssertionError:
        c.close()
        raise AssertionError('node not reachable; its output:\n'
                             + node_process.log_path.read_text())
    yield c
    c.close()


@pytest.fixture
def node(client):
    """Reset the node to the preset's values and the default analysis settings."""
    response = client.call('reset_parameters')
    assert response.success, response.message
    result = client.set_atomically(ANALYSIS_DEFAULTS)
    assert result.successful, result.reason
    return client


def test_every_parameter_is_declared_with_a_descriptor(node):
    """Every model and analysis parameter is declared, typed, described, ranged."""
    names = set(node.list_parameters())
    specs = parameter_specs()
    expected = {spec.name for spec in specs + list(ANALYSIS_SPECS)} | {'preset'}
    assert expected <= names, sorted(expected - names)
    descriptors = node.describe(sorted(expected))
    values = node.get_parameters(sorted(expected))
    for spec in specs:
        name, default, unit, description = spec.name, spec.default, spec.unit, spec.meaning
        minimum, maximum = spec.minimum, spec.maximum
        d = descriptors[name]
        assert d.description.startswith(description.split('.')[0]), (name, d.description)
        if unit not in ('-', ''):
            assert d.description.endswith('[%s]' % unit), (name, d.description)
        value = values[name]
        if isinstance(default, tuple):
            assert d.type == ParameterType.PARAMETER_DOUBLE_ARRAY, name
            assert value == default, (name, value, default)
        elif isinstance(default, bool):
            assert d.type == ParameterType.PARAMETER_BOOL and value is default, name
        elif isinstance(default, str):
            assert d.type == ParameterType.PARAMETER_STRING and value == default, name
        else:
            assert d.type == ParameterType.PARAMETER_DOUBLE, name
            assert value == pytest.approx(default, rel=1e-15), (name, value, default)
        if minimum is not None and not isinstance(default, (tuple, bool)):
            assert len(d.floating_point_range) == 1, name
            assert d.floating_point_range[0].from_value == minimum, name
        if maximum is not None and not isinstance(default, (tuple, bool)):
            assert d.floating_point_range[0].to_value == maximum, name
    assert descriptors['front_wheel.torus_aspect_ratio'].floating_point_range[0].to_value == 1.0
    assert descriptors['sweep.max_points'].read_only
    assert values['sweep.max_points'] == SWEEP_CAP
    assert values['preset'] == 'seat-exs-es2'
    assert values['speed.message_type'] == 'TwistStamped'


def test_paper_ranges_alpha_1_and_0_1(node):
    """Stable speed ranges: none at alpha = 1, 4.56-9.18 m/s at alpha = 0.1 (paper)."""
    msg = node.wait_for_message('stable_speed_ranges', lambda m: ranges_of(m) == [])
    assert ranges_of(node.latest('stable_speed_ranges')) == [], ranges_of(msg)
    before = node.count('stable_speed_ranges')
    result = node.set_parameter('handlebar.inertia_scale', 0.1)
    assert result.successful, result.reason
    msg = node.wait_for_message('stable_speed_ranges', after=before)
    ranges = ranges_of(msg)
    expected = analysis.stability(model_for({'handlebar.inertia_scale': 0.1}), 0.0, 10.0,
                                  0.01).stable_ranges
    assert same_ranges(ranges, expected), (ranges, expected)
    assert len(ranges) == 1
    assert abs(ranges[0][0] - 4.56) <= 0.01 and abs(ranges[0][1] - 9.18) <= 0.01, ranges
    result = node.set_parameter('handlebar.inertia_scale', 1.0)
    assert result.successful, result.reason
    node.wait_for_message('stable_speed_ranges', lambda m: ranges_of(m) == [],
                          after=before + 1)


def test_speed_gives_eigenvalues_verdict_margin_jacobian_diagnostics(node):
    """A speed message yields every result, equal to the analysis API's."""
    assert node.set_parameter('handlebar.inertia_scale', 0.1).successful
    model = model_for({'handlebar.inertia_scale': 0.1})
    ranges = analysis.stability(model, 0.0, 10.0, 0.01)
    for v, stable in ((5.0, True), (2.0, False), (9.5, False)):
        reference = analysis.eigenvalues(model, v)
        msg = node.drive(v, lambda m: same_eigenvalues(eigen_pairs(m)[0],
                                                       reference.eigenvalues))
        values, modes = eigen_pairs(msg)
        data, labels = multiarray(msg)
        assert data.shape == (model.size, 2) and labels[1] == 'part:re,im', labels
        assert modes == list(reference.modes), modes
        np.testing.assert_allclose(values, reference.eigenvalues, rtol=1e-9, atol=1e-12)
        node.wait_for_message('is_stable', lambda m: m.data is stable)
        node.wait_for_message(
            'stability_margin', lambda m: math.isclose(m.data, reference.margin,
                                                       rel_tol=1e-9, abs_tol=1e-12))
        jacobian = node.wait_for_message(
            'jacobian', lambda m: jacobian_is(m, model.jacobian(v)))
        labels = multiarray(jacobian)[1]
        assert label_names(labels[0]) == list(model.states), labels
        assert label_names(labels[1]) == list(model.states), labels
        level = b'\x00' if stable else b'\x01'
        status = node.wait_for_diagnostics(
            lambda s: s.level == level and diagnostic_values(s)['speed'] == '%.6f' % v)
        kv = diagnostic_values(status)
        assert kv['is_stable'] == str(stable).lower(), kv
        assert float(kv['stability_margin']) == pytest.approx(reference.margin, rel=1e-5)
        assert kv['stable_speed_ranges'] == '%.4f-%.4f m/s' % ranges.stable_ranges[0], kv
        assert float(kv['weave_speed']) == pytest.approx(ranges.weave_speed, abs=1e-6), kv
        assert float(kv['capsize_speed']) == pytest.approx(ranges.capsize_speed, abs=1e-6)
        expected_mode = 'none' if stable else reference.dominant_mode
        assert kv['dominant_unstable_mode'] == expected_mode, kv
        for key in ('dropped_non_finite', 'dropped_unusable', 'dropped_no_model'):
            assert key in kv, kv
    assert reference.dominant_mode == 'capsize'


def test_accepted_update_republishes_results_at_current_speed(node):
    """After an accepted update the results at the last speed come without a new speed."""
    model = model_for()
    reference = analysis.eigenvalues(model, 6.0)
    node.drive(6.0, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues))
    node.wait_for_message('is_stable', lambda m: m.data is False)
    start = {topic: node.count(topic) for topic in ('eigenvalues', 'is_stable',
                                                    'stable_speed_ranges')}
    assert node.set_parameter('handlebar.inertia_scale', 0.1).successful
    new = analysis.eigenvalues(model_for({'handlebar.inertia_scale': 0.1}), 6.0)
    node.wait_for_message('eigenvalues', lambda m: same_eigenvalues(
        eigen_pairs(m)[0], new.eigenvalues), after=start['eigenvalues'])
    node.wait_for_message('is_stable', lambda m: m.data is True, after=start['is_stable'])
    node.wait_for_message('stable_speed_ranges', lambda m: len(ranges_of(m)) == 1,
                          after=start['stable_speed_ranges'])
    node.wait_for_diagnostics(lambda s: s.level == b'\x00')


INVALID = [
    ('rear_body.mass', -1.0, 'rear_body.mass'),
    ('rear_body.mass', 0.0, 'rear_body.mass = 0.0 kg is refused (out of range)'),
    ('rear_body.mass', 'heavy', 'Wrong parameter type'),
    ('rear_body.mass', float('nan'), 'rear_body.mass'),
    ('geometry.fork_offset', float('inf'), 'geometry.fork_offset = inf m is refused'),
    ('geometry.fork_offset', float('nan'), '(not finite)'),
    ('handlebar.inertia', [0.42, 0.63, 0.23, -0.9],
     'handlebar.inertia = [0.42, 0.63, 0.23, -0.9] kg m^2 is refused: not positive definite'),
    ('rear_body.inertia', [1.0, 1.0, 5.0, 0.0], 'triangle inequality'),
    ('rear_body.inertia', [1.0, 2.0], '(2 numbers)'),
    ('rear_body.inertia', ['a', 'b'], 'Wrong parameter type'),
    ('front_wheel.torus_aspect_ratio', 1.0, 'torus_aspect_ratio must be a finite number in '
     '[0, 1)'),
    ('rear_wheel.torus_aspect_ratio', 1.5, 'out of range'),
    ('front_wheel.inertia', [0.1, 0.5], 'triangle inequality'),
    ('handlebar.inertia_scale', 0.0, 'handlebar.inertia_scale = 0.0 is refused'),
    ('suspension.enabled', 'yes', 'Wrong parameter type'),
    ('gravity', -9.81, 'gravity'),
    ('preset', 'unicycle', 'read-only'),
    ('sweep.v_max', -1.0, 'sweep.v_max'),
    ('sweep.step', 0.0, 'sweep.step must be a finite number > 0'),
    ('sweep.v_min', float('nan'), '(not finite)'),
    ('speed.message_type', 'Twist', 'must be one of'),
    ('speed.reliability', 'sometimes', 'must be one of'),
    ('speed.topic', 'not a topic!', 'not a valid topic name'),
    ('speed.timeout', -1.0, 'speed.timeout'),
    ('sweep.max_points', 5, 'read-only'),
    ('rider.model', 'mannequin', 'rider.model must be one of table, yeadon'),
    ('rider.measurements', 3.0, 'Wrong parameter type'),
    ('no.such.parameter', 1.0, "'no.such.parameter' is not declared by /escooter_stability"),
]


@pytest.mark.parametrize('name, value, reason', INVALID,
                         ids=['%s=%r' % (n, v) for n, v, _ in INVALID])
def test_invalid_update_is_refused_with_a_reason(node, name, value, reason):
    """A physically invalid or malformed value is refused; the old model stays."""
    before = node.count('stable_speed_ranges')
    current = node.get_parameters([name]) if name != 'no.such.parameter' else {}
    result = node.set_parameter(name, value)
    assert not result.successful, (name, value)
    assert reason in result.reason, (name, value, result.reason)
    if current:
        assert node.get_parameters([name]) == current
    assert node.count('stable_speed_ranges') == before


def test_no_equilibrium_is_refused_atomically(node):
    """Suspensions too soft to carry the load: refused, nothing applied."""
    result = node.set_atomically({'suspension.enabled': True,
                                  'rear_suspension.stiffness': 1.0})
    assert not result.successful
    assert 'no equilibrium' in result.reason, result.reason
    assert node.get_parameters(['suspension.enabled', 'rear_suspension.stiffness']) == {
        'suspension.enabled': False, 'rear_suspension.stiffness': 1202.18}


def test_yeadon_rider_bad_input_is_refused_and_a_good_one_applies(node):
    """A missing file or feet off the deck: refused, nothing applied; then a yeadon rider."""
    names = ['rider.model', 'rider.measurements', 'rider.feet_x']
    original = node.get_parameters(names)
    before = node.count('stable_speed_ranges')
    for changes, reason in (
            ({'rider.model': 'yeadon', 'rider.measurements': '/no/such/rider.txt'},
             'cannot be read'),
            ({'rider.model': 'yeadon', 'rider.feet_x': 0.9}, 'off the deck')):
        result = node.set_atomically(changes)
        assert not result.successful and reason in result.reason, result.reason
        assert node.get_parameters(names) == original
    assert node.count('stable_speed_ranges') == before
    changes = {'rider.model': 'yeadon', 'handlebar.inertia_scale': 0.1}
    assert node.set_atomically(changes).successful
    expected = analysis.stability(model_for(changes), 0.0, 10.0, 0.01).stable_ranges
    assert expected and expected != analysis.stability(
        model_for({'handlebar.inertia_scale': 0.1}), 0.0, 10.0, 0.01).stable_ranges
    node.wait_for_message('stable_speed_ranges',
                          lambda m: same_ranges(ranges_of(m), expected), after=before)


def test_atomic_update_is_all_or_nothing_and_rebuilds_once(node):
    """set_parameters_atomically applies all or none, with one model rebuild."""
    names = ['handlebar.inertia_scale', 'handlebar.mass', 'geometry.steer_axis_tilt']
    original = node.get_parameters(names)
    before = node.count('stable_speed_ranges')
    result = node.set_atomically({'handlebar.inertia_scale': 0.1, 'handlebar.mass': 8.0,
                                  'rear_body.mass': -5.0})
    assert not result.successful and 'rear_body.mass' in result.reason, result.reason
    assert node.get_parameters(names) == original
    assert node.count('stable_speed_ranges') == before

    changes = {'handlebar.inertia_scale': 0.1, 'handlebar.mass': 8.0,
               'geometry.steer_axis_tilt': 0.33}
    result = node.set_atomically(changes)
    assert result.successful, result.reason
    expected = analysis.stability(model_for(changes), 0.0, 10.0, 0.01).stable_ranges
    node.wait_for_message('stable_speed_ranges',
                          lambda m: same_ranges(ranges_of(m), expected), after=before)
    # A marker update after it: the ranges topic must carry exactly two messages.
    assert node.set_parameter('handlebar.inertia_scale', 1.0).successful
    node.wait_for_message('stable_speed_ranges', lambda m: ranges_of(m) == [],
                          after=before + 1)
    assert node.count('stable_speed_ranges') == before + 2
    assert node.get_parameters(names) == {'handlebar.inertia_scale': 1.0,
                                          'handlebar.mass': 8.0,
                                          'geometry.steer_axis_tilt': 0.33}


def test_set_parameters_applies_each_one_on_its_own(node):
    """set_parameters (not atomic): the valid one applies, the invalid one is refused."""
    results = node.set_parameters({'handlebar.inertia_scale': 0.1, 'rear_body.mass': -1.0})
    assert [r.successful for r in results] == [True, False], results
    assert node.get_parameters(['handlebar.inertia_scale', 'rear_body.mass']) == {
        'handlebar.inertia_scale': 0.1, 'rear_body.mass': 77.0}


def test_integer_values_are_accepted_for_doubles(node):
    """``ros2 param set ... rear_body.mass 80`` sends an integer: it is taken as 80.0."""
    result = node.set_parameter('rear_body.mass', 80)
    assert result.successful, result.reason
    result = node.set_parameter('rear_body.inertia', [14, 13, 1, 0])
    assert result.successful, result.reason
    assert node.get_parameters(['rear_body.mass', 'rear_body.inertia']) == {
        'rear_body.mass': 80.0, 'rear_body.inertia': (14.0, 13.0, 1.0, 0.0)}


def test_suspended_model_has_14_states(node):
    """With suspensions the node publishes 14 eigenvalues and a 14 x 14 Jacobian."""
    changes = {'suspension.enabled': True}
    assert node.set_parameter('suspension.enabled', True).successful
    model = model_for(changes)
    assert model.size == 14
    reference = analysis.eigenvalues(model, 4.0)
    msg = node.drive(4.0, lambda m: same_eigenvalues(eigen_pairs(m)[0],
                                                     reference.eigenvalues))
    assert eigen_pairs(msg)[1] == list(reference.modes)
    assert 'front_suspension' in reference.modes and 'rear_suspension' in reference.modes
    node.wait_for_message('jacobian', lambda m: multiarray(m)[0].shape == (14, 14))


@pytest.mark.parametrize('message_type, topic', [
    ('Float64', 'speed'), ('Odometry', 'odom'), ('TwistStamped', '/vehicle/speed')])
def test_speed_message_types_and_topics(node, message_type, topic):
    """speed.message_type and speed.topic switch the speed input at run time."""
    result = node.set_atomically({'speed.message_type': message_type, 'speed.topic': topic})
    assert result.successful, result.reason
    reference = analysis.eigenvalues(model_for(), 7.25)
    full = topic if topic.startswith('/') else '/' + topic
    node.drive(7.25, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues),
               message_type=message_type, topic=full)


def test_sweep_service_publishes_the_sweep(node):
    """``~/sweep``: eigenvalues [speeds, modes, 2] with labels, speeds, a summary line."""
    assert node.set_atomically({'handlebar.inertia_scale': 0.1, 'sweep.step': 0.05,
                                'sweep.v_max': 12.0}).successful
    before = node.count('sweep/eigenvalues'), node.count('sweep/speeds')
    response = node.call('sweep')
    assert response.success, response.message
    assert '\n' not in response.message
    model = model_for({'handlebar.inertia_scale': 0.1})
    expected = analysis.stability(model, 0.0, 12.0, 0.05)
    (lo, hi), = expected.stable_ranges
    assert 'stable speed ranges: %.4f-%.4f m/s' % (lo, hi) in response.message, (
        response.message)
    assert 'weave speed %.6f' % expected.weave_speed in response.message
    grid = analysis.speed_grid(0.0, 12.0, 0.05)
    reference = analysis.sweep(model, grid)
    msg = node.wait_for_message('sweep/eigenvalues', after=before[0])
    data, labels = multiarray(msg)
    assert data.shape == (len(grid), model.size, 2), data.shape
    assert labels[0] == 'speed' and labels[2] == 'part:re,im', labels
    assert label_names(labels[1]) == list(reference.modes), labels
    np.testing.assert_allclose(data[..., 0] + 1j * data[..., 1], reference.eigenvalues,
                               rtol=1e-9, atol=1e-12)
    speeds = node.wait_for_message('sweep/speeds', after=before[1])
    np.testing.assert_allclose(multiarray(speeds)[0], grid, rtol=0, atol=1e-12)


def test_sweep_above_the_cap_is_refused(node):
    """A sweep with more speeds than sweep.max_points is refused with a reason."""
    assert node.set_parameter('sweep.step', 1e-5).successful
    before = node.count('sweep/eigenvalues')
    response = node.call('sweep')
    assert not response.success
    assert 'exceed the cap sweep.max_points = %d' % SWEEP_CAP in response.message, response
    assert node.count('sweep/eigenvalues') == before


def test_long_sweep_does_not_block_speed_or_parameters(node):
    """While a long sweep runs, speeds and parameter services are still served."""
    assert node.set_atomically({'sweep.v_max': 10.0, 'sweep.step': 1e-4}).successful
    model = model_for()
    publisher = node.speed_publisher()
    future = node.call_async('sweep')
    sent = time.monotonic()
    served = []
    v = 3.0
    while not future.done() and time.monotonic() - sent < 60:
        v += 0.001
        reference = analysis.eigenvalues(model, v)
        start = node.count('eigenvalues')
        publisher.publish(node.speed_message(v))
        try:
            node.wait_for_message('eigenvalues', lambda m: same_eigenvalues(
                eigen_pairs(m)[0], reference.eigenvalues), timeout=2.0, after=start)
        except AssertionError:
            continue  # a best-effort sample lost: try the next speed
        result = node.set_parameter('speed.timeout', 0.0)
        assert result.successful, result.reason
        served.append(time.monotonic())
    assert future.done(), 'the sweep did not finish within 60 s'
    finished = time.monotonic()
    assert future.result().success, future.result().message
    during = [t for t in served if t < finished - 0.05]
    assert len(during) >= 3, (
        'only %d speed + parameter round trips while the sweep ran for %.2f s'
        % (len(during), finished - sent))


def test_late_subscriber_gets_the_latest_results(node):
    """A subscriber that joins late receives the latest results (transient_local)."""
    assert node.set_parameter('handlebar.inertia_scale', 0.1).successful
    model = model_for({'handlebar.inertia_scale': 0.1})
    reference = analysis.eigenvalues(model, 5.5)
    node.drive(5.5, lambda m: same_eigenvalues(eigen_pairs(m)[0], reference.eigenvalues))
    node.wait_for_message('jacobian', lambda m: jacobian_is(m, model.jacobian(5.5)))
    assert node.call('sweep').success
    late = StabilityClient(name='late_subscriber')
    try:
        msg = late.wait_for_message('eigenvalues', timeout=15.0)
        assert same_eigenvalues(eigen_pairs(msg)[0], reference.eigenvalues)
        assert late.wait_for_message('is_stable').data is True
        assert late.wait_for_message('stability_margin').data == pytest.approx(
            reference.margin, rel=1e-9)
        np.testing.assert_allclose(multiarray(late.wait_for_message('jacobian'))[0],
                                   model.jacobian(5.5), rtol=1e-12, atol=1e-12)
        ranges = ranges_of(late.wait_for_message('stable_speed_ranges'))
        assert len(ranges) == 1 and abs(ranges[0][0] - 4.56) < 0.01, ranges
        assert multiarray(late.wait_for_message('sweep/eigenvalues'))[0].shape == (
            1001, 10, 2)
        assert len(late.wait_for_message('sweep/speeds').data) == 1001
        assert late.count('eigenvalues') == 1
    finally:
        late.close()


def test_survives_a_storm_of_bad_parameters_and_messages(node):
    """Thousands of bad parameter requests and speed messages; correct answers after."""
    assert node.set_parameter('handlebar.inertia_scale', 0.1).successful
    bad = [('rear_body.mass', -1.0), ('rear_body.mass', 0.0), ('rear_body.mass', 'x'),
           ('handlebar.inertia', [1.0, 1.0, 1.0, 5.0]), ('gravity', float('nan')),
           ('front_wheel.torus_aspect_ratio', 1.0), ('preset', 'none'),
           ('sweep.step', -1.0), ('speed.message_type', 'Imu'), ('rear_body.com', [1.0]),
           ('geometry.fork_offset', float('inf')), ('suspension.enabled', 3)]
    futures = []
    refused = 0
    for i in range(40):
        # 50 bad parameters per request: 2000 in all.
        request = node.clients['set_parameters'].srv_type.Request()
        request.parameters = [to_parameter_msg(*bad[(i + j) % len(bad)]) for j in range(50)]
        futures.append(node.call_async('set_parameters', request))
        atomic = node.clients['set_parameters_atomically'].srv_type.Request()
        atomic.parameters = [to_parameter_msg('suspension.enabled', True),
                             to_parameter_msg('front_suspension.stiffness', 10.0)]
        futures.append(node.call_async('set_parameters_atomically', atomic))
    node.wait_until(lambda: all(f.done() for f in futures), 60.0,
                    'the answers to 80 storm requests')
    for f in futures:
        response = f.result()
        results = response.results if hasattr(response, 'results') else [response.result]
        assert not any(r.successful for r in results)
        refused += len(results)
    assert refused == 40 * 51
    # The speed storm, in two phases: every message the node reads (best effort: some may
    # be lost under load, never counted) must be accounted for. Between two diagnostics
    # snapshots, each taken once a sentinel speed is answered (the node handles speeds in
    # order), speed_messages = dropped + superseded + answered, and only the sentinels
    # (finite, answerable) can be answered.
    model = model_for({'handlebar.inertia_scale': 0.1})
    publisher = node.speed_publisher()
    counters = ('speed_messages', 'speeds_superseded', 'dropped_non_finite',
                'dropped_unusable', 'dropped_out_of_range', 'dropped_no_model')

    def settle(v):
        """Publish sentinel ``v`` until answered; return (counters shown at v, sent)."""
        reference = analysis.eigenvalues(model, v)
        start, diagnostics = node.count('eigenvalues'), node.count('diagnostics')
        deadline = time.monotonic() + 10.0
        sent = 0
        while True:
            publisher.publish(node.speed_message(v))
            sent += 1
            try:
                node.wait_for_message('eigenvalues', lambda m: same_eigenvalues(
                    eigen_pairs(m)[0], reference.eigenvalues), timeout=0.2, after=start)
                break
            except AssertionError:
                assert time.monotonic() < deadline, 'sentinel %r m/s not answered' % v
        status = node.wait_for_diagnostics(
            lambda s: diagnostic_values(s)['speed'] == '%.6f' % v, after=diagnostics)
        kv = diagnostic_values(status)
        return {key: int(kv[key]) for key in counters}, sent, status

    def storm(values, count):
        for i in range(count):
            publisher.publish(node.speed_message(values[i % len(values)]))
            if i % 100 == 99:
                time.sleep(0.01)  # let the node drain its queue: best effort, depth 100

    before, sent_before, _ = settle(4.75)
    # Phase 1: 2250 non-finite speeds; each one read is dropped as non-finite.
    storm((float('nan'), float('inf'), -float('inf')), 2250)
    after, sent, _ = settle(5.0)
    d = {key: after[key] - before[key] for key in counters}
    sentinels_read = d['speed_messages'] - d['dropped_non_finite']
    assert 1 <= sentinels_read <= sent_before + sent, d
    assert d['dropped_unusable'] == d['dropped_no_model'] == d['dropped_out_of_range'] == 0, d
    assert 1 <= d['dropped_non_finite'] <= 2250, d
    assert d['speeds_superseded'] <= sentinels_read - 1, d
    # Phase 2: 750 finite speeds above speed.max (1e300 m/s); each one read is dropped as
    # out of range (before it could be superseded), and at least one is dropped.
    storm((1e300,), 750)
    diagnostics = node.count('diagnostics')
    deadline = time.monotonic() + 10.0
    while True:
        publisher.publish(node.speed_message(1e300))
        try:
            node.wait_for_diagnostics(
                lambda s: int(diagnostic_values(s)['dropped_out_of_range'])
                > after['dropped_out_of_range'], timeout=0.2, after=diagnostics)
            break
        except AssertionError:
            assert time.monotonic() < deadline, 'no 1e300 m/s speed dropped as out of range'
    final, sent_final, status = settle(5.25)
    d = {key: final[key] - after[key] for key in counters}
    answered = d['speed_messages'] - d['dropped_out_of_range'] - d['speeds_superseded']
    assert 1 <= answered <= sent + sent_final, d
    assert d['dropped_non_finite'] == d['dropped_no_model'] == d['dropped_unusable'] == 0, d
    assert d['dropped_out_of_range'] >= 1, d
    kv = diagnostic_values(status)
    assert status.level == b'\x00', kv  # self-stable at 5.25 m/s, as before the storm
    assert int(kv['parameters_refused']) >= 40, kv
    values = node.get_parameters(['rear_body.mass', 'suspension.enabled', 'preset'])
    assert values == {'rear_body.mass': 77.0, 'suspension.enabled': False,
                      'preset': 'seat-exs-es2'}
    result = node.set_parameter('handlebar.inertia_scale', 1.0)
    assert result.successful, result.reason
    node.wait_for_message('stable_speed_ranges', lambda m: ranges_of(m) == [],
                          after=node.count('stable_speed_ranges') - 1)


def test_sigterm_exits_0_after_all_of_the_above(node_process, client):
    """The module's node, after everything, exits with 0 on SIGTERM, no traceback."""
    assert node_process.poll() is None, node_process.log_path.read_text()
    node_process.send_signal(signal.SIGTERM)
    code = node_process.wait(timeout=30)
    output = node_process.log_path.read_text()
    assert code == 0, output
    assert 'Traceback' not in output, output


def test_speed_message_types_are_the_specs_choices():
    """The node reads exactly the message types its speed.message_type spec allows."""
    from escooter_stability.ros.core.stability_config import SPEED_MESSAGE_TYPES
    from escooter_stability.ros.speed_subscription import SPEED_TYPES
    assert list(SPEED_TYPES) == list(SPEED_MESSAGE_TYPES)
    for name, (msg_type, _) in SPEED_TYPES.items():
        assert SPEED_MESSAGE_TYPES[name].startswith(msg_type.__module__.split('.')[0]), name
