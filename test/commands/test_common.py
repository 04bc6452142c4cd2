"""
The helpers every subcommand shares (:mod:`escooter_stability.commands.common`).

Each test is named after a defect of issue 25 that it would have caught: it fails on
the code before the fix.
"""

import pytest
from support.cli_runner import run, run_json

ALPHA = ('--set', 'handlebar.inertia_scale=0.1')


def test_set_refused_a_vector_component(capsys):
    com = run_json(capsys, 'parameters', '--format', 'json')['parameters']['rear_body.com']
    by_component = run_json(capsys, 'boundaries', *ALPHA, '--set', 'rear_body.com[1]=0.9',
                            '--speeds', '0:10:0.5', '--format', 'json')
    whole = run_json(capsys, 'boundaries', *ALPHA, '--set',
                     f'rear_body.com=[{com[0]!r}, 0.9]', '--speeds', '0:10:0.5',
                     '--format', 'json')
    unchanged = run_json(capsys, 'boundaries', *ALPHA, '--speeds', '0:10:0.5',
                         '--format', 'json')
    assert by_component == whole
    assert by_component != unchanged


@pytest.mark.parametrize('argv, message', [
    (('--set', 'rear_body.com[2]=1'), 'rear_body.com has 2 components, no [2]'),
    (('--set', 'rear_body.mass[0]=1'), 'rear_body.mass is not a vector'),
    (('--set', 'rear_body.cam[0]=1'), 'did you mean rear_body.com'),
])
def test_set_refused_a_vector_component_bad_forms(capsys, argv, message):
    code, out, err = run(capsys, 'eigenvalues', '--speed', '3', *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_a_set_typo_dumped_every_name_on_one_line(capsys):
    code, out, err = run(capsys, 'eigenvalues', '--speed', '3', '--set', 'rear_body.mas=3')
    assert code == 2
    assert 'did you mean rear_body.mass' in err
    assert len(err) < 200  # not the 990 characters of every known name


def test_negative_speeds_needed_an_equals_sign(capsys):
    spaced = run_json(capsys, 'boundaries', *ALPHA, '--speeds', '-5:5:0.5', '--format', 'json')
    joined = run_json(capsys, 'boundaries', *ALPHA, '--speeds=-5:5:0.5', '--format', 'json')
    assert spaced == joined and spaced['v_min'] == -5.0


@pytest.mark.parametrize('path', ['/tmp/escooter-plot.txt', 'escooter-plot'])
def test_an_unsupported_plot_type_gave_a_traceback(capsys, tmp_path, path):
    code, out, err = run(capsys, 'sweep', '--speeds', '0:1:0.5', '--plot', path)
    assert code == 2 and 'unknown image type' in err and path in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize('option', ['--plot', '--csv', '--json'])
def test_an_empty_output_name_was_silently_ignored(capsys, option):
    code, out, err = run(capsys, 'sweep', '--speeds', '0:1:0.5', option, '')
    assert code == 2 and 'needs a file name' in err


def test_csv_dash_wrote_a_file_named_dash(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, 'sweep', '--speeds', '0:1:0.5', '--csv', '-')
    assert code == 0 and not (tmp_path / '-').exists()
    assert out.startswith('speed [m/s],')


def test_grid_of_another_study_was_silently_accepted(capsys):
    code, out, err = run(capsys, 'study', 'handlebar-inertia', '--grid', '3x3')
    assert code == 2 and '--grid' in err and 'rider-population' in err


def test_study_help_did_not_list_rider_population(capsys):
    with pytest.raises(SystemExit):
        run(capsys, 'study', '--help')
    assert 'rider-population' in capsys.readouterr().out


def _exit_code(capsys, *argv):
    """Return (exit code, stdout, stderr) of the command line, argparse's exits included."""
    try:
        code, out, err = run(capsys, *argv)
    except SystemExit as e:
        out, err = capsys.readouterr()
        code = e.code
    return code, out, err


@pytest.mark.parametrize('argv', [
    ('eigenvalues', '--speed', '1e160'), ('modes', '--speed', '1e160'),
    ('turn', '--speed', '1e300', '--radius', '10'),
    ('boundaries', '--speeds', '0:1e300:1e299'), ('jacobian', '--speed', '1e300'),
    ('simulate', '--model', 'linear', '--speed', '1e300'),
    ('eigenvalues', '--speed=-100.000001'), ('sweep', '--speeds', '0:100.5:0.5')])
def test_defect5_huge_speeds_gave_a_traceback_or_nan(capsys, argv):
    """Above the one speed bound (analysis.MAX_SPEED) every command exits 2, one line."""
    code, out, err = _exit_code(capsys, *argv)
    assert code == 2, (code, out, err)
    assert err.strip().splitlines()[-1].endswith(
        'must be within +-100 m/s (the speed bound of the analysis), got %s'
        % ('1e+300' if '1e300' in ' '.join(argv) else
           '1e+160' if '1e160' in ' '.join(argv) else
           '-100.000001' if '-100.000001' in argv[-1] else '100.5')), err
    assert 'Traceback' not in err and 'nan' not in out


def test_defect5_the_bound_itself_is_answered(capsys):
    code, out, err = run(capsys, 'eigenvalues', '--speed', '100', '--format', 'json')
    assert code == 0, err
    code, out, err = run(capsys, 'jacobian', '--speed=-100', '--format', 'json')
    assert code == 0 and 'NaN' not in out, err


def test_defect_12_progress_is_by_time_not_by_quarters(capsys, monkeypatch):
    from escooter_stability.commands import common
    now = [0.0]
    monkeypatch.setattr(common.time, 'monotonic', lambda: now[0])
    quick = common.Progress('quick', quiet=False, always=False)
    for k in range(1, 101):  # 100 steps in 1 s: nothing
        now[0] = k / 100
        quick(k, 100)
    assert capsys.readouterr().err == ''
    now[0] = 0.0
    slow = common.Progress('slow', quiet=False)
    for k in range(1, 5):  # 4 steps of 30 s each: a line every 10 s at most
        now[0] = 30.0 * k
        slow(k, 4)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == 'slow: 1/4 (30.0 s, about 90 s left)', lines
    assert lines[-1] == 'slow: 4/4 (120.0 s)' and len(lines) == 4
