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


def test_defect21_cmd_vel_had_no_bound():
    """cmd_vel takes the bounds of initial_speed: [0, 30] m/s, finite; -0 is 0."""
    import math
    from escooter_stability.ros.core.simulator_config import check_command, MAX_COMMAND_SPEED
    from escooter_stability.ros.core.simulator_config import SIMULATOR_SPECS
    initial = next(s for s in SIMULATOR_SPECS if s.name == 'initial_speed')
    assert (initial.minimum, initial.maximum) == (0.0, MAX_COMMAND_SPEED) == (0.0, 30.0)
    for v in (1e6, 63.0, math.nextafter(30.0, 31.0), -0.5, math.nan, math.inf, -math.inf,
              1e300, -1e300):
        with pytest.raises(ValueError, match=r'cmd_vel linear.x = .* refused: .*\[0, 30\]'):
            check_command(v)
    assert check_command(30.0) == 30.0 and check_command(3) == 3.0
    assert math.copysign(1.0, check_command(-0.0)) == 1.0


def test_an_upper_body_is_simulated_by_the_scipy_engine():
    """The compiled engine has the paper's bodies; with U the node gets scipy's Simulator."""
    from escooter_stability.ros.core.simulator_config import build_simulator, simulator_specs
    from escooter_stability.simulation import Simulator
    values = {s.name: s.default for s in simulator_specs()}
    values.update({'upper_body.mass': 38.0, 'upper_body.stiffness': 900.0,
                   'upper_body.damping': 25.0})
    sim = build_simulator(values)
    assert isinstance(sim, Simulator) and 'omega_phi_U' in sim.states


def test_tyres_run_on_the_scipy_simulator():
    """tyres.model linear: a scipy Simulator with the relaxed tyres' forces as states."""
    from escooter_stability.simulation import Simulator
    sim = build_simulator(values(**{'tyres.model': 'linear'}))
    assert isinstance(sim, Simulator) and sim.states[-2:] == ('F_yR', 'F_yF')
