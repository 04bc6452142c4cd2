"""The ``jacobian`` subcommand (commands/jacobian.py)."""

import csv
import io

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
import numpy as np
import pytest

from support.cli_runner import run, run_json


@pytest.mark.parametrize('name', ['seat-exs-es2', 'meijaard2007-bicycle', 'seat-exs-es2-full'])
def test_defect_30_no_negative_zero_in_jacobian_text_and_csv(capsys, name):
    for speed in ('0', '5'):
        code, out, err = run(capsys, 'jacobian', '--preset', name, '--speed', speed)
        assert code == 0 and '-0. ' not in out and '-0.]' not in out, out
        code, out, err = run(capsys, 'jacobian', '--preset', name, '--speed', speed,
                             '--format', 'csv')
        cells = [c for row in csv.reader(io.StringIO(out)) for c in row[1:]]
        assert '-0.0' not in cells
        doc = run_json(capsys, 'jacobian', '--preset', name, '--speed', speed, '--format',
                       'json')
        J = LinearizedModel(preset(name)).jacobian(float(speed))
        assert np.array_equal(np.array(doc['matrix']), J)  # the same numbers, -0 == 0
