"""The one-set analysis, the node and the CLI start without Dask, pandas, pyarrow, numba."""

from support.fresh_interpreter import loaded_modules

HEAVY = ('dask', 'distributed', 'pandas', 'pyarrow')


def test_core_node_and_cli_import_no_exploration_dependency():
    code = ('from escooter_stability.parameters import preset\n'
            'from escooter_stability.model import LinearizedModel\n'
            'from escooter_stability.analysis import stability\n'
            'import escooter_stability.analysis.batched.stability\n'
            'import escooter_stability.ros.stability_node\n'
            'import escooter_stability.cli\n'
            "stability(LinearizedModel(preset('seat-exs-es2-full')))\n")
    assert not loaded_modules(code) & set(HEAVY)


def test_the_exploration_really_uses_them():
    code = ('from escooter_stability.exploration import run\n'
            'from escooter_stability.exploration.run import _local_cluster\n'
            'import pandas, pyarrow.parquet\n')
    assert loaded_modules(code) & set(HEAVY) == set(HEAVY[2:])


def test_only_the_batched_analysis_compiles_with_numba():
    code = ('from escooter_stability.parameters import preset\n'
            'from escooter_stability.model import LinearizedModel\n'
            'from escooter_stability.analysis import stability\n'
            'import escooter_stability.ros.stability_node\n'
            'import escooter_stability.cli\n'
            "stability(LinearizedModel(preset('seat-exs-es2')))\n")
    assert 'numba' not in loaded_modules(code)
    batched = 'import escooter_stability.analysis.batched.stability\n'
    assert 'numba' in loaded_modules(code + batched)
