"""The simulator node's specs and simulation set-up, without ROS."""

from escooter_stability.parameters import ParameterError, preset
from escooter_stability.ros.core.simulator_config import build_simulator, simulator_specs
from escooter_stability.ros.core.stability_config import node_specs
import pytest


def values(**changes):
    """Return every simulator parameter at its default (preset seat-exs-es2)."""
    out = {s.name: s.default for s in simulator_specs()}
    out.update(preset('seat-exs-es2').as_dict())
    out.update(changes)
    return out


def test_the_model_parameters_are_the_stability_nodes():
    ours = [s for s in simulator_specs() if s.name in {t.name for t in node_specs()}]
    theirs = [s for s in node_specs() if s.name in {t.name for t in ours}]
    assert ours == theirs and len(ours) > 30


def test_build_simulator_starts_at_straight_running():
    sim = build_simulator(values(initial_speed=6.0, **{'motor.drive': 'front'}))
    assert sim.speed0 == 6.0 and sim.controller.command == 6.0
    assert sim.eq.drive == 'front'


@pytest.mark.parametrize('name,value', [('fall_lean', 3.0), ('initial_speed', -1.0),
                                        ('motor.drive', 'middle'),
                                        ('speed_controller.max_torque', 0.0)])
def test_bad_values_are_refused_with_the_parameter_named(name, value):
    with pytest.raises(ParameterError, match=name.replace('.', r'\.')):
        build_simulator(values(**{name: value}))
