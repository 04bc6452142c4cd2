"""
The parameter layer both nodes share (:mod:`escooter_stability.ros.parameter_callbacks`).

An rclpy stability_node in a context of its own (no other participant is involved):
declaration from the preset, the start-up type check, and one validation and
one application per request.
"""

from escooter_stability.parameters import preset
from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros import simulator_node
from escooter_stability.ros import stability_node
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.parameter_callbacks import NodeParameters
from escooter_stability.ros.process import StartupError
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

SPECS = nc.MODEL_SPECS + nc.ANALYSIS_SPECS + nc.TURNING_SPECS


@pytest.fixture
def make_node():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    made = []

    def make(**kwargs):
        made.append(rclpy.create_node('node_parameters_test', context=context,
                                      start_parameter_services=False, **kwargs))
        return made[-1]
    yield make
    for n in made:
        n.destroy_node()
    rclpy.try_shutdown(context=context)


def test_both_nodes_share_the_startup_error():
    assert stability_node.StartupError is simulator_node.StartupError is StartupError


def test_declared_from_the_chosen_preset(make_node):
    n = make_node(parameter_overrides=[Parameter('preset', value='meijaard2007-bicycle'),
                                       Parameter('rear_body.mass', value=90)])
    layer = NodeParameters(n, SPECS, nc.node_specs())
    bicycle = preset('meijaard2007-bicycle').as_dict()
    assert layer.values['preset'] == 'meijaard2007-bicycle'
    assert layer.values['rear_body.mass'] == 90.0  # an integer at start is taken for 90.0
    assert layer.values['rear_wheel.inertia'] == tuple(bicycle['rear_wheel.inertia'])
    assert n.get_parameter('front_wheel.mass').value == bicycle['front_wheel.mass']
    assert set(layer.specs) == {s.name for s in nc.node_specs()}
    assert set(layer.types) == {s.name for s in nc.node_specs()}


@pytest.mark.parametrize('override', [Parameter('rear_body.mass', value='heavy'),
                                      Parameter('preset', value='no-such-preset')])
def test_a_wrong_start_value_is_a_startup_error(make_node, override):
    n = make_node(parameter_overrides=[override])
    with pytest.raises(StartupError, match=override.name.replace('.', r'\.')
                       if override.name != 'preset' else 'unknown preset'):
        NodeParameters(n, SPECS, nc.node_specs())


def test_one_validation_and_one_application_per_request(make_node):
    n = make_node()
    layer = NodeParameters(n, SPECS, nc.node_specs())
    validated, applied, errors = [], [], []

    def validate(changes):
        validated.append(changes)
        if changes.get('rear_body.mass', 1.0) > 1000.0:
            return None, rp.refusal('rear_body.mass  is\n too large')
        return object(), None
    layer.start(validate, lambda built, names: applied.append((built, names)),
                on_error=lambda where, e: errors.append(where), services=False)
    result = n.set_parameters_atomically([Parameter('rear_body.mass', value=80),
                                          Parameter('sweep.v_max', value=12.0)])
    assert result.successful, result.reason
    assert validated == [{'rear_body.mass': 80.0, 'sweep.v_max': 12.0}]
    (built, names), = applied
    assert names == {'rear_body.mass', 'sweep.v_max'}
    assert n.get_parameter('rear_body.mass').value == 80.0
    result = n.set_parameters_atomically([Parameter('rear_body.mass', value=2000.0)])
    assert not result.successful and result.reason == 'rear_body.mass is too large'
    assert len(validated) == 2 and len(applied) == 1
    assert n.get_parameter('rear_body.mass').value == 80.0
    assert errors == []


def test_a_failing_application_is_reported_not_raised(make_node):
    n = make_node()
    layer = NodeParameters(n, SPECS, nc.node_specs())
    errors = []

    def apply(built, names):
        raise RuntimeError('bug')
    layer.start(lambda changes: (changes, None), apply,
                on_error=lambda where, e: errors.append((where, str(e))), services=False)
    assert n.set_parameters_atomically([Parameter('sweep.step', value=0.02)]).successful
    assert errors == [('_apply_parameters', 'bug')]
