"""exploration/chunks.py: one chunk's table against stability() sample by sample."""

import math

from escooter_stability.analysis import stability
from escooter_stability.exploration.chunks import COLUMNS, evaluate_chunk, RunSpec
from escooter_stability.exploration.sampling import parameter_sets, parse_vary
from escooter_stability.model import LinearizedModel, ModelError
from escooter_stability.parameters import preset
import numpy as np


def test_chunk_rows_are_the_one_set_results():
    base = preset('seat-exs-es2', **{'suspension.enabled': True})
    axes = (parse_vary('handlebar.inertia_scale=0.05:1.5', base),
            parse_vary('rear_suspension.stiffness=1:1500', base),
            parse_vary('rear_body.inertia[3]=-0.5:5', base))
    rng = np.random.default_rng(2)
    values = np.column_stack([rng.uniform(0.05, 1.5, 30), rng.uniform(1, 1500, 30),
                              rng.uniform(-0.5, 5, 30)])
    values[0, 1] = 20.0  # springs too soft to carry the rider: no equilibrium
    values[1, 2] = 5.0  # Ixx Izz < Ixz^2: not an inertia tensor
    spec = RunSpec(preset='seat-exs-es2', changes=(('suspension.enabled', True),),
                   axes=axes, v_min=0.0, v_max=10.0, step=0.01)
    frame = evaluate_chunk(spec, 100, values)
    assert list(frame.columns) == ['sample'] + [a.name for a in axes] + list(COLUMNS)
    assert frame['sample'].tolist() == list(range(100, 130))
    sets, reasons = parameter_sets(base, axes, values)
    kinds = set()
    for i, row in frame.iterrows():
        assert np.array_equal(row[[a.name for a in axes]].to_numpy(float), values[i])
        if sets[i] is None:
            kinds.add('parameters')
            assert not row['valid'] and row['reason'] == reasons[i]
            continue
        try:
            ref = stability(LinearizedModel(sets[i]))
        except ModelError as exc:
            kinds.add('model')
            assert not row['valid'] and row['reason'] == str(exc)
            continue
        kinds.add('valid')
        assert row['valid'] and row['reason'] == ''
        assert row['n_ranges'] == len(ref.stable_ranges)
        assert np.allclose(row['range_low'], [a for a, _ in ref.stable_ranges], atol=1e-11)
        assert np.allclose(row['range_high'], [b for _, b in ref.stable_ranges], atol=1e-11)
        widths = [b - a for a, b in ref.stable_ranges]
        assert math.isclose(row['widest_width'], max(widths, default=0.0), abs_tol=2e-11)
        assert math.isclose(row['total_width'], sum(widths), abs_tol=2e-11)
        assert row['self_stable'] == bool(ref.stable_ranges)
        for name in ('weave_speed', 'capsize_speed'):
            want = getattr(ref, name)
            assert (math.isnan(row[name]) if want is None
                    else math.isclose(row[name], want, abs_tol=1e-11))
    assert kinds == {'parameters', 'model', 'valid'}
