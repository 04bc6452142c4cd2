"""
The ``dashboard`` subcommand without a browser: bad input, and the page of an exploration run.

The page's bokeh document is built in-process from a small serial exploration run (the
samples in the page's data source are those of the Parquet dataset); bad options are
one-line errors with exit code 2. The live page, in headless Chromium against a running
node, is tested in ``test/ros/test_dashboard.py``.
"""

from bokeh.document import Document
from escooter_stability.exploration.chunks import RunSpec
from escooter_stability.exploration.dataset import read_dataset
from escooter_stability.exploration.run import explore
from escooter_stability.exploration.sampling import Design, parse_vary
from escooter_stability.parameters import preset
from escooter_stability.plotting.explore_dashboard import explore_document
import pytest
from support.cli_runner import run


@pytest.mark.parametrize('args,message', [
    (['--port', '70000'], '--port must be 0-65535'),
    (['--rate', '0'], '--rate must be in (0, 100] Hz'),
    (['--window', '-1'], '--window must be positive'),
    (['--node', 'escooter_stability'], '--node takes the full name'),
    (['--explore', '/nonexistent/run'], 'not an exploration run'),
])
def test_bad_options_are_one_line_errors(capsys, args, message):
    code, out, err = run(capsys, 'dashboard', *args)
    assert code == 2 and message in err and len(err.splitlines()) == 1, err


def test_the_exploration_page_holds_the_runs_samples(tmp_path):
    base = preset('seat-exs-es2')
    axes = (parse_vary('geometry.steer_axis_tilt=0.2:0.6', base),
            parse_vary('handlebar.inertia_scale=0.05:1.5', base))
    spec = RunSpec(preset='seat-exs-es2', changes=(), axes=axes, v_min=0.0, v_max=10.0,
                   step=0.05, modes=False)
    design = Design(axes=axes, method='sobol', samples=16, seed=0)
    explore(spec, design, tmp_path / 'run', chunk_size=8, scheduler='serial')
    frame, _ = read_dataset(tmp_path / 'run')
    doc = Document()
    explore_document(doc, frame, [a.name for a in axes], 'small run')
    source = doc.get_model_by_name('samples')
    valid = frame[frame['valid']]
    assert source.data['handlebar.inertia_scale'] == valid['handlebar.inertia_scale'].tolist()
    assert source.data['value'] == valid['widest_width'].astype(float).tolist()
    assert doc.get_model_by_name('pairwise') is not None
    assert {doc.get_model_by_name('marginal:' + a.name) is not None for a in axes} == {True}
    # Picking another result recolours the samples with it.
    doc.get_model_by_name('result').value = 'self_stable'
    assert source.data['value'] == valid['self_stable'].astype(float).tolist()
