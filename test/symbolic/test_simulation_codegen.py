"""The committed simulation code is what the derivation produces; no sympy at run time."""

import os
import subprocess
import sys

from support.fresh_interpreter import loaded_modules


def test_regenerating_reproduces_the_committed_simulation_code():
    env = dict(os.environ, PYTHONHASHSEED='4321')
    result = subprocess.run(
        [sys.executable, '-m', 'escooter_stability.symbolic.simulation_codegen', '--check'],
        env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'up to date' in result.stdout


def test_simulation_does_not_import_sympy():
    code = ('from escooter_stability.parameters import preset; '
            'from escooter_stability.simulation import simulate_nonlinear; '
            "simulate_nonlinear(preset('seat-exs-es2-full'), 5.0, 0.05)")
    assert 'sympy' not in loaded_modules(code)
