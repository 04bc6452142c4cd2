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


#: A stated speed range, 'A-B m/s', 'A–B m/s' or 'A to B m/s'.
RANGE = re.compile(r'(\d+\.\d+) ?(?:-|–|to) ?(\d+\.\d+) m/s')


def test_defect_2_every_stated_es2_range_at_alpha_0_1_is_the_papers():
    """
    The ES2 (hoop, rigid) with alpha = 0.1 is self-stable at 4.56-9.18 m/s (paper, Sect. 4).

    Every range the documents state that is meant as that one (its ends within 0.2 and
    0.6 m/s of those, in a paragraph that is not about suspensions, tori or another
    rider) must round to 4.56 and 9.18: '4.5-9.7 m/s' does not.
    """
    found = []
    for path in documents():
        with open(os.path.join(PACKAGE_ROOT, path), encoding='utf-8') as f:
            paragraphs = f.read().split('\n\n')
        for paragraph in paragraphs:
            if re.search(r'suspension|tori|torus|rider|mu = ', paragraph, re.IGNORECASE):
                continue
            for low, high in RANGE.findall(paragraph):
                if abs(float(low) - 4.56) < 0.2 and abs(float(high) - 9.18) < 0.6:
                    found.append((path, low, high))
    assert len(found) >= 4, found
    for path, low, high in found:
        ends = (round(float(low), 2), round(float(high), 2))
        assert ends == (4.56, 9.18), (path, low, high)
