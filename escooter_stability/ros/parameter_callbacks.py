"""
The parameter layer both nodes of the package share: declaration and rclpy's callbacks.

A node (:mod:`escooter_stability.ros.stability_node`, :mod:`escooter_stability.ros.simulator_node`)
declares the ``preset`` and its specs through :class:`NodeParameters`
(:func:`~escooter_stability.ros.parameter_declarations.declare_from_preset`; a wrong type
at start is a :class:`~escooter_stability.ros.process.StartupError`), then
hands it what is its own: how to build what a change needs (``validate``) and
how to use it (``apply``). :meth:`NodeParameters.start` connects rclpy's three
callbacks and the ``~/set_parameters`` services:

* pre-set: integers become doubles, empty lists of any element type ``double[]``
  (:func:`~escooter_stability.ros.parameter_declarations.coerce_request`);
* on-set: ``validate(changes)`` builds what the changed values need without
  touching the node, or refuses the whole request with a reason;
* post-set: ``apply(built, names)`` swaps it in, built once per request (it
  is rebuilt only if rclpy hands over another request than it validated).

``~/set_parameters`` and its atomic twin see each request whole
(:func:`~escooter_stability.ros.parameter_declarations.set_request`), so a file loads
exactly whatever the order of its lines.
"""

import functools

from escooter_stability.ros import parameter_declarations as rp
from escooter_stability.ros import rclpy_private
from escooter_stability.ros.core import stability_config as nc
from escooter_stability.ros.process import StartupError
from rcl_interfaces.msg import SetParametersResult

__all__ = ['NodeParameters']


class NodeParameters:
    """
    Declared parameters of a node, and its pre-set, on-set and post-set callbacks.

    :param node: the rclpy node; its parameters are declared at once.
    :param specs: the specs declared after the preset (their defaults from it).
    :param all_specs: the specs checked by ``~/set_parameters`` ({name: spec} of these).
    :ivar values: {name: value} declared at start (the node keeps its current ones).
    :ivar types: {name: ROS parameter type} of every parameter declared.
    :ivar start_refusals: [(name, reason on one line)] of the values given at start
        outside their range; those parameters start at their default instead, and
        the node decides what that means (the stability node starts in ERROR).
    :raises StartupError: a value given at start has the wrong type, or the
        preset is unknown.

    Values given at start for parameters the node does not declare are ignored,
    with one warning that names them (and the closest declared names).
    """

    def __init__(self, node, specs, all_specs):
        """Declare the ``preset`` and ``specs`` on ``node``."""
        refused = []
        try:
            self.values, self.types = rp.declare_from_preset(node, nc.PRESET_SPEC, specs,
                                                             refused)
        except rp.DeclarationError as e:
            raise StartupError(str(e)) from None
        self.specs = {spec.name: spec for spec in all_specs}
        self.start_refusals = []
        for name, value in refused:
            try:
                self.specs[name].check(value)
                reason = '%s = %r is outside its range' % (name, value)
            except ValueError as e:
                reason = str(e)
            self.start_refusals.append((name, 'given at start: ' + ' '.join(reason.split())))
        unknown = rp.unknown_overrides(node)
        if unknown:
            node.get_logger().warning('unknown parameter(s) given at start, ignored: %s'
                                      % ', '.join(unknown))
        self._node = node
        self._pending = None

    def changes(self, parameters):
        """Return {name: value} of the node's parameters among rclpy ``parameters``."""
        return {p.name: rp.parameter_value(p) for p in parameters if p.name in self.types}

    def start(self, validate, apply, refuse=rp.refusal, on_error=None, services=True):
        """
        Connect the callbacks and (with ``services``) the parameter services.

        :param validate: ``validate(changes)`` -> (built, None), or (None, the
            ``SetParametersResult`` refusing the request); it must not change the node.
        :param apply: ``apply(built, names)`` after an accepted request changed
            ``names`` (a set, never empty).
        :param refuse: ``refuse(reason)`` -> the ``SetParametersResult`` of a refusal.
        :param on_error: ``on_error(where, exception)`` for an unexpected
            exception of a callback (which then answers rather than crashes).
        """
        self._validate, self._apply = validate, apply
        self._refuse, self._on_error = refuse, on_error
        node = self._node
        node.add_pre_set_parameters_callback(self._pre_set)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)
        if services:
            rclpy_private.RequestParameterService(node, self._set_request)

    def _error(self, where, error):
        if self._on_error is not None:
            self._on_error(where, error)

    def _pre_set(self, parameters):
        """Coerce integers to doubles and empty lists of any type to ``double[]``."""
        try:
            return rp.coerce_request(parameters, self.types)
        except Exception as e:  # leave the request as it came; on-set judges it
            self._error('_pre_set_parameters', e)
            return parameters

    def _set_request(self, parameters, atomic):
        """Serve ``~/set_parameters`` (atomic or not) with the whole request in view."""
        return rp.serve_set_request(self._node, parameters, atomic, self.specs, self._refuse,
                                    functools.partial(self._error, '_set_request'))

    def _on_set(self, parameters):
        """Validate a request without side effects; keep what it built for post-set."""
        changes = self.changes(parameters)
        if not changes:
            return SetParametersResult(successful=True)
        built, refusal = self._validate(changes)
        if refusal is not None:
            return refusal
        self._pending = (rp.request_key(parameters), built)
        return SetParametersResult(successful=True)

    def _post_set(self, parameters):
        """Apply an accepted request with what on-set built for it."""
        try:
            names = {p.name for p in parameters} & set(self.types)
            if not names:
                return
            pending, self._pending = self._pending, None
            if pending is not None and pending[0] == rp.request_key(parameters):
                built = pending[1]
            else:  # accepted by the on-set callback, so it builds
                built, refusal = self._validate(self.changes(parameters))
                if refusal is not None:
                    raise RuntimeError('could not apply accepted parameters: %s'
                                       % refusal.reason)
            self._apply(built, names)
        except Exception as e:  # the node must not die of a parameter update
            self._error('_apply_parameters', e)
