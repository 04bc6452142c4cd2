"""The one-set analysis, the node and the CLI start without Dask, pandas, pyarrow, numba."""

import subprocess
import sys

HEAVY = ('dask', 'distributed', 'pandas', 'pyarrow')


def test_core_node_and_cli_import_no_exploration_dependency():
    code = ('import sys\n'
            'from escooter_stability.parameters import preset\n'
            'from escooter_stability.model import LinearizedModel\n'
            'from escooter_stability.analysis import stability\n'
            'import escooter_stability.analysis.batched\n'
            'import escooter_stability.node\n'
            'import escooter_stability.cli\n'
            "stability(LinearizedModel(preset('seat-exs-es2-full')))\n"
            f'print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=120).stdout.strip().splitlines()[-1]
    assert out == '[]'


def test_the_exploration_really_uses_them():
    code = ('import sys\n'
            'from escooter_stability.exploration import run\n'
            'from escooter_stability.exploration.run import _local_cluster\n'
            'import pandas, pyarrow.parquet\n'
            f'print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=120).stdout.strip().splitlines()[-1]
    assert out == str(sorted(HEAVY[2:]))


def test_only_the_batched_analysis_compiles_with_numba():
    code = ('import sys\n'
            'from escooter_stability.parameters import preset\n'
            'from escooter_stability.model import LinearizedModel\n'
            'from escooter_stability.analysis import stability\n'
            'import escooter_stability.node\n'
            'import escooter_stability.cli\n'
            "stability(LinearizedModel(preset('seat-exs-es2')))\n"
            "print('numba' in sys.modules)\n"
            'import escooter_stability.analysis.batched\n'
            "print('numba' in sys.modules)\n")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=120).stdout.strip().splitlines()[-2:]
    assert out == ['False', 'True']
