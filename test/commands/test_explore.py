"""
``escooter-stability explore``: end to end, interrupted and resumed, bad input.

The command runs as a real process; the interruption tests stop it (SIGINT, as Ctrl-C
does, then SIGKILL) after a few partitions have appeared.
"""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from escooter_stability.cli import main
from escooter_stability.exploration.dataset import read_dataset
import pyarrow.parquet as pq
import pytest

from support.cli_runner import default_sigint

ARGS = ['explore', '--vary', 'geometry.steer_axis_tilt=0.2:0.6',
        '--vary', 'handlebar.inertia_scale=0.05:1.5', '--method', 'lhs', '--seed', '5',
        '--quiet', '--format', 'json']


def command(*args):
    """Return the argv running the CLI in this interpreter."""
    return [sys.executable, '-c', 'import sys; from escooter_stability.cli import main; '
            'sys.exit(main())', *args]


def parts(path):
    """Return {name: (inode, mtime_ns)} of the partitions in ``path``."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in Path(path).iterdir()
            if p.name.startswith('part-')}


def stop_after(proc, path, count, sig, timeout=120.0):
    """Send ``sig`` to ``proc`` once ``path`` holds ``count`` partitions."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if Path(path).is_dir() and len(parts(path)) >= count:
            proc.send_signal(sig)
            break
        time.sleep(0.005)
    return proc.wait(timeout=60)


@pytest.mark.slow
def test_interrupted_and_resumed_run_equals_an_uninterrupted_one(tmp_path):
    # 120 partitions: enough that the run is still going when the signal arrives.
    run = ARGS + ['--samples', '960', '--chunk-size', '8', '--scheduler', 'serial']
    ref = tmp_path / 'ref'
    assert main(run + ['--out', str(ref)]) == 0
    out = tmp_path / 'out'
    # Ctrl-C: a clean stop with exit code 130 and whole partitions only.
    proc = subprocess.Popen(command(*run, '--out', str(out)), stderr=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    assert stop_after(proc, out, 3, signal.SIGINT) == 130
    assert '--resume' in proc.stderr.read()
    proc.stdout.close()
    proc.stderr.close()
    first = parts(out)
    assert 3 <= len(first) < 120
    # Killed outright while resuming: again only whole partitions stay.
    proc = subprocess.Popen(command(*run, '--out', str(out), '--resume'),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert stop_after(proc, out, len(first) + 3, signal.SIGKILL) == -signal.SIGKILL
    second = parts(out)
    assert len(first) < len(second) < 120
    assert all(second[name] == first[name] for name in first)
    # The resumed run computes exactly the missing partitions and leaves the others.
    done = subprocess.run(command(*run, '--out', str(out), '--resume'),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert (report['chunks'], report['computed'], report['skipped']) == (
        120, 120 - len(second), len(second))
    final = parts(out)
    assert all(final[name] == second[name] for name in second)
    assert not [p for p in os.listdir(out) if p.endswith('.tmp')]
    assert sorted(final) == sorted(parts(ref))
    for name in final:
        a, b = pq.read_table(out / name), pq.read_table(ref / name)
        assert a.equals(b) and a.schema.metadata == b.schema.metadata
    frame, _ = read_dataset(out)
    assert frame['sample'].tolist() == list(range(960))


def test_plot_json_and_refusals(tmp_path, capsys):
    out, png = tmp_path / 'grid', tmp_path / 'grid.png'
    grid = ['explore', '--vary', 'geometry.steer_axis_tilt=0.2:0.6:4',
            '--vary', 'rear_body.inertia[3]=-3:0:3', '--method', 'grid', '--quiet',
            '--scheduler', 'serial', '--chunk-size', '5', '--out', str(out)]
    assert main(grid + ['--plot', str(png), '--format', 'json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert (report['samples'], report['chunks'], report['computed']) == (12, 3, 3)
    assert 0 < report['valid'] < 12  # Ixz = -3 is no inertia tensor with Izz = 1.03
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    frame, meta = read_dataset(out)
    assert meta['design']['method'] == 'grid' and len(frame) == 12
    # The same directory again: refused without --resume, nothing to do with it.
    assert main(grid) == 1
    assert 'already holds results' in capsys.readouterr().err
    assert main(grid + ['--resume', '--format', 'json']) == 0
    assert json.loads(capsys.readouterr().out)['computed'] == 0
    # A different run into the same directory is refused.
    other = [x.replace('0.2:0.6:4', '0.2:0.7:4') for x in grid]
    assert main(other + ['--resume']) == 1
    assert 'different run' in capsys.readouterr().err


@pytest.mark.parametrize('extra', [
    ['--vary', 'no.such=0:1'], ['--vary', 'geometry.steer_axis_tilt=1:0'],
    ['--vary', 'geometry.steer_axis_tilt=0:1', '--method', 'grid'],
    ['--vary', 'geometry.steer_axis_tilt=0:1', '--samples', '0'],
    ['--vary', 'geometry.steer_axis_tilt=0:1', '--speeds', '5:1'],
    ['--vary', 'geometry.steer_axis_tilt=0:1', '--chunk-size', '0'],
    ['--vary', 'geometry.steer_axis_tilt=0:1', '--scheduler', 'fast']])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, extra):
    out = tmp_path / 'never'
    assert main(['explore', '--out', str(out), '--quiet'] + extra) == 2
    assert capsys.readouterr().err.startswith('escooter-stability: error: ')
    assert not out.exists()


def test_defect_8_explore_set_takes_a_component(capsys, tmp_path):
    from support.cli_runner import run
    code, out, err = run(capsys, 'explore', '--vary', 'rider.mass=50:100', '--samples', '4',
                         '--scheduler', 'serial', '--speeds', '0:10:0.5', '--set',
                         'rear_body.com[1]=0.9', '--out', str(tmp_path / 'x'), '--quiet')
    assert code == 0, err
    assert '4 valid' in out


def test_defect_23_the_default_scheduler_is_chosen_by_the_work(capsys, tmp_path, monkeypatch):
    from escooter_stability.commands import explore as command
    from support.cli_runner import run
    # The docs' 2048-sample example on 2 cores: one process (a LocalCluster is slower).
    assert command.auto_scheduler(2048, 2) == 'serial'
    assert command.auto_scheduler(10 ** 6, 2) == 'serial'
    assert command.auto_scheduler(2048, 16) == 'serial'
    assert command.auto_scheduler(10 ** 6, 8) == 'local'
    used = []
    real = command.explore if hasattr(command, 'explore') else None
    assert real is None  # explore is imported when the command runs
    from escooter_stability.exploration import run as runner
    original = runner.explore

    def spy(*args, **kwargs):
        used.append(kwargs['scheduler'])
        return original(*args, **kwargs)
    monkeypatch.setattr(runner, 'explore', spy)
    code, out, err = run(capsys, 'explore', '--vary', 'rider.mass=50:100', '--samples', '4',
                         '--speeds', '0:10:0.5', '--out', str(tmp_path / 'x'), '--quiet')
    assert code == 0, err
    assert used == ['serial']


@pytest.mark.parametrize('vary, values', [
    ('rear_tyre.cornering_coefficient=5:40:3', [5.0, 22.5, 40.0]),
    # sigma = 0 has no force state: a set of another size, in the same run.
    ('front_tyre.relaxation_length=0:0.3:3', [0.0, 0.15, 0.3])])
def test_a_tyre_coefficient_varied_with_linear_tyres(capsys, tmp_path, vary, values):
    """Sets with tyres are not batchable: explored one by one, each as stability() has it."""
    from escooter_stability.analysis import stability
    from escooter_stability.model import LinearizedModel
    from escooter_stability.parameters import preset
    from support.cli_runner import run
    out = tmp_path / 'tyres'
    code, text, err = run(capsys, 'explore', '--vary', vary, '--method', 'grid',
                          '--set', 'tyres.model=linear', '--set', 'handlebar.inertia_scale=0.1',
                          '--speeds', '0:10:0.05', '--scheduler', 'serial', '--out', str(out),
                          '--quiet')
    assert code == 0 and '3 valid' in text, err
    frame, _ = read_dataset(out)
    name = vary.split('=')[0]
    assert frame[name].tolist() == values
    widths = []
    for value, row in zip(values, frame.itertuples(index=False)):
        p = preset('seat-exs-es2', **{'tyres.model': 'linear', 'handlebar.inertia_scale': 0.1,
                                      name: value})
        ranges = stability(LinearizedModel(p), 0.0, 10.0, 0.05).stable_ranges
        stored = [list(r) for r in zip(row.range_low, row.range_high)]
        assert stored == [list(r) for r in ranges]
        widths.append(row.widest_width)
    assert len(set(widths)) == 3  # the coefficient reached each set
