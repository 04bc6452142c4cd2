"""
The node's defects of issue 25 (15, 16, 17, 18), each on an in-process rclpy node.

Every test is named after the defect it shows; each failed on the main branch before
the fix. The node runs in a context of its own; no other participant is involved.
"""

import time

from escooter_stability.ros import simulator_node
from escooter_stability.ros import stability_node
from escooter_stability.ros.process import StartupError
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions


@pytest.fixture
def make_node():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    made = []

    def make(kind=stability_node.StabilityNode, **kwargs):
        made.append(kind(context=context, start_parameter_services=False, **kwargs))
        return made[-1]
    yield make
    for n in made:
        n.destroy_node()
    rclpy.try_shutdown(context=context)


def test_defect15_first_turn_was_answered_straight_and_never_again(make_node):
    """The first Odometry turn while the table builds is answered again once it is ready."""
    node = make_node(parameter_overrides=[
        Parameter('speed.message_type', value='Odometry'),
        Parameter('handlebar.inertia_scale', value=0.1),
        Parameter('turning.min_speed', value=5.0), Parameter('sweep.v_max', value=7.0),
        Parameter('turning.speed_step', value=2.0)])  # a small table: 5 and 7 m/s
    turns = []
    publish_turn = node._out.publish_turn
    node._out.publish_turn = lambda turn: (turns.append(turn), publish_turn(turn))
    v, yaw = 6.0, 6.0 / 20.0  # a 20 m radius turn at 6 m/s: 1.8 m/s^2
    node._answer(v, yaw)
    assert turns == [] and node._answers.result.__class__.__name__ == 'EigenResult'
    deadline = time.monotonic() + 60.0
    while node._turns.status != 'ready':
        assert time.monotonic() < deadline, node._turns.status
        time.sleep(0.05)
    deadline = time.monotonic() + 5.0
    while not turns:
        assert time.monotonic() < deadline, 'the turn was not answered when the table was ready'
        time.sleep(0.01)
    assert node._answers.result is turns[-1]
    assert node._turns.last == 'steady turn'


def test_defect16_sweep_v_min_above_v_max_blamed_sweep_v_max(make_node):
    node = make_node()
    result = node.set_parameters_atomically([Parameter('sweep.v_min', value=20.0)])
    assert not result.successful
    assert result.reason.startswith('sweep.v_min = 20.0 m/s is refused'), result.reason
    result = node.set_parameters_atomically([Parameter('sweep.v_max', value=-1.0)])
    assert result.reason.startswith('sweep.v_max = -1.0 m/s is refused'), result.reason


def test_defect17_undeclared_parameter_gave_an_empty_list(make_node):
    from escooter_stability.ros import parameter_declarations as rp
    from escooter_stability.ros.core import stability_config as nc
    node = make_node()
    specs = {s.name: s for s in nc.node_specs()}
    refuse = rp.refusal
    for atomic in (True, False):
        result = rp.set_request(node, [Parameter('rear_body.mas', value=80.0)], atomic,
                                specs, refuse)
        result = result if atomic else result[0]
        assert not result.successful
        assert "'rear_body.mas' is not declared by /escooter_stability" in result.reason
        assert 'did you mean rear_body.mass' in result.reason, result.reason
        assert '[]' not in result.reason


def test_defect18_out_of_range_start_value_exited_with_rclpys_text(make_node):
    """-p rear_body.mass:=-5 keeps the node up in ERROR, with the spec's reason."""
    node = make_node(parameter_overrides=[Parameter('rear_body.mass', value=-5.0)])
    level, message = node._status()
    assert level == 'ERROR' and 'rear_body.mass = -5' in message, message
    assert 'given at start' in message and '\n' not in message, message
    assert node.get_parameter('rear_body.mass').value == 77.0  # the preset's
    node._answer(5.0)
    assert node._counts['dropped_no_model'] == 1
    assert node.set_parameters_atomically([Parameter('rear_body.mass', value=80.0)]).successful
    assert node._status()[0] != 'ERROR' or 'no speed' in node._status()[1]
    assert node._model_error is None


def test_defect18_out_of_range_start_sweep_value_is_a_one_line_startup_error(make_node):
    with pytest.raises(StartupError, match=r'^given at start: sweep\.max_points = 1 '):
        make_node(parameter_overrides=[Parameter('sweep.max_points', value=1)])
    with pytest.raises(StartupError, match=r'^given at start: initial_speed = 31'):
        make_node(simulator_node.SimulatorNode,
                  parameter_overrides=[Parameter('initial_speed', value=31.0)])


def test_defect18_unknown_start_name_was_silently_ignored(make_node, caplog):
    from escooter_stability.ros import parameter_declarations as rp
    node = make_node(parameter_overrides=[Parameter('foo', value=1),
                                          Parameter('rear_body.mas', value=80.0)])
    unknown = rp.unknown_overrides(node)
    assert unknown[0] == 'foo' and len(unknown) == 2, unknown
    assert unknown[1].startswith('rear_body.mas (did you mean rear_body.mass'), unknown
