"""exploration/chunks.py: one chunk's table against stability() sample by sample."""

import math
from pathlib import Path
import shutil
import subprocess
import sys
import textwrap

import escooter_stability
from escooter_stability.analysis import stability
from escooter_stability.exploration.chunks import (COLUMNS, evaluate_chunk, model_sources,
                                                   model_version, RunSpec)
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


#: Files the batched exploration path runs, named here independently of model_sources.
BATCHED_PATH = ('model/_generated.py', 'model/_generated_batched.py', 'model/batched.py',
                'model/parameter_columns.py', 'model/linearization.py',
                'analysis/batched/stability.py', 'analysis/batched/polynomials.py',
                'analysis/batched/tracking.py', 'analysis/batched/grid.py',
                'analysis/polynomials.py', 'analysis/boundaries.py', 'analysis/tracking.py',
                'parameters.py', 'exploration/chunks.py', 'exploration/sampling.py')


def test_model_version_changes_with_each_file_of_the_batched_path(tmp_path):
    package = Path(escooter_stability.__file__).resolve().parent
    copy = tmp_path / 'escooter_stability'
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns('__pycache__'))
    before = model_version(copy)
    assert before == model_version(package)  # the hash is of contents, not of locations
    for rel in BATCHED_PATH:
        f = copy / rel
        text = f.read_bytes()
        f.write_bytes(text + b'\n# changed\n')
        assert model_version(copy) != before, rel
        f.write_bytes(text)
    assert model_version(copy) == before


def test_model_sources_hold_every_package_module_a_chunk_loads():
    """Run chunks (rigid and suspended) in a fresh interpreter; list the modules it loaded."""
    code = textwrap.dedent("""
        import sys
        import numpy as np
        from escooter_stability.exploration.chunks import evaluate_chunk, RunSpec
        from escooter_stability.exploration.sampling import parse_vary
        from escooter_stability.parameters import preset
        for changes in ((), (('suspension.enabled', True),)):
            base = preset('seat-exs-es2', **dict(changes))
            axes = (parse_vary('handlebar.inertia_scale=0.05:1.5', base),)
            spec = RunSpec(preset='seat-exs-es2', changes=changes, axes=axes, v_min=0.0,
                           v_max=10.0, step=0.05)
            frame = evaluate_chunk(spec, 0, np.array([[0.5], [1.0]]))
            assert frame['valid'].tolist() == [True, True]
        print(' '.join(sorted(getattr(m, '__file__', None) or ''
                              for n, m in list(sys.modules.items())
                              if n.split('.')[0] == 'escooter_stability')))
    """)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=300).stdout
    loaded = {Path(f).resolve() for f in out.split()}
    sources = set(model_sources())
    names = {str(f) for f in loaded}
    assert any(n.endswith('_generated_batched.py') for n in names)
    assert any(n.endswith('model/_generated.py') for n in names)
    assert loaded <= sources, sorted(str(f) for f in loaded - sources)
