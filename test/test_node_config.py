"""
The node's ROS-free configuration: checks, the range grid, building the analysis.

No ROS graph and no rclpy here (:mod:`escooter_stability.node_config`).
"""

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.node_config import ANALYSIS_SPECS
from escooter_stability.node_config import build_analysis
from escooter_stability.node_config import Config
from escooter_stability.node_config import MODEL_NAMES
from escooter_stability.node_config import node_specs
from escooter_stability.node_config import PRESET_SPEC
from escooter_stability.node_config import RANGE_GRID_POINTS
from escooter_stability.parameters import ParameterError
from escooter_stability.parameters import preset
from escooter_stability.parameters import PRESETS
import pytest

DEFAULTS = {s.name: s.default for s in ANALYSIS_SPECS}


def config(**changes):
    values = dict(DEFAULTS)
    values.update({k.replace('__', '.'): v for k, v in changes.items()})
    return Config(values)


def test_defaults_are_valid_and_declared_in_order():
    c = config()
    assert (c.v_min, c.v_max, c.step, c.max_points) == (0.0, 10.0, 0.01, 20001)
    assert c.speed_key() == ('speed', 'TwistStamped', 'best_effort')
    names = [s.name for s in node_specs()]
    assert names[0] == 'preset' and set(names[1:1 + len(MODEL_NAMES)]) == MODEL_NAMES
    assert set(PRESET_SPEC.choices) == set(PRESETS)


@pytest.mark.parametrize('changes, fragment', [
    ({'sweep__v_max': -1.0}, 'sweep.v_max = -1.0 m/s is refused: it must be above sweep.v_min'),
    ({'sweep__v_max': 0.0}, 'must be above sweep.v_min = 0.0 m/s'),
    ({'sweep__step': 0.0}, 'sweep.step = 0.0 m/s is refused (out of range)'),
    ({'sweep__v_min': float('nan')}, 'sweep.v_min = nan m/s is refused (not finite)'),
    ({'speed__message_type': 'Twist'}, 'must be one of TwistStamped, Odometry, Float64'),
    ({'speed__reliability': 'sometimes'}, 'must be one of best_effort, reliable'),
    ({'speed__timeout': -1.0}, 'speed.timeout = -1.0 s is refused'),
    ({'sweep__max_points': 1}, 'sweep.max_points = 1 is refused (out of range)'),
])
def test_bad_values_are_refused_with_a_reason(changes, fragment):
    with pytest.raises(ParameterError) as err:
        config(**changes)
    assert fragment in str(err.value), str(err.value)


def test_topic_check_is_the_callers_and_its_reason_is_kept():
    def check(topic):
        if ' ' in topic:
            raise ValueError('topic contains a space\nsecond line')
    values = dict(DEFAULTS, **{'speed.topic': 'a b'})
    with pytest.raises(ParameterError) as err:
        Config(values, check)
    assert "speed.topic = 'a b' is refused: not a valid topic name (topic contains a space)" \
        in str(err.value)
    assert Config(values).topic == 'a b'  # without a check any string passes


@pytest.mark.parametrize('v_min, v_max, step', [
    (0.0, 10.0, 0.01), (0.0, 10.0, 1e-5), (2.0, 3.0, 0.5), (0.0, 1000.0, 0.001)])
def test_range_grid_has_at_most_range_grid_points_speeds(v_min, v_max, step):
    """The stable ranges use the sweep grid, coarsened to <= RANGE_GRID_POINTS speeds."""
    c = config(sweep__v_min=v_min, sweep__v_max=v_max, sweep__step=step)
    points = analysis.speed_grid_size(v_min, v_max, c.range_step())
    assert points <= RANGE_GRID_POINTS
    assert c.range_step() == max(step, (v_max - v_min) / (RANGE_GRID_POINTS - 1))
    assert c.sweep_points() == analysis.speed_grid_size(v_min, v_max, step)


def test_build_analysis_is_the_analysis_api_on_the_range_grid():
    values = dict(DEFAULTS, **preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
                  .as_dict())
    c = Config(values)
    parameters, model, stability = build_analysis(values, c)
    assert parameters == preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1})
    reference = analysis.stability(LinearizedModel(parameters), 0.0, 10.0, 0.01)
    (lo, hi), = stability.stable_ranges
    (ref_lo, ref_hi), = reference.stable_ranges
    assert abs(lo - ref_lo) < 1e-6 and abs(hi - ref_hi) < 1e-6
    # The paper's alpha = 0.1 range (Fig. 13): about 4.56 to 9.18 m/s.
    assert abs(lo - 4.56) < 0.01 and abs(hi - 9.18) < 0.01
    values['rear_body.mass'] = -1.0
    with pytest.raises(ParameterError, match='rear_body.mass = -1.0 kg'):
        build_analysis(values, c)
