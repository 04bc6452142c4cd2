"""exploration/sampling.py: --vary specifications and seeded designs."""

from escooter_stability.exploration.sampling import (Design, DesignError, parameter_sets,
                                                     parse_vary)
from escooter_stability.parameters import ParameterError, preset
import numpy as np
import pytest

BASE = preset('seat-exs-es2')


def test_parse_scalar_and_component():
    a = parse_vary('geometry.steer_axis_tilt=0.2:0.6:5', BASE)
    assert (a.parameter, a.component, a.low, a.high, a.count) == (
        'geometry.steer_axis_tilt', None, 0.2, 0.6, 5)
    b = parse_vary('rear_body.inertia[3]=-1:1', BASE)
    assert (b.name, b.parameter, b.component, b.count) == (
        'rear_body.inertia[3]', 'rear_body.inertia', 3, None)


@pytest.mark.parametrize('text', [
    'geometry.steer_axis_tilt', 'geometry.steer_axis_tilt=0.6:0.2',
    'geometry.steer_axis_tilt=a:b', 'geometry.steer_axis_tilt=0:1:0',
    'rear_body.inertia=0:1', 'rear_body.inertia[4]=0:1', 'suspension.enabled=0:1',
    'rider.model=0:1',
    'geometry.steer_axis_tilt=0:inf'])
def test_bad_specifications(text):
    with pytest.raises(DesignError):
        parse_vary(text, BASE)


def test_unknown_parameter():
    with pytest.raises(ParameterError):
        parse_vary('no.such=0:1', BASE)


def test_grid_is_the_product_of_linspaces():
    axes = (parse_vary('geometry.steer_axis_tilt=0.2:0.6:3', BASE),
            parse_vary('handlebar.inertia_scale=0.5:2:4', BASE))
    d = Design(axes, 'grid', 0, 0)
    assert d.size == 12
    want = [[x, y] for x in np.linspace(0.2, 0.6, 3) for y in np.linspace(0.5, 2, 4)]
    assert np.allclose(d.values(0, 12), want, rtol=0, atol=1e-15)
    assert np.allclose(d.values(5, 9), want[5:9], rtol=0, atol=1e-15)


@pytest.mark.parametrize('method', ['sobol', 'lhs'])
def test_quasi_random_designs_are_seeded_and_sliceable(method):
    axes = (parse_vary('geometry.steer_axis_tilt=0.2:0.6', BASE),
            parse_vary('rear_body.com[1]=0.8:1.0', BASE))
    d = Design(axes, method, 64, 3)
    full = d.values(0, 64)
    assert np.array_equal(full, Design(axes, method, 64, 3).values(0, 64))
    assert not np.array_equal(full, Design(axes, method, 64, 4).values(0, 64))
    assert np.array_equal(d.values(16, 40), full[16:40])
    assert np.all((full >= [0.2, 0.8]) & (full <= [0.6, 1.0]))
    if method == 'lhs':  # one sample in each of the 64 strata of every axis
        strata = np.floor((full - [0.2, 0.8]) / [0.4, 0.2] * 64).astype(int)
        for k in range(2):
            assert sorted(strata[:, k]) == list(range(64))


def test_design_errors():
    axis = parse_vary('geometry.steer_axis_tilt=0.2:0.6', BASE)
    with pytest.raises(DesignError):
        Design((), 'sobol', 10, 0)
    with pytest.raises(DesignError):
        Design((axis,), 'grid', 10, 0)  # no n
    with pytest.raises(DesignError):
        Design((axis, axis), 'sobol', 10, 0)
    with pytest.raises(DesignError):
        Design((axis,), 'sobol', 0, 0)


def test_parameter_sets_apply_components_and_record_invalid_ones():
    axes = (parse_vary('rear_body.inertia[3]=-0.5:20', BASE),
            parse_vary('rear_body.inertia[0]=10:14', BASE))
    sets, reasons = parameter_sets(BASE, axes, np.array([[-0.5, 14.0], [20.0, 14.0]]))
    assert sets[0].rear_body_inertia == (14.0, 13.39, 1.03, -0.5)
    assert reasons[0] == ''
    assert sets[1] is None
    with pytest.raises(ParameterError) as exc:
        BASE.updated({'rear_body.inertia': [14.0, 13.39, 1.03, 20.0]})
    assert reasons[1] == str(exc.value)
