"""
The node's services without ROS (:mod:`escooter_stability.ros.core.services`).

The sweep of the Meijaard et al. (2007) benchmark bicycle must find its
published weave and capsize speeds (``test/support/meijaard2007.py``, Table 2).
"""

from types import SimpleNamespace

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.ros.core import services as sv
from escooter_stability.ros.core.stability_config import ANALYSIS_SPECS
from escooter_stability.ros.core.stability_config import Config
import pytest
from support import meijaard2007 as mj

V_W, V_C = mj.PUBLISHED['v_w'], mj.PUBLISHED['v_c']
BICYCLE = LinearizedModel(preset('meijaard2007-bicycle'))


def config(**changes):
    values = {s.name: s.default for s in ANALYSIS_SPECS}
    values.update({k.replace('__', '.'): v for k, v in changes.items()})
    return Config(values)


def test_a_sweep_without_a_model_is_refused_with_the_reason():
    assert sv.sweep_refusal(None, 'rear_body.mass must be positive', config()) == (
        'no valid model: rear_body.mass must be positive')


def test_a_sweep_above_the_cap_is_refused_with_its_size():
    # 0 to 10 m/s in steps of 1e-4: 10 / 1e-4 + 1 = 100001 speeds
    state = object()
    assert sv.sweep_refusal(state, None, config(sweep__step=1e-4)) == (
        'refused: 100001 speeds (0 to 10 m/s in steps of 0.0001 m/s) exceed the cap '
        'sweep.max_points = 20001; raise sweep.step or narrow the range')
    # 0.5 to 10 m/s in steps of 0.0005 m/s: 19001 speeds, under the cap
    assert sv.sweep_refusal(state, None, config(sweep__v_min=0.5, sweep__step=0.0005)) is None
    assert sv.sweep_refusal(state, None, config(sweep__max_points=1001, sweep__step=0.01)) \
        is None
    assert sv.sweep_refusal(state, None, config(sweep__max_points=1000, sweep__step=0.01)) \
        .startswith('refused: 1001 speeds')


def test_the_sweep_of_the_benchmark_finds_the_published_speeds():
    result = sv.sweep(BICYCLE, config(sweep__step=0.05))
    (lo, hi), = result.stable_ranges
    assert lo == pytest.approx(V_W, abs=1e-6) and hi == pytest.approx(V_C, abs=1e-6)
    assert len(result.sweep.speeds) == 201  # 0 to 10 m/s in steps of 0.05
    summary = sv.sweep_summary(result, 0.1234)
    assert summary == (
        'stable speed ranges: %.4f-%.4f m/s; weave speed %.6f, capsize speed %.6f; '
        '201 speeds 0-10 m/s, 10 modes, 0.123 s' % (V_W, V_C, V_W, V_C))


def test_summary_of_a_sweep_without_stable_speeds():
    result = SimpleNamespace(stable_ranges=[], weave_speed=None, capsize_speed=None,
                             sweep=SimpleNamespace(speeds=[1.0, 1.5, 2.0], modes=('a', 'b')))
    assert sv.sweep_summary(result, 2.0) == (
        'stable speed ranges: none; weave speed none, capsize speed none; 3 speeds '
        '1-2 m/s, 2 modes, 2.000 s')


def test_failures_and_reset_answers():
    assert sv.sweep_failure(ValueError('bad grid')) == 'sweep failed: bad grid'
    assert ValueError in sv.SWEEP_ERRORS and ArithmeticError in sv.SWEEP_ERRORS
    state = SimpleNamespace(ranges=[(4.5601, 9.1799)])
    assert sv.reset_message('seat-exs-es2', state) == (
        'parameters reset to their start values (preset seat-exs-es2); stable speed '
        'ranges: 4.5601-9.1799 m/s')
    assert sv.reset_message('seat-exs-es2', None).endswith('stable speed ranges: unknown')


def test_a_sweep_answer_publishes_the_sweep_and_says_what_it_found():
    published, times = [], iter([10.0, 10.25])
    success, message = sv.sweep_answer(BICYCLE, config(sweep__step=0.05), published.append,
                                       clock=lambda: next(times))
    assert success and len(published) == 1 and len(published[0].speeds) == 201
    assert message == (
        'stable speed ranges: %.4f-%.4f m/s; weave speed %.6f, capsize speed %.6f; '
        '201 speeds 0-10 m/s, 10 modes, 0.250 s' % (V_W, V_C, V_W, V_C))


def test_a_sweep_that_fails_publishes_nothing():
    class NoModel:
        def __getattr__(self, name):  # every part of the model overflows
            raise ArithmeticError('overflow')
    published = []
    success, message = sv.sweep_answer(NoModel(), config(), published.append)
    assert not success and published == [] and message == 'sweep failed: overflow'
