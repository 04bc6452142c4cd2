"""The files generated from the parameter specs are up to date and read back exactly."""

import os
import subprocess
import sys

from escooter_stability import generate_params
from escooter_stability.parameters import MODEL_SPECS
from escooter_stability.parameters import PRESETS
from escooter_stability.ros.core.stability_config import DEFAULT_PRESET
from escooter_stability.ros.core.stability_config import node_specs
import pytest
from support.paths import PACKAGE_ROOT
import yaml


def _load(*path):
    with open(os.path.join(PACKAGE_ROOT, 'config', *path)) as f:
        return yaml.safe_load(f)['escooter_stability']['ros__parameters']


def test_generated_files_are_up_to_date():
    """``make params`` would change nothing (and it needs no sympy)."""
    code = ('import sys, runpy; sys.modules["sympy"] = None; '
            'sys.argv = ["generate_params", "--check", "--root", %r]; '
            'runpy.run_module("escooter_stability.generate_params", run_name="__main__")'
            % PACKAGE_ROOT)
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'up to date' in result.stdout


def test_check_detects_a_drifted_file(tmp_path):
    for path, text in generate_params.outputs(PACKAGE_ROOT).items():
        target = tmp_path / os.path.relpath(path, PACKAGE_ROOT)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
    assert generate_params.main(['--check', '--root', str(tmp_path)]) == 0
    config = tmp_path / 'config' / 'escooter_params.yaml'
    config.write_text(config.read_text().replace('gravity: 9.81', 'gravity: 9.80'))
    assert generate_params.main(['--check', '--root', str(tmp_path)]) == 1


def test_params_file_holds_every_parameter_at_the_default_preset():
    values = _load('escooter_params.yaml')
    expected = dict({s.name: s.default for s in node_specs()},
                    **PRESETS[DEFAULT_PRESET]().as_dict())
    assert list(values) == [s.name for s in node_specs()]
    for name, value in expected.items():
        assert type(values[name]) is type(value), name
        assert values[name] == value, name  # exact: floats are written with repr


@pytest.mark.parametrize('name', sorted(PRESETS))
def test_preset_file_holds_the_presets_model_parameters(name):
    values = _load('presets', name + '.yaml')
    assert list(values) == [s.name for s in MODEL_SPECS]
    assert values == PRESETS[name]().as_dict()


def test_the_tables_are_in_docs_ros_md():
    assert generate_params.DOCS == os.path.join('docs', 'ros.md')
    with open(os.path.join(PACKAGE_ROOT, 'README.md')) as f:
        assert 'BEGIN GENERATED' not in f.read()


def test_docs_tables_list_every_parameter():
    with open(os.path.join(PACKAGE_ROOT, generate_params.DOCS)) as f:
        text = f.read()
    for spec in node_specs():
        assert '| `%s` | %s |' % (spec.name, spec.kind) in text, spec.name
    section = text[text.index('# ROS interface'):]
    for topic in ('~/eigenvalues', '~/is_stable', '~/stability_margin', '~/jacobian',
                  '~/stable_speed_ranges', '~/sweep/eigenvalues', '~/sweep/speeds',
                  '/diagnostics', '~/sweep', '~/reset_parameters'):
        assert '`%s`' % topic in section, topic
