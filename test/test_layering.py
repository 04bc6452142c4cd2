"""
The layout is the architecture: every import edge of the package respects its layers.

The layers are :data:`escooter_stability.LAYERS`; the rules of the parts are those
their docstrings state. The check reads the source (``ast``), so it sees lazy imports
too, and it is itself tested on a small tree with one bad edge of each kind.
"""

import ast
import pathlib

import escooter_stability
import pytest

PACKAGE = pathlib.Path(escooter_stability.__file__).parent
ROS = ('rclpy', 'rcl_interfaces', 'std_msgs', 'std_srvs', 'geometry_msgs', 'nav_msgs',
       'sensor_msgs', 'diagnostic_msgs', 'builtin_interfaces', 'rosidl', 'rpyutils')
#: At most this many modules directly in the package (the rest lives in its parts).
MAX_TOP_LEVEL_MODULES = 8


def modules(root):
    """Return {dotted name below the package: (path, is_package)} of every module."""
    out = {}
    for path in sorted(root.rglob('*.py')):
        parts = path.relative_to(root).with_suffix('').parts
        if parts[-1] == '__init__':
            out['.'.join(parts[:-1])] = (path, True)
        else:
            out['.'.join(parts)] = (path, False)
    return out


def imports(root, name, path, is_package, known):
    """
    Return the imports of one module as (target, lazy, line).

    ``target`` is a dotted name below the package (a module or a package of it) for
    the package's own imports, ``'<external>:top.level'`` otherwise; ``lazy`` is true
    for an import inside a function.
    """
    tree = ast.parse(path.read_text(), str(path))
    base = name.split('.') if is_package else name.split('.')[:-1]
    found = []

    def visit(node, lazy):
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                               ast.Lambda))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    found.append((own(alias.name.split('.')) if alias.name.split('.')[0]
                                  == 'escooter_stability' else ext(alias.name), lazy,
                                  child.lineno))
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    parent = base[:len(base) - child.level + 1]
                    module = parent + (child.module.split('.') if child.module else [])
                elif child.module.split('.')[0] == 'escooter_stability':
                    module = child.module.split('.')[1:]
                else:
                    found.append((ext(child.module), lazy, child.lineno))
                    continue
                for alias in child.names:
                    sub = '.'.join(module + [alias.name])
                    found.append((sub if sub in known else '.'.join(module), lazy,
                                  child.lineno))
            visit(child, inner)

    def own(parts):
        return '.'.join(parts[1:])

    def ext(dotted):
        return '<external>:' + dotted.split('.')[0]

    visit(tree, False)
    return found


def part(name):
    """Return the part of :data:`LAYERS` that module ``name`` belongs to, and its layer."""
    best = None
    for rank, layer in enumerate(escooter_stability.LAYERS):
        for p in layer:
            if name == p or name.startswith(p + '.'):
                if best is None or len(p) > len(best[0]):
                    best = (p, rank)
    return best


def violations(root):
    """Return every broken rule of the tree under ``root`` as a line of text."""
    known = modules(root)
    problems = []
    graph = {}
    for name, (path, is_package) in known.items():
        where = f'{path.relative_to(root)}'
        mine = part(name) if name else ('', -1)
        if name and mine is None:
            problems.append(f'{where}: module {name} belongs to no part of LAYERS')
            continue
        graph[name] = set()
        for target, lazy, line in imports(root, name, path, is_package, known):
            at = f'{where}:{line}'
            if target.startswith('<external>:'):
                top = target.split(':')[1]
                in_ros = mine[0] == 'ros' or name.startswith('ros.')
                in_core = name == 'ros.core' or name.startswith('ros.core.')
                if top.startswith(ROS) or top.endswith('_msgs'):
                    if in_core:
                        problems.append(f'{at}: ros/core imports {top}')
                    elif not in_ros and not lazy:
                        problems.append(f'{at}: {top} imported at module level outside ros/')
                if top == 'sympy' and mine[0] != 'symbolic':
                    problems.append(f'{at}: sympy imported outside symbolic/')
                if top == 'matplotlib' and (mine[0] != 'plotting' or not lazy):
                    problems.append(f'{at}: matplotlib imported outside a plotting function')
                continue
            if not target or target == name:
                continue
            theirs = part(target)
            if theirs is None:
                problems.append(f'{at}: imports {target}, which is not in the package')
                continue
            if theirs[0] == 'cli':
                problems.append(f'{at}: imports cli (nothing may)')
            elif theirs[0] == 'symbolic' and mine[0] != 'symbolic':
                problems.append(f'{at}: imports symbolic/ (build time only)')
            elif theirs[1] > mine[1] and not (mine[0] == 'commands' and lazy):
                problems.append(f'{at}: {mine[0]} imports {target} from the higher layer '
                                f'{theirs[0]}')
            if theirs[0] == 'analysis.batched' and mine[0] == 'analysis':
                problems.append(f'{at}: the one-set analysis imports its batched twin')
            if target in ('model.batched', 'model.parameter_columns') and \
                    name.startswith('model.') and name not in ('model.batched',):
                problems.append(f'{at}: the one-set model imports its batched twin')
            if theirs[0] == 'plotting' and mine[0] not in ('plotting',) and not lazy:
                problems.append(f'{at}: plotting imported at module level')
            if theirs[0] == 'ros' and mine[0] == 'ros.core':
                problems.append(f'{at}: ros/core imports the ROS side {target}')
            if theirs[0] in ('ros', 'ros.core') and mine[0] == 'commands' and \
                    theirs[0] == 'ros' and not lazy:
                problems.append(f'{at}: commands import ros/ at module level')
            if not lazy:  # importing a.b.c runs a/__init__ and a/b/__init__ first
                pieces = target.split('.')
                graph[name].update(p for p in ('.'.join(pieces[:k + 1])
                                               for k in range(len(pieces)))
                                   if p in known and p != name
                                   and not name.startswith(p + '.'))
    problems += [f'import cycle: {" -> ".join(c)}' for c in cycles(graph)]
    return problems


def cycles(graph):
    """Return one cycle per strongly connected part of the module-level import graph."""
    found, state = [], {}

    def visit(node, stack):
        state[node] = 'open'
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 'open':
                found.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 'done'

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    return found


def test_the_package_keeps_its_layers():
    problems = violations(PACKAGE)
    assert not problems, '\n'.join(problems)


def test_few_modules_at_the_top():
    top = sorted(p.name for p in PACKAGE.glob('*.py'))
    assert len(top) <= MAX_TOP_LEVEL_MODULES, top


def write_tree(root, files):
    """Write a small package: {relative path: source}."""
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


GOOD = {'__init__.py': '', 'specs.py': '', 'parameters.py': 'from . import specs\n',
        'model/__init__.py': '', 'model/linearization.py': 'from ..parameters import x\n',
        'analysis/__init__.py': '', 'analysis/sweeps.py': 'import numpy\n',
        'simulation/__init__.py': 'from ..analysis import sweeps\n',
        'analysis/batched/__init__.py': '',
        'analysis/batched/stability.py': 'from .. import sweeps\n',
        'ros/__init__.py': '', 'ros/core/__init__.py': '', 'ros/core/status.py': '',
        'ros/node.py': 'import rclpy\nfrom .core import status\n',
        'commands/__init__.py': '', 'commands/monitor.py':
        'from ..ros.core import status\n\ndef run():\n    import rclpy\n'
        '    from ..ros import node\n    from ..plotting import sweeps\n',
        'plotting/__init__.py': '', 'plotting/sweeps.py':
        'def plot():\n    import matplotlib\n', 'cli.py': 'from .commands import monitor\n'}

BAD = {
    'rclpy outside ros/': ('analysis/sweeps.py', 'import rclpy\n'),
    'message types outside ros/': ('model/linearization.py', 'from std_msgs.msg import Bool\n'),
    'rclpy in ros/core/': ('ros/core/status.py', 'def f():\n    import rclpy\n'),
    'sympy at run time': ('analysis/sweeps.py', 'import sympy\n'),
    'matplotlib outside plotting/': ('commands/monitor.py', 'import matplotlib\n'),
    'importing cli': ('commands/monitor.py', 'from .. import cli\n'),
    'a higher layer': ('model/linearization.py', 'from ..analysis import sweeps\n'),
    'the batched twin': ('analysis/sweeps.py', 'from .batched import stability\n'),
    'ros/ from ros/core/': ('ros/core/status.py', 'from .. import node\n'),
    'a cycle within a layer': ('analysis/sweeps.py', 'from .. import simulation\n'),
    'plotting at module level': ('commands/monitor.py', 'from ..plotting import sweeps\n'),
}


def test_the_check_passes_a_good_tree(tmp_path):
    write_tree(tmp_path, GOOD)
    assert violations(tmp_path) == []


@pytest.mark.parametrize('edge', sorted(BAD))
def test_the_check_fails_on_each_bad_edge(tmp_path, edge):
    rel, text = BAD[edge]
    write_tree(tmp_path, {**GOOD, rel: GOOD.get(rel, '') + text})
    assert violations(tmp_path), edge
