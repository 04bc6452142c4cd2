"""
exploration/run.py: results independent of the scheduler, LocalCluster on loopback.

The partitions do not depend on the scheduler, and a LocalCluster listens on 127.0.0.1
only.  Real dask.distributed LocalClusters (1 and 2 worker processes), kept small.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

from escooter_stability.exploration.chunks import RunSpec
from escooter_stability.exploration.dataset import read_dataset
from escooter_stability.exploration.run import explore
from escooter_stability.exploration.sampling import Design, parse_vary
from escooter_stability.parameters import preset
import pyarrow.parquet as pq
import pytest

pytestmark = pytest.mark.slow


def small_run():
    """Return a 3-D Sobol run of 72 samples (4 chunks of 20, the last one short)."""
    base = preset('seat-exs-es2')
    axes = (parse_vary('geometry.steer_axis_tilt=0.2:0.6', base),
            parse_vary('handlebar.inertia_scale=0.05:1.5', base),
            parse_vary('rear_body.inertia[3]=-3:3', base))  # some are no inertia tensor
    spec = RunSpec(preset='seat-exs-es2', changes=(), axes=axes, v_min=0.0, v_max=10.0,
                   step=0.01)
    return spec, Design(axes, 'sobol', 72, 1)


def test_serial_and_local_clusters_write_identical_partitions(tmp_path):
    spec, design = small_run()
    runs = {}
    for label, scheduler, workers in (('serial', 'serial', None), ('one', 'local', 1),
                                      ('two', 'local', 2)):
        summary = explore(spec, design, tmp_path / label, chunk_size=20,
                          scheduler=scheduler, workers=workers)
        assert (summary.chunks, summary.computed, summary.skipped) == (4, 4, 0)
        runs[label] = sorted(p.name for p in (tmp_path / label).iterdir())
    assert runs['serial'] == runs['one'] == runs['two']
    assert [n for n in runs['serial'] if n.startswith('part-')] == [
        f'part-{k:06d}.parquet' for k in range(4)]
    for name in runs['serial']:
        if not name.startswith('part-'):
            continue
        ref = pq.read_table(tmp_path / 'serial' / name)
        for label in ('one', 'two'):
            other = pq.read_table(tmp_path / label / name)
            assert other.equals(ref) and other.schema.metadata == ref.schema.metadata
    frame, meta = read_dataset(tmp_path / 'two')
    assert frame['sample'].tolist() == list(range(72))
    assert not frame['valid'].all() and frame['valid'].any()
    assert meta['run']['preset'] == 'seat-exs-es2' and meta['chunks'] == 4


PROBE = r"""
import json, socket
import psutil
from dask.distributed import Client
from escooter_stability.exploration.run import _local_cluster
cluster = _local_cluster(2)
client = Client(cluster)
assert len(client.scheduler_info()['workers']) == 2
assert client.submit(sum, [1, 2]).result() == 3
procs = [psutil.Process()] + psutil.Process().children(recursive=True)
bound = []
for proc in procs:
    for c in proc.net_connections(kind='inet'):
        if c.status == psutil.CONN_LISTEN or c.type == socket.SOCK_DGRAM:
            bound.append([proc.pid, c.laddr.ip, c.laddr.port, c.status])
import urllib.request
link = cluster.dashboard_link
status = urllib.request.urlopen(link, timeout=30).status
print(json.dumps({'processes': len(procs), 'bound': bound, 'dashboard': link,
                  'dashboard_status': status}))
client.close()
cluster.close()
"""


def test_local_cluster_listens_on_loopback_only():
    out = subprocess.run([sys.executable, '-c', PROBE], capture_output=True, text=True,
                         timeout=120, env=dict(os.environ), check=True,
                         cwd=Path(__file__).parents[1])
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report['processes'] >= 3  # this process, 2 nannies (and their workers)
    listening = [b for b in report['bound'] if b[3] == 'LISTEN']
    assert len(listening) >= 3, report  # scheduler, nannies, workers
    assert all(ip in ('127.0.0.1', '::1') for _, ip, _, _ in report['bound']), report
    # The Dask dashboard (bokeh is installed) serves its status page, on loopback.
    link = report['dashboard']
    assert link.startswith('http://127.0.0.1:') and link.endswith('/status'), link
    assert report['dashboard_status'] == 200
    port = int(link.split(':')[2].split('/')[0])
    assert port in {b[2] for b in listening}, report


def test_a_killed_worker_costs_only_its_chunk(tmp_path):
    import psutil
    spec, design = small_run()
    explore(spec, design, tmp_path / 'serial', chunk_size=10, scheduler='serial')
    me = psutil.Process()
    killed = []

    def progress(done, samples):
        # After the first partition: kill one worker process while chunks are in flight.
        if done == 1 and not killed:
            workers = []
            for p in me.children(recursive=True):
                try:
                    if 'resource_tracker' not in ' '.join(p.cmdline()):
                        workers.append(p)
                except psutil.Error:  # a child that has just ended (a zombie)
                    continue
            assert workers
            workers[0].kill()
            killed.append(workers[0].pid)
    summary = explore(spec, design, tmp_path / 'killed', chunk_size=10, scheduler='local',
                      workers=2, progress=progress)
    assert killed and (summary.chunks, summary.computed) == (8, 8)
    a, _ = read_dataset(tmp_path / 'serial')
    b, _ = read_dataset(tmp_path / 'killed')
    assert a.equals(b)
