"""Every subcommand's JSON on the presets equals its recording (``support/cli_cases.py``)."""

import json

import pytest

from support.cli_cases import cases, RECORDING, run

RECORDED = json.loads(RECORDING.read_text())


def test_every_case_is_recorded():
    assert sorted(cases()) == sorted(RECORDED)


@pytest.mark.parametrize('name', sorted(RECORDED))
def test_output_equals_recording(name):
    recorded = RECORDED[name]
    code, output = run(recorded['argv'])
    assert code == recorded['exit_code']
    assert output == recorded['output']
