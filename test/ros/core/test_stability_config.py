"""
The node's ROS-free configuration: checks, the range grid, building the analysis.

No ROS graph and no rclpy here (:mod:`escooter_stability.ros.core.stability_config`).
"""

from escooter_stability import analysis
from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import ParameterError
from escooter_stability.parameters import preset
from escooter_stability.parameters import PRESETS
from escooter_stability.ros.core.stability_config import Analysis
from escooter_stability.ros.core.stability_config import ANALYSIS_SPECS
from escooter_stability.ros.core.stability_config import build_analysis
from escooter_stability.ros.core.stability_config import candidate
from escooter_stability.ros.core.stability_config import Config
from escooter_stability.ros.core.stability_config import MODEL_NAMES
from escooter_stability.ros.core.stability_config import node_specs
from escooter_stability.ros.core.stability_config import PRESET_SPEC
from escooter_stability.ros.core.stability_config import RANGE_GRID_POINTS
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
    (0.0, 10.0, 0.01), (0.0, 10.0, 1e-5), (2.0, 3.0, 0.5), (0.0, 100.0, 0.0001)])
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


def start_values(**model_changes):
    values = dict(DEFAULTS, **preset('seat-exs-es2', **model_changes).as_dict())
    values['preset'] = 'seat-exs-es2'
    return values


def test_candidate_rebuilds_only_what_a_change_touches():
    """Model change: new model; sweep bound: new ranges, same model; other: same analysis."""
    start = candidate(start_values(), {}, start=True)
    assert start.model_error is None and start.analysis.ranges == []  # alpha = 1: none
    alpha = candidate(start.values, {'handlebar.inertia_scale': 0.1}, start.analysis)
    assert alpha.analysis.model is not start.analysis.model
    (lo, hi), = alpha.analysis.ranges
    assert abs(lo - 4.56) < 0.01 and abs(hi - 9.18) < 0.01  # the paper's Fig. 13
    narrow = candidate(alpha.values, {'sweep.v_max': 7.0}, alpha.analysis)
    assert narrow.analysis.model is alpha.analysis.model
    assert narrow.analysis.ranges == [(lo, 7.0)]
    topic = candidate(narrow.values, {'speed.topic': 'odom'}, narrow.analysis)
    assert topic.analysis is narrow.analysis and topic.config.topic == 'odom'
    assert start.values['speed.topic'] == 'speed'  # the inputs are not changed


def test_candidate_refuses_or_reports_a_model_that_cannot_be_built():
    start = candidate(start_values(), {}, start=True)
    soft = {'suspension.enabled': True, 'rear_suspension.stiffness': 1.0}
    with pytest.raises(ValueError, match='no equilibrium'):
        candidate(start.values, soft, start.analysis)
    values = dict(start.values, **soft)
    at_start = candidate(values, {}, start=True)
    assert at_start.analysis is None and 'no equilibrium' in at_start.model_error
    with pytest.raises(ParameterError, match='sweep.step'):
        candidate(start.values, {'sweep.step': -1.0}, start.analysis)


@pytest.mark.parametrize('name, value', [('arms.stiffness', 1e200), ('arms.stiffness', 1e308),
                                         ('rear_body.mass', 1e308), ('gravity', 1e308)])
def test_an_overflowing_magnitude_is_refused_and_changes_nothing(name, value):
    # Finite values whose model or characteristic polynomial leaves double precision: the
    # node refuses the update (a BUILD_ERRORS exception), and the analysis in force stays.
    from escooter_stability.ros.core.stability_config import BUILD_ERRORS
    start = candidate(start_values(), {}, start=True)
    before = start.analysis.ranges
    with pytest.raises(BUILD_ERRORS):
        candidate(start.values, {name: value}, start.analysis)
    assert start.analysis.ranges == before


def test_linear_tyres_build_and_bad_tyres_change_nothing():
    """
    Build linear tyres; refuse a negative coefficient and change nothing.

    The model has the tyre states; the refusal names the parameter and the analysis in
    force stays as it was.
    """
    start = candidate(start_values(**{'handlebar.inertia_scale': 0.1}), {}, start=True)
    tyres = {'tyres.model': 'linear', 'rear_tyre.pneumatic_trail': 0.0,
             'front_tyre.pneumatic_trail': 0.0}
    linear = candidate(start.values, tyres, start.analysis)
    assert 'F_yF' in linear.analysis.model.states
    (lo, hi), = linear.analysis.ranges
    assert abs(lo - 4.525) < 1e-3 and abs(hi - 9.123) < 1e-3  # docs/tyres.md (oracle)
    before, values = linear.analysis.ranges, dict(linear.values)
    for name in ('rear_tyre.cornering_coefficient', 'front_tyre.relaxation_length'):
        with pytest.raises(ParameterError, match=name.replace('.', r'\.')):
            candidate(linear.values, {name: -1.0}, linear.analysis)
    assert linear.analysis.ranges == before and linear.values == values


def test_the_node_starts_without_a_model_when_a_model_value_was_refused():
    """A model parameter given outside its range: up in ERROR, with the reason and the rule."""
    from escooter_stability.ros.core.stability_config import start_candidate
    values = start_values()
    clean = start_candidate(values, [], analysis_type=Analysis)
    assert clean.model_error is None and type(clean.analysis) is Analysis
    refused = start_candidate(values, [('rear_body.mass', 'given at start: rear_body.mass = '
                                        '-5.0 kg is refused')])
    assert refused.analysis is None and refused.values == clean.values
    assert refused.model_error == ('given at start: rear_body.mass = -5.0 kg is refused; the '
                                   'node runs with the preset value until a model parameter '
                                   'is set')
    with pytest.raises(ParameterError, match='^given at start: sweep.max_points = 1$'):
        start_candidate(values, [('rear_body.mass', 'a'),
                                 ('sweep.max_points', 'given at start: sweep.max_points = 1')])
    with pytest.raises(ParameterError, match='sweep.v_max'):  # the values must be usable
        start_candidate(dict(values, **{'sweep.v_max': -1.0}), [])
