"""
What the simulator node declares and builds, without ROS: its specs and its simulation.

The simulator node (:mod:`escooter_stability.ros.simulator_node`) declares
:func:`simulator_specs`: the ``preset`` and the model parameters exactly as the
stability node does (:mod:`escooter_stability.ros.core.stability_config`), then its own
:data:`SIMULATOR_SPECS`.  :func:`build_simulator` turns a set of values into a
:class:`~escooter_stability.simulation.CompiledSimulator` at straight running (the
compiled engine, 20-30x faster than scipy's; ``make install`` compiles it ahead, else
the node's first start announces and waits for numba's compilation, two to three minutes
once), or raises with the reason; it imports no rclpy, so it is tested without a ROS
graph.
"""

import math

from escooter_stability.model import FALL_LEAN
from escooter_stability.parameters import MODEL_SPECS
from escooter_stability.parameters import ScooterParameters
from escooter_stability.ros.core.stability_config import MODEL_NAMES
from escooter_stability.ros.core.stability_config import PRESET_SPEC
from escooter_stability.simulation import SpeedController
from escooter_stability.specs import Spec

__all__ = ['MAX_COMMAND_SPEED', 'SIMULATOR_NAMES', 'SIMULATOR_SPECS', 'build_simulator',
           'check_command', 'simulator_specs']

#: The simulator's speed bound (m/s): ``initial_speed`` and every ``cmd_vel``
#: command are in [0, MAX_COMMAND_SPEED].
MAX_COMMAND_SPEED = 30.0

#: The simulator's own parameters.
SIMULATOR_SPECS = (
    Spec('publish_rate', 'double', 100.0, 'Hz', 'Rate of odom and joint_states (and of '
         'the real-time loop).', minimum=1.0, maximum=1000.0, read_only=True),
    Spec('initial_speed', 'double', 5.0, 'm/s', 'Forward speed of the straight running '
         'the simulation starts from and ~/reset returns to; also the first speed '
         'command; cmd_vel commands have the same bounds (others are refused and counted '
         'as commands_refused).', minimum=0.0, maximum=MAX_COMMAND_SPEED),
    Spec('perturbation.lean_rate', 'double', 0.5, 'rad/s', 'Lean-rate kick of '
         '~/perturb.', minimum=-10.0, maximum=10.0),
    Spec('speed_controller.k_p', 'double', SpeedController.k_p, 'N m s/m',
         'Proportional gain of the PI controller of the motor torque on the forward '
         'speed of the rear contact point.', minimum=0.0),
    Spec('speed_controller.k_i', 'double', SpeedController.k_i, 'N m/m', 'Integral gain '
         'of that controller.', minimum=0.0),
    Spec('speed_controller.max_torque', 'double', SpeedController.max_torque, 'N m',
         'Torque limit of the hub motor (the integral stops while it is reached).',
         minimum=0.0, minimum_exclusive=True),
    Spec('motor.drive', 'string', 'rear', '-', 'Wheel with the hub motor (applies at '
         '~/reset).', choices=('rear', 'front')),
    Spec('fall_lean', 'double', FALL_LEAN, 'rad', '|lean| at which the scooter counts '
         'as fallen; the simulation then stops until ~/reset.', minimum=0.0,
         maximum=math.pi / 2, minimum_exclusive=True),
    Spec('steer_torque', 'double', 0.0, 'N m', 'Constant steer torque T_delta the rider '
         'holds (on the handlebar, reacted on the deck; applies at once). Where the steady '
         'turn it holds is stable the scooter settles into it: escooter-stability turn '
         'gives the torque of a turn.', minimum=-50.0, maximum=50.0),
    Spec('odom.frame_id', 'string', 'odom', '-', 'Frame of the odometry pose.',
         read_only=True),
    Spec('odom.child_frame_id', 'string', 'base_link', '-', 'Frame of the odometry '
         'twist.', read_only=True),
    Spec('record.path', 'string', '', '-', 'When set, the node records its odom, '
         'joint_states and the cmd_vel it receives to a new rosbag2 MCAP bag in this '
         'directory (with the metadata.yaml ros2 bag info reads), closed at shutdown; '
         'empty: no recording.', read_only=True),
)
SIMULATOR_NAMES = frozenset(s.name for s in SIMULATOR_SPECS)
_SPECS = {s.name: s for s in SIMULATOR_SPECS}


def simulator_specs():
    """Return the specs of every parameter of the simulator node, in declaration order."""
    return (PRESET_SPEC,) + MODEL_SPECS + SIMULATOR_SPECS


def build_simulator(values):
    """
    Return a CompiledSimulator at straight running for ``values`` ({name: value}).

    With an upper body (``upper_body.mass`` > 0) or tyres a scipy Simulator
    (``simulation.default_engine``), the compiled engine having only the paper's
    bodies rolling without slip.

    :raises ParameterError, ModelError, ValueError, ConstraintError: when the values
        do not describe a scooter that can be simulated.
    """
    # Here, not at import: numba loads only when a simulation is built (the CLI and the
    # stability node import these specs and no numba).
    from escooter_stability.simulation import CompiledSimulator, default_engine, Simulator
    checked = {name: spec.check(values[name]) for name, spec in _SPECS.items()}
    parameters = ScooterParameters().updated({name: values[name] for name in MODEL_NAMES})
    controller = SpeedController(checked['initial_speed'], checked['speed_controller.k_p'],
                                 checked['speed_controller.k_i'],
                                 checked['speed_controller.max_torque'])
    engine = CompiledSimulator if default_engine(parameters) == 'compiled' else Simulator
    return engine(parameters, checked['initial_speed'], controller=controller,
                  drive=checked['motor.drive'], fall_lean=checked['fall_lean'],
                  inputs={'steer_torque': checked['steer_torque']})


def check_command(v):
    """
    Return the ``cmd_vel`` speed command ``v`` (m/s) as a float, or raise ValueError.

    A command obeys the bounds of ``initial_speed``: finite, in [0, MAX_COMMAND_SPEED]
    (-0 is 0).
    """
    v = float(v)
    if not (math.isfinite(v) and 0.0 <= v <= MAX_COMMAND_SPEED):
        raise ValueError('cmd_vel linear.x = %.6g m/s refused: it must be a finite speed in '
                         '[0, %g] m/s, as initial_speed' % (v, MAX_COMMAND_SPEED))
    return v + 0.0
