"""
The CLI invocations whose JSON output is recorded (``test/commands/data/cli_outputs.json``).

``test/commands/test_recorded_outputs.py`` runs each case and compares its JSON with the
recording, so a refactoring that changes any subcommand's output on the presets fails.
Recorded before the layout move of issue 19; rerun
``cd test; ../.venv/bin/python -m support.cli_cases`` only when an output is meant to
change, and say why in the commit.
"""

import contextlib
import io
import json
import pathlib
import sys

PRESETS = ('seat-exs-es2', 'seat-exs-es2-full', 'meijaard2007-bicycle')
RECORDING = pathlib.Path(__file__).resolve().parents[1] / 'commands' / 'data' / 'cli_outputs.json'


def cases():
    """Return ``{name: argv}`` of every recorded invocation (JSON output, seconds each)."""
    out = {}
    for p in PRESETS:
        base = ['--preset', p, '--quiet']
        alpha = ['--set', 'handlebar.inertia_scale=0.1'] if p != 'meijaard2007-bicycle' else []
        out.update({
            f'{p}/eigenvalues': ['eigenvalues', *base, *alpha, '--speed', '5', '--format', 'json'],
            f'{p}/jacobian': ['jacobian', *base, *alpha, '--speed', '5', '--format', 'json'],
            f'{p}/coefficients': ['coefficients', *base, '--format', 'json'],
            f'{p}/sweep': ['sweep', *base, *alpha, '--speeds', '0:10:0.5', '--format', 'json'],
            f'{p}/boundaries': ['boundaries', *base, *alpha, '--speeds', '0:10:0.1',
                                '--format', 'json'],
            f'{p}/modes': ['modes', *base, *alpha, '--speed', '6', '--format', 'json'],
            f'{p}/parameters': ['parameters', *base, '--format', 'json'],
            f'{p}/sensitivity': ['sensitivity', *base, *alpha, '--speeds', '0:10:0.1',
                                 '--format', 'json'],
            f'{p}/simulate-linear': ['simulate', *base, *alpha, '--model', 'linear',
                                     '--speed', '6', '--duration', '1', '--dt', '0.1',
                                     '--initial', 'omega_phi=0.1', '--format', 'json'],
            f'{p}/simulate-nonlinear': ['simulate', *base, *alpha, '--speed', '6',
                                        '--duration', '0.5', '--dt', '0.1',
                                        '--initial', 'omega_phi=0.1', '--format', 'json'],
            f'{p}/turn': ['turn', *base, *alpha, '--speed', '5', '--radius', '10',
                          '--format', 'json'],
        })
    out['seat-exs-es2/study-handlebar-inertia'] = [
        'study', 'handlebar-inertia', '--quiet', '--speeds', '0:10:0.1', '--format', 'json']
    out['seat-exs-es2/map'] = [
        'map', '--quiet', '--x', 'handlebar.inertia_scale=0.1:0.5:3',
        '--y', 'geometry.steer_axis_tilt=0.2:0.4:3', '--speeds', '0:10:0.1', '--format', 'json']
    return out


def run(argv):
    """Run ``escooter-stability argv`` in this process; return (exit code, parsed JSON)."""
    from escooter_stability.cli import main
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    if code != 0:
        raise AssertionError(f'{argv} exited {code}: {stderr.getvalue()}')
    return code, json.loads(stdout.getvalue())


def record():
    """Run every case and write the recording."""
    results = {}
    for name, argv in cases().items():
        code, output = run(argv)
        results[name] = {'argv': argv, 'exit_code': code, 'output': output}
        print(name, code, file=sys.stderr)
    RECORDING.parent.mkdir(parents=True, exist_ok=True)
    RECORDING.write_text(json.dumps(results, indent=1, sort_keys=True) + '\n')


if __name__ == '__main__':
    record()
