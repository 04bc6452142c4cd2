"""The committed generated code is what the symbolic derivation produces."""

import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize('hash_seed', ['0', '12345'])
def test_regenerating_reproduces_the_committed_code(hash_seed):
    env = dict(os.environ, PYTHONHASHSEED=hash_seed)
    result = subprocess.run(
        [sys.executable, '-m', 'escooter_stability.model.codegen', '--check'],
        env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'up to date' in result.stdout


def test_runtime_path_does_not_import_sympy():
    code = ('import sys; from escooter_stability.parameters import preset; '
            'from escooter_stability.model import LinearizedModel; '
            "LinearizedModel(preset('seat-exs-es2-full')).jacobian(3.0); "
            "print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == 'False'
