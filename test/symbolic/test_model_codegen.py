"""The committed generated code is what the symbolic derivation produces."""

import os
import re
import subprocess
import sys

import pytest
from support.fresh_interpreter import loaded_modules


@pytest.mark.parametrize('hash_seed', ['0', '12345'])
def test_regenerating_reproduces_the_committed_code(hash_seed):
    env = dict(os.environ, PYTHONHASHSEED=hash_seed)
    result = subprocess.run(
        [sys.executable, '-m', 'escooter_stability.symbolic.model_codegen', '--check'],
        env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'up to date' in result.stdout


def test_check_ignores_only_the_sympy_version():
    """Another sympy that generates the same code passes ``--check`` (colcon test on ROS)."""
    from escooter_stability.symbolic import model_codegen
    with open(model_codegen.TARGET) as f:
        text = f.read()
    assert 'with sympy ' in text
    other = re.sub(r'with sympy \S+?\.(?=\s)', 'with sympy 1.12.1.', text, count=1)
    assert other != text
    assert model_codegen.comparable(other) == model_codegen.comparable(text)
    changed = text.replace('cos(', 'sin(', 1)
    assert model_codegen.comparable(changed) != model_codegen.comparable(text)


def test_runtime_path_does_not_import_sympy():
    code = ('from escooter_stability.parameters import preset; '
            'from escooter_stability.model import LinearizedModel; '
            "LinearizedModel(preset('seat-exs-es2-full')).jacobian(3.0)")
    assert 'sympy' not in loaded_modules(code)
