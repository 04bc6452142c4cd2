"""
Evaluate a launch file without ``launch``/``launch_ros`` (they are not on PyPI).

The stand-ins here are written for this project from the behaviour of the
real packages (ROS 2 Jazzy), not copied from them. They accept what those
accept and refuse what they refuse, for the parts the launch files use:

* ``launch_ros.actions.Node``: ``parameters`` must be a list; its entries are
  normalised as ``launch_ros/utilities/normalize_parameters.py`` does
  (:func:`normalize_parameters`), evaluated as
  ``launch_ros/utilities/evaluate_parameters.py`` does (:func:`evaluate_dict`),
  and turned into a command line as ``launch_ros/actions/node.py``
  (``Node.__init__``, ``_perform_substitutions``, ``execute``) does:
  ``EXE ARGUMENTS --ros-args -r __node:=NAME -r __ns:=NS --params-file F ...``,
  a path entry as it is (a missing file skipped), a dict entry written to a
  temporary parameter file keyed by the node's full name;
* ``launch_ros.parameter_descriptions``: ``ParameterFile`` (the path types it
  takes) and ``ParameterValue`` with a scalar ``value_type``
  (``launch/utilities/type_utils.py``, ``coerce_to_type``);
* ``launch``: ``LaunchConfiguration`` and ``EnvironmentVariable`` (a missing
  value without default fails), ``DeclareLaunchArgument`` (default, choices,
  required), ``SetEnvironmentVariable``, ``OpaqueFunction``.

:func:`launch` runs a launch file's ``generate_launch_description`` and its
actions in order with the given arguments, as ``ros2 launch`` does, and
returns what it declared and the nodes with their command lines.
:func:`evaluate` is the older, shorter form.
"""

import collections.abc
import os
import pathlib
import sys
import tempfile
import types

from rclpy.validate_namespace import validate_namespace
from rclpy.validate_node_name import validate_node_name
import yaml

#: The scalar types a parameter value may have (evaluate_parameters.py).
SCALAR_TYPES = (float, int, str, bool, bytes)
#: The item types of a uniform parameter array (evaluate_parameters.py).
ITEM_TYPES = (bool, int, float, str)


class SubstitutionFailure(RuntimeError):
    """A substitution that cannot be performed (launch.substitutions.SubstitutionFailure)."""


def ensure_type(value, allowed, what):
    """Raise the TypeError of launch.utilities.ensure_argument_type unless ``value`` fits."""
    if not isinstance(value, allowed):
        names = ', '.join(t.__name__ for t in allowed)
        raise TypeError("Expected '%s' to be one of [%s], but got '%s' of type %s" % (
            what, names, value, type(value).__name__))


# -- launch: substitutions -------------------------------------------------------------
class Substitution:
    """Base of the substitutions: ``perform(context)`` gives text."""

    def perform(self, context):
        raise NotImplementedError


class TextSubstitution(Substitution):
    """Literal text."""

    def __init__(self, *, text):
        self.text = text

    def perform(self, context):
        return self.text


class LaunchConfiguration(Substitution):
    """The value of a launch argument; fails if it is not set and has no default."""

    def __init__(self, variable_name, *, default=None):
        self.variable_name = variable_name
        self.default = default

    def perform(self, context):
        if self.variable_name in context.launch_configurations:
            return context.launch_configurations[self.variable_name]
        if self.default is None:
            raise SubstitutionFailure(
                "launch configuration '%s' does not exist" % self.variable_name)
        return perform(context, self.default)


class EnvironmentVariable(Substitution):
    """The value of an environment variable of the launch; fails unset without default."""

    def __init__(self, name, *, default_value=None):
        self.name = name
        self.default_value = default_value

    def perform(self, context):
        name = perform(context, self.name)
        if name in context.environment:
            return context.environment[name]
        if self.default_value is None:
            raise SubstitutionFailure("environment variable '%s' does not exist" % name)
        return perform(context, self.default_value)


SUBSTITUTION_TYPES = (str, Substitution, collections.abc.Iterable)


def to_substitutions(value):
    """Normalise text, a substitution or a list of them to a list of substitutions."""
    ensure_type(value, SUBSTITUTION_TYPES, 'substitution')
    if isinstance(value, str):
        return [TextSubstitution(text=value)]
    if isinstance(value, Substitution):
        return [value]
    result = []
    for item in value:
        ensure_type(item, (str, Substitution), 'substitution item')
        result.extend(to_substitutions(item))
    return result


def perform(context, value):
    """Return the text of ``value`` (text, a substitution or a list of them)."""
    return ''.join(s.perform(context) for s in to_substitutions(value))


# -- launch: actions ---------------------------------------------------------------------
class LaunchDescription:
    """The list of entities of a launch file."""

    def __init__(self, initial_entities=None):
        self.entities = list(initial_entities or [])


class DeclareLaunchArgument:
    """A launch argument: sets its default unless given; refuses values not in choices."""

    def __init__(self, name, *, default_value=None, description=None, choices=None):
        self.name = name
        self.default_value = default_value
        self.description = description
        self.choices = choices

    def execute(self, context):
        configurations = context.launch_configurations
        if self.name not in configurations:
            if self.default_value is None:
                raise RuntimeError("Required launch argument '%s' was not provided"
                                   % self.name)
            configurations[self.name] = perform(context, self.default_value)
        if self.choices is not None and configurations[self.name] not in self.choices:
            raise RuntimeError("Argument '%s' provided value '%s' is not valid. Valid "
                               'options are: %s' % (self.name, configurations[self.name],
                                                    self.choices))
        return []


class SetEnvironmentVariable:
    """Set an environment variable for the rest of the launch and its processes."""

    def __init__(self, name, value):
        self.name = name
        self.value = value

    def execute(self, context):
        context.environment[perform(context, self.name)] = perform(context, self.value)
        return []


class OpaqueFunction:
    """Call ``function(context, *args, **kwargs)``; the actions it returns run next."""

    def __init__(self, *, function, args=None, kwargs=None):
        self.function = function
        self.args = args or []
        self.kwargs = kwargs or {}

    def execute(self, context):
        return list(self.function(context, *self.args, **self.kwargs) or [])


# -- launch_ros: parameter descriptions ---------------------------------------------------
class ParameterFile:
    """A parameter file: text, substitutions, os.PathLike or bytes; evaluates to a Path."""

    def __init__(self, param_file, *, allow_substs=False):
        ensure_type(param_file, SUBSTITUTION_TYPES + (os.PathLike, bytes), 'param_file')
        ensure_type(allow_substs, (bool,), 'allow_subst')
        if allow_substs:
            raise NotImplementedError('allow_substs is not modelled by the stubs')
        self.param_file = param_file

    def evaluate(self, context):
        if isinstance(self.param_file, os.PathLike):
            return pathlib.Path(self.param_file)
        if isinstance(self.param_file, bytes):
            return pathlib.Path(os.fsdecode(self.param_file))
        return pathlib.Path(perform(context, self.param_file))


def coerce(text, value_type):
    """Convert the text of a substitution to ``value_type`` (type_utils.coerce_to_type)."""
    if value_type is None:
        value = yaml.safe_load(text)
        ensure_type(value, ITEM_TYPES, 'value')
        return value
    if value_type is str:
        return text
    if value_type in (int, float):
        return value_type(text)  # ValueError for text of another type
    if value_type is bool:
        value = yaml.safe_load(text)
        if isinstance(value, bool):
            return value
        raise ValueError("Cannot convert value '%s' to '%s'" % (text, bool))
    raise ValueError('data_type is invalid (the stubs model scalar types only): %r'
                     % (value_type,))


class ParameterValue:
    """A parameter value, typically a substitution coerced to ``value_type``."""

    def __init__(self, value, *, value_type=None):
        scalar = (str, int, float, bool)
        if isinstance(value, scalar):
            if value_type is not None and not (
                    isinstance(value, value_type)
                    and not (value_type in (int, float) and isinstance(value, bool))):
                raise TypeError("value='%s' is not an instance of %s" % (value, value_type))
            self.value = value
        else:
            self.value = to_substitutions(value)
        self.value_type = value_type

    def evaluate(self, context):
        if not isinstance(self.value, list):
            return self.value
        return coerce(perform(context, self.value), self.value_type)


# -- launch_ros: parameter normalisation and evaluation ------------------------------------
class Text(tuple):
    """A normalised value: substitutions whose text is read as YAML at evaluation."""


class Texts(tuple):
    """A normalised array: one :class:`Text` per item, each read as YAML."""


def _normalize_array(value):
    """Normalise a list value (normalize_parameters.py: _normalize_parameter_array_value)."""
    kinds = set()
    for item in value:
        ensure_type(item, (float, int, str, bool) + SUBSTITUTION_TYPES, 'subvalue')
        if isinstance(item, Substitution):
            kinds.add(Substitution)
        elif isinstance(item, (str, bool, int, float)):
            kinds.add(bool if isinstance(item, bool) else type(item))
        elif isinstance(item, collections.abc.Sequence):
            kinds.add(tuple)
        else:
            raise RuntimeError('Failed to handle type %r' % (item,))
    if kinds == {int}:
        return tuple(int(x) for x in value)
    if kinds in ({float}, {int, float}):
        return tuple(float(x) for x in value)
    if Substitution in kinds and kinds <= {str, Substitution}:
        # Substitutions and strings: one string, joined.
        return Text(to_substitutions(value))
    if kinds == {bool}:
        return tuple(bool(x) for x in value)
    if not value:
        return ()  # refused at evaluation, as a value of no allowed type
    # Anything else is read as a list of YAML texts.
    return Texts(Text(to_substitutions(yaml.dump(x) if isinstance(x, (float, int, bool, str))
                                       else x)) for x in value)


def normalize_dict(parameters, prefix=None):
    """Normalise a dict of parameters (normalize_parameters.py: normalize_parameter_dict)."""
    if not isinstance(parameters, collections.abc.Mapping):
        raise TypeError('expected dict')
    normalized = {}
    for name, value in parameters.items():
        name = to_substitutions(name)
        if prefix:
            # Nested dicts are flattened: outer.inner.
            name = list(prefix) + [TextSubstitution(text='.')] + name
        if isinstance(value, collections.abc.Mapping):
            normalized.update(normalize_dict(value, prefix=name))
        elif isinstance(value, ParameterValue):
            normalized[tuple(name)] = value
        elif isinstance(value, str):
            normalized[tuple(name)] = Text(to_substitutions(yaml.dump(value)))
        elif isinstance(value, Substitution):
            normalized[tuple(name)] = Text([value])
        elif isinstance(value, (float, bool, int, bytes)):
            normalized[tuple(name)] = value
        elif isinstance(value, collections.abc.Sequence):
            normalized[tuple(name)] = _normalize_array(value)
        else:
            raise TypeError('Unexpected type for parameter value %r' % (value,))
    return normalized


def normalize_parameters(parameters):
    """Normalise ``Node(parameters=...)`` (normalize_parameters.py: normalize_parameters)."""
    if isinstance(parameters, str) or not isinstance(parameters, collections.abc.Sequence):
        raise TypeError('Expecting list of parameters, got %s' % (parameters,))
    normalized = []
    for entry in parameters:
        if isinstance(entry, collections.abc.Mapping):
            normalized.append(normalize_dict(entry))
        elif isinstance(entry, ParameterFile):
            normalized.append(entry)
        else:
            # Anything else is a path.
            normalized.append(ParameterFile(entry))
    return tuple(normalized)


def _uniform(items, name):
    """Refuse an empty or mixed sequence (check_sequence_type_is_allowed)."""
    if not items or type(items[0]) not in ITEM_TYPES or not all(
            isinstance(x, type(items[0])) for x in items):
        raise TypeError('Expected a non-empty sequence, with items of uniform type. Allowed '
                        'sequence item types are bool, int, float, str. Got inconsistent '
                        'input for "%s"' % name)
    return tuple(items)


def evaluate_dict(context, parameters):
    """Evaluate a normalised dict (evaluate_parameters.py: evaluate_parameter_dict)."""
    result = {}
    for name, value in parameters.items():
        name = perform(context, list(name))
        if isinstance(value, Texts) and value:
            result[name] = _uniform([yaml.safe_load(perform(context, list(v)))
                                     for v in value], name)
        elif isinstance(value, Text):
            text = perform(context, list(value)) or "''"
            try:
                loaded = yaml.safe_load(text)
            except yaml.YAMLError:
                raise TypeError('Unable to parse the value of parameter %s as yaml' % name)
            if type(loaded) in SCALAR_TYPES:
                result[name] = loaded
            elif isinstance(loaded, list):
                result[name] = _uniform(loaded, name)
            else:
                raise TypeError('Allowed value types are bytes, bool, int, float, str, '
                                'Sequence[bool], Sequence[int], Sequence[float], '
                                'Sequence[str]. Got %s for "%s"' % (type(loaded), name))
        elif isinstance(value, tuple) and value:
            result[name] = tuple(type(value[0])(x) for x in value)
        elif isinstance(value, ParameterValue):
            result[name] = value.evaluate(context)
        else:
            # A scalar; an empty list (normalised to an empty tuple) fails here.
            ensure_type(value, SCALAR_TYPES, 'value')
            result[name] = value
    return result


# -- launch_ros: Node ---------------------------------------------------------------------
class Node:
    """A ROS node process: the arguments as given and, once executed, its command line."""

    def __init__(self, *, executable, package=None, name=None, namespace=None,
                 exec_name=None, parameters=None, remappings=None, ros_arguments=None,
                 arguments=None, **kwargs):
        self.kwargs = dict(kwargs, executable=executable, package=package, name=name,
                           namespace=namespace, exec_name=exec_name, parameters=parameters,
                           remappings=remappings, ros_arguments=ros_arguments,
                           arguments=arguments)
        self.parameters = None
        if parameters is not None:
            ensure_type(parameters, (list,), 'parameters')
            self.parameters = normalize_parameters(parameters)
        self.cmd = None
        self.env = None
        self.warnings = []
        self.parameter_files = []

    def execute(self, context):
        """Build the command line as launch_ros does (dict entries become files)."""
        k = self.kwargs
        cmd = [os.path.join('lib', perform(context, k['package'] or ''),
                            perform(context, k['executable']))]
        cmd += [perform(context, a) for a in k['arguments'] or []]
        if k['ros_arguments']:
            cmd += ['--ros-args'] + [perform(context, a) for a in k['ros_arguments']]
        cmd += ['--ros-args']
        name = namespace = None
        if k['name'] is not None:
            name = perform(context, k['name'])
            validate_node_name(name)
            cmd += ['-r', '__node:=' + name]
        if k['namespace'] is not None:
            namespace = perform(context, k['namespace']).rstrip('/') or '/'
            if not namespace.startswith('/'):
                namespace = '/' + namespace
            validate_namespace(namespace)
            cmd += ['-r', '__ns:=' + namespace]
        full_name = None
        if name is not None and namespace is not None:
            full_name = namespace.rstrip('/') + '/' + name
        for entry in self.parameters or ():
            if isinstance(entry, ParameterFile):
                path = str(entry.evaluate(context))
                if not os.path.isfile(path):
                    self.warnings.append('Parameter file path is not a file: %s' % path)
                    continue
            else:
                values = evaluate_dict(context, entry)
                with tempfile.NamedTemporaryFile('w', prefix='launch_params_',
                                                 delete=False) as f:
                    yaml.dump({full_name or '/**': {'ros__parameters': values}}, f,
                              default_flow_style=False)
                path = f.name
            self.parameter_files.append(path)
            cmd += ['--params-file', path]
        for source, target in k['remappings'] or ():
            cmd += ['-r', '%s:=%s' % (perform(context, source), perform(context, target))]
        self.cmd = cmd
        self.env = dict(context.environment)
        return []


# -- running a launch file ------------------------------------------------------------------
def _modules():
    """Return the stand-in modules by name."""
    modules = {name: types.ModuleType(name) for name in (
        'launch', 'launch.actions', 'launch.substitutions', 'launch_ros',
        'launch_ros.actions', 'launch_ros.parameter_descriptions')}
    modules['launch'].LaunchDescription = LaunchDescription
    for cls in (DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable):
        setattr(modules['launch.actions'], cls.__name__, cls)
    for cls in (EnvironmentVariable, LaunchConfiguration, TextSubstitution,
                SubstitutionFailure):
        setattr(modules['launch.substitutions'], cls.__name__, cls)
    modules['launch_ros.actions'].Node = Node
    modules['launch_ros.parameter_descriptions'].ParameterFile = ParameterFile
    modules['launch_ros.parameter_descriptions'].ParameterValue = ParameterValue
    return modules


def launch(launch_file, monkeypatch, environment=None, **arguments):
    """
    Run ``launch_file`` as ``ros2 launch FILE NAME:=VALUE...`` would, up to the processes.

    ``environment`` is the environment of ``ros2 launch`` (default: this
    process's). Returns a namespace with ``declared`` ({name: the
    DeclareLaunchArgument}), ``environment`` (after the launch file's
    actions), ``nodes`` (the executed :class:`Node` actions, with ``cmd``)
    and ``actions`` (every action run, in order).
    """
    for name, module in _modules().items():
        monkeypatch.setitem(sys.modules, name, module)
    namespace = {'__file__': str(launch_file), '__name__': 'launch_file'}
    with open(launch_file) as f:
        exec(compile(f.read(), str(launch_file), 'exec'), namespace)
    description = namespace['generate_launch_description']()
    assert isinstance(description, LaunchDescription), description
    context = types.SimpleNamespace(
        launch_configurations=dict(arguments),
        environment=dict(os.environ if environment is None else environment))
    declared = {a.name: a for a in description.entities
                if isinstance(a, DeclareLaunchArgument)}
    unknown = set(arguments) - set(declared)
    assert not unknown, 'not launch arguments: %s' % sorted(unknown)
    pending, actions = list(description.entities), []
    while pending:
        action = pending.pop(0)
        actions.append(action)
        pending[:0] = action.execute(context)
    return types.SimpleNamespace(
        declared=declared, environment=context.environment, actions=actions,
        nodes=[a for a in actions if isinstance(a, Node)])


def evaluate(launch_file, monkeypatch, **arguments):
    """Return (declared arguments {name: default}, set_env action, Node kwargs) of one node."""
    result = launch(launch_file, monkeypatch, **arguments)
    for action in result.declared.values():
        assert action.description, action.name
    (set_env,) = [a for a in result.actions if isinstance(a, SetEnvironmentVariable)]
    (node,) = result.nodes
    return ({name: a.default_value for name, a in result.declared.items()}, set_env,
            node.kwargs)
