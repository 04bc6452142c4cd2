"""The array topics' layouts: the README's decoded examples, built by the node's code."""

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.ros.contract import eigen_layout
from escooter_stability.ros.contract import jacobian_layout
from escooter_stability.ros.contract import ranges_message
from escooter_stability.ros.contract import sweep_messages
import numpy as np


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
    """The README example: ES2, alpha = 0.1, speeds 4 and 5 m/s; weave unstable at 4."""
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
