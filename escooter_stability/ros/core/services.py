"""
The stability node's services without ROS: what ``~/sweep`` computes and what both answer.

``~/sweep`` is refused when the current model has no valid analysis or its
grid has more speeds than ``sweep.max_points`` (:func:`sweep_refusal`), else
it computes :func:`sweep`, publishes it and answers :func:`sweep_summary` in one
line (:func:`sweep_answer`); ``~/reset_parameters`` answers :func:`reset_message`.
The node (:mod:`escooter_stability.ros.stability_node`) runs :func:`sweep_answer`
in a worker thread. This module imports no rclpy, so it is tested without a ROS graph.
"""

import time

from escooter_stability import analysis
from escooter_stability.ros.core.status import format_ranges
from escooter_stability.ros.core.status import format_speed

__all__ = ['SWEEP_ERRORS', 'reset_message', 'sweep', 'sweep_answer', 'sweep_failure',
           'sweep_refusal', 'sweep_summary']

#: What a sweep that cannot be computed raises.
SWEEP_ERRORS = (ValueError, ArithmeticError)


def sweep_refusal(state, model_error, config):
    """
    Return why ``~/sweep`` is refused, or None when it may run.

    :param state: the current analysis (None without a valid model).
    :param model_error: why there is no valid model.
    :param config: the :class:`~escooter_stability.ros.core.stability_config.Config`.
    """
    if state is None:
        return 'no valid model: %s' % model_error
    points = config.sweep_points()
    if points > config.max_points:
        return ('refused: %d speeds (%g to %g m/s in steps of %g m/s) exceed the cap '
                'sweep.max_points = %d; raise sweep.step or narrow the range'
                % (points, config.v_min, config.v_max, config.step, config.max_points))
    return None


def sweep(model, config):
    """Return :func:`~escooter_stability.analysis.stability` of ``model`` on the sweep grid."""
    return analysis.stability(model, config.v_min, config.v_max, config.step)


def sweep_failure(error):
    """Return the answer of a sweep that raised one of :data:`SWEEP_ERRORS`."""
    return 'sweep failed: %s' % (error,)


def sweep_summary(result, elapsed):
    """
    Return the one-line answer of a sweep: ranges, weave and capsize speeds, grid, time.

    :param result: the :class:`~escooter_stability.analysis.StabilityResult` of :func:`sweep`.
    :param elapsed: seconds the sweep took.
    """
    speeds = result.sweep.speeds
    ranges = [(float(lo), float(hi)) for lo, hi in result.stable_ranges]
    return ('stable speed ranges: %s; weave speed %s, capsize speed %s; %d speeds '
            '%g-%g m/s, %d modes, %.3f s' % (
                format_ranges(ranges), format_speed(result.weave_speed),
                format_speed(result.capsize_speed), len(speeds), speeds[0], speeds[-1],
                len(result.sweep.modes), elapsed))


def sweep_answer(model, config, publish, clock=time.perf_counter):
    """
    Compute the sweep of ``model``, publish it; return (success, the one-line answer).

    :param publish: ``publish(sweep)`` of the
        :class:`~escooter_stability.analysis.StabilityResult`'s ``sweep``; not called
        when the sweep fails (then the answer is :func:`sweep_failure`).
    :param clock: the time in seconds, for the time the sweep took.
    """
    started = clock()
    try:
        result = sweep(model, config)
    except SWEEP_ERRORS as e:
        return False, sweep_failure(e)
    publish(result.sweep)
    return True, sweep_summary(result, clock() - started)


def reset_message(preset, state):
    """Return the answer of a successful ``~/reset_parameters`` (``state``: the analysis)."""
    return 'parameters reset to their start values (preset %s); stable speed ranges: %s' % (
        preset, format_ranges(state.ranges) if state is not None else 'unknown')
