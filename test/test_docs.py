"""
The shell examples of the README and ``docs/*.md`` that are marked runnable run.

A fenced block with the info string ``bash runnable`` is run with ``bash -e`` in a
temporary directory of its own (with an empty ``docs/`` folder, so ``--plot
docs/NAME.png`` works as in the checkout), with the virtualenv's ``bin`` first on
``PATH``, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_DOMAIN_ID=42``. It must
exit 0, and its standard output must contain the text of every ``# => TEXT`` comment
line of the block (whitespace runs compared as one space). The blocks run side by
side, one per CPU, so the whole test takes well under a minute. The convention is
described in ``docs/development.md``.
"""

import concurrent.futures
import glob
import os
import re
import subprocess
import sys

import pytest
from support.paths import PACKAGE_ROOT

FENCE = re.compile(r'^```bash runnable[ \t]*\n(.*?)^```[ \t]*$', re.MULTILINE | re.DOTALL)
EXPECT = re.compile(r'^[ \t]*# => (.*\S)[ \t]*$', re.MULTILINE)
#: The virtualenv's ``bin`` (``make install``), else the running interpreter's.
BIN = (os.path.join(PACKAGE_ROOT, '.venv', 'bin')
       if os.path.isdir(os.path.join(PACKAGE_ROOT, '.venv', 'bin'))
       else os.path.dirname(os.path.abspath(sys.executable)))


def documents():
    """Return the paths of the README and every ``docs/*.md``, relative to the checkout."""
    paths = ['README.md'] + sorted(glob.glob(os.path.join(PACKAGE_ROOT, 'docs', '*.md')))
    return [os.path.relpath(os.path.join(PACKAGE_ROOT, p), PACKAGE_ROOT) for p in paths]


def blocks(text):
    """Return (line number, script) of every runnable block of a Markdown ``text``."""
    return [(text.count('\n', 0, m.start()) + 1, m.group(1)) for m in FENCE.finditer(text)]


def runnable():
    """Return (id, script) of every runnable block of the documents."""
    out = []
    for path in documents():
        with open(os.path.join(PACKAGE_ROOT, path), encoding='utf-8') as f:
            for line, script in blocks(f.read()):
                out.append(('%s:%d' % (path, line), script))
    return out


def run(script, directory):
    """Run one block as the module docstring says; return the CompletedProcess."""
    os.mkdir(os.path.join(directory, 'docs'))
    env = dict(os.environ, PATH=BIN + os.pathsep + os.environ.get('PATH', ''),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID='42',
               MPLBACKEND='Agg')
    return subprocess.run(['bash', '-e', '-c', script], cwd=directory, env=env,
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope='module')
def results(tmp_path_factory):
    """Start every block at once (one per CPU at a time); {id: future of its result}."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        yield {name: pool.submit(run, script, str(tmp_path_factory.mktemp('doc')))
               for name, script in runnable()}


def test_the_convention_is_found():
    assert blocks('text\n```bash runnable\necho a\n# => a\n```\n'
                  '```bash\nros2 run x y\n```\n') == [(2, 'echo a\n# => a\n')]
    assert EXPECT.findall('echo 1  # not this\n# => 4.56 < v < 9.18\n') == ['4.56 < v < 9.18']
    assert len(runnable()) >= 5


@pytest.mark.parametrize('name, script', runnable(), ids=[n for n, _ in runnable()])
def test_runnable_example(name, script, results):
    result = results[name].result()
    assert result.returncode == 0, script + result.stdout + result.stderr
    for expected in EXPECT.findall(script):
        assert ' '.join(expected.split()) in ' '.join(result.stdout.split()), (
            expected, result.stdout)
