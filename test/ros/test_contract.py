"""
The node-client contract: the layouts (the docs' decoded examples), encoders and decoders.

Every layout is encoded and decoded again (round trip), and decoded independently from
the strides alone (:func:`decode`) as a subscriber in another language would.
"""

from types import SimpleNamespace

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.ros.contract import array_of
from escooter_stability.ros.contract import DIAGNOSTICS_TOPIC
from escooter_stability.ros.contract import eigen_layout
from escooter_stability.ros.contract import eigenvalues_message
from escooter_stability.ros.contract import eigenvalues_of
from escooter_stability.ros.contract import find_status
from escooter_stability.ros.contract import jacobian_layout
from escooter_stability.ros.contract import jacobian_message
from escooter_stability.ros.contract import jacobian_of
from escooter_stability.ros.contract import label_names
from escooter_stability.ros.contract import labelled
from escooter_stability.ros.contract import LATCHED_QOS
from escooter_stability.ros.contract import latched_qos
from escooter_stability.ros.contract import node_topic
from escooter_stability.ros.contract import ranges_message
from escooter_stability.ros.contract import ranges_of
from escooter_stability.ros.contract import RESULT_TOPICS
from escooter_stability.ros.contract import SIMULATION_STATUS
from escooter_stability.ros.contract import status_name
from escooter_stability.ros.contract import status_of
from escooter_stability.ros.contract import sweep_messages
from escooter_stability.ros.contract import sweep_of
from escooter_stability.ros.contract import TURN_LAYOUT
from escooter_stability.ros.contract import turn_message
from escooter_stability.ros.contract import turn_of
from escooter_stability.ros.contract import TURN_QUANTITIES
from escooter_stability.ros.contract import vector_layout
from escooter_stability.ros.contract import vector_of
from escooter_stability.ros.diagnostics import diagnostic_array
import numpy as np
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Float64MultiArray


def dims(layout):
    """Return [(label, size, stride)] of a layout."""
    return [(d.label, d.size, d.stride) for d in layout.dim]


def decode(msg):
    """Decode with the layout only, as a subscriber would: strides index the flat data."""
    shape = [d.size for d in msg.layout.dim]
    strides = [d.stride for d in msg.layout.dim]
    data = np.asarray(msg.data, dtype=float)
    out = np.empty(shape)
    for index in np.ndindex(*shape):
        # Row-major: stride of dimension k is the size of the block under one index.
        flat = sum(i * (strides[k + 1] if k + 1 < len(strides) else 1)
                   for k, i in enumerate(index))
        out[index] = data[flat]
    return out


def test_ranges_layout_and_empty():
    msg = ranges_message([(4.562, 9.1819)])
    assert dims(msg.layout) == [('range', 1, 2), ('bound:low,high', 2, 2)]
    assert list(msg.data) == [4.562, 9.1819]
    empty = ranges_message([])
    assert dims(empty.layout) == [('range', 0, 0), ('bound:low,high', 2, 2)]
    assert len(empty.data) == 0


def test_jacobian_and_eigenvalue_layouts_name_rows_and_columns():
    states = ('x_b', 'phi_b', 'delta')
    assert dims(jacobian_layout(states)) == [
        ('row:x_b,phi_b,delta', 3, 9), ('column:x_b,phi_b,delta', 3, 3)]
    assert dims(eigen_layout(('weave', 'weave', 'capsize'))) == [
        ('mode:weave,weave,capsize', 3, 6), ('part:re,im', 2, 2)]


def test_sweep_messages_decode_to_the_sweep():
    """docs/ros.md's example: ES2, alpha = 0.1, speeds 4 and 5 m/s; weave unstable at 4."""
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    sweep = analysis.sweep(model, [4.0, 5.0])
    msg, speeds = sweep_messages(sweep)
    n = model.size
    assert dims(msg.layout) == [('speed', 2, 4 * n), ('mode:' + ','.join(sweep.modes), n, 2 * n),
                                ('part:re,im', 2, 2)]
    assert dims(speeds.layout) == [('speed', 2, 2)] and list(speeds.data) == [4.0, 5.0]
    values = decode(msg)
    np.testing.assert_array_equal(values[..., 0] + 1j * values[..., 1], sweep.eigenvalues)
    weave = list(sweep.modes).index('weave')
    assert values[0, weave, 0] > 0 > values[1, weave, 0]  # self-stable from 4.56 m/s


# -- round trips: every encoder's message decodes to what it was made of ----------------
def test_eigenvalues_round_trip():
    modes = ('weave', 'weave', 'capsize', 'castering')
    values = np.array([-1 + 2j, -1 - 2j, 0.5 + 0j, -3.25 + 0j])
    msg = eigenvalues_message(modes, values)
    assert dims(msg.layout) == dims(eigen_layout(modes))
    assert eigenvalues_of(msg) == list(zip(modes, values))
    np.testing.assert_array_equal(decode(msg)[:, 0] + 1j * decode(msg)[:, 1], values)


def test_eigenvalues_of_the_node_model_round_trip():
    """The node's own answer (model at 5 m/s) decodes to the analysis API's eigenvalues."""
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    result = analysis.eigenvalues(model, 5.0)
    decoded = eigenvalues_of(eigenvalues_message(result.modes, result.eigenvalues))
    assert [name for name, _ in decoded] == list(result.modes)
    np.testing.assert_array_equal([z for _, z in decoded], result.eigenvalues)


def test_jacobian_round_trip():
    states = ('x_b', 'phi_b', 'delta')
    jacobian = np.arange(9.0).reshape(3, 3) / 7.0
    values, names = jacobian_of(jacobian_message(states, jacobian))
    np.testing.assert_array_equal(values, jacobian)
    np.testing.assert_array_equal(decode(jacobian_message(states, jacobian)), jacobian)
    assert names == list(states)


def test_ranges_round_trip():
    for ranges in ([], [(4.562, 9.1819)], [(0.5, 1.25), (3.0, 7.75)]):
        assert ranges_of(ranges_message(ranges)) == ranges


def test_turn_and_vector_round_trip():
    turn = SimpleNamespace(lean=0.125, steer=-0.0625, steer_torque=1.5, curvature=0.02)
    msg = turn_message(turn)
    assert dims(msg.layout) == dims(TURN_LAYOUT) == [
        ('quantity:lean,steer,steer_torque,curvature', 4, 4)]
    assert turn_of(msg) == {name: getattr(turn, name) for name in TURN_QUANTITIES}
    reused = turn_message(turn, msg)
    assert reused is msg
    layout = vector_layout('gain', ('k_p', 'k_i'))
    vector = Float64MultiArray(layout=layout, data=[2.0, 0.5])
    assert vector_of(vector) == {'k_p': 2.0, 'k_i': 0.5}


def test_sweep_round_trip():
    model = LinearizedModel(preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}))
    sweep = analysis.sweep(model, [4.0, 5.0, 6.5])
    speeds, modes, eigenvalues = sweep_of(*sweep_messages(sweep))
    np.testing.assert_array_equal(speeds, sweep.speeds)
    assert modes == list(sweep.modes)
    np.testing.assert_array_equal(eigenvalues, sweep.eigenvalues)


def test_array_of_and_labels():
    msg = jacobian_message(('a', 'b'), np.eye(2))
    values, labels = array_of(msg)
    assert values.shape == (2, 2) and labels == ['row:a,b', 'column:a,b']
    assert label_names('mode:weave,capsize') == ['weave', 'capsize']
    assert label_names('range') == [] and labelled('range', ()) == 'range'
    assert label_names(labelled('mode', ('a', 'b'))) == ['a', 'b']


# -- the rest of the contract: QoS, topics, status name ---------------------------------
def test_latched_qos_and_topics():
    for qos in (LATCHED_QOS, latched_qos(1000)):
        assert qos.history == HistoryPolicy.KEEP_LAST
        assert qos.reliability == ReliabilityPolicy.RELIABLE
        assert qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert LATCHED_QOS.depth == 1 and latched_qos(1000).depth == 1000
    assert list(RESULT_TOPICS) == [
        'eigenvalues', 'is_stable', 'stability_margin', 'jacobian', 'stable_speed_ranges',
        'turn', 'sweep/eigenvalues', 'sweep/speeds']
    assert node_topic('/escooter_stability', 'sweep/speeds') == '/escooter_stability/sweep/speeds'
    assert DIAGNOSTICS_TOPIC == '/diagnostics'


def test_status_name_round_trip():
    """The node names its status by its base name; a client finds it by the full name."""
    for node in ('escooter_stability', '/escooter_stability', '/ns/escooter_stability/'):
        assert status_name(node) == 'escooter_stability: self-stability'
    assert status_name('escooter_sim', SIMULATION_STATUS) == 'escooter_sim: simulation'
    stamp = Time(sec=1, nanosec=2)
    mine = diagnostic_array(stamp, 'WARN', status_name('escooter_stability'), 'slow',
                            'hw', [('speed', '5.000000')])
    other = diagnostic_array(stamp, 'OK', status_name('escooter_sim', SIMULATION_STATUS),
                             'ok', 'hw', [])
    both = DiagnosticArray(status=list(other.status) + list(mine.status))
    status = find_status(both, '/ns/escooter_stability')
    assert status_of(status) == (1, 'slow', {'speed': '5.000000'})
    assert find_status(other, '/escooter_stability') is None
