"""
Design exploration at scale: N-D samples of any parameters, batched, on Dask.

``sampling`` turns ``--vary`` specifications into a seeded design (grid, Sobol, Latin
hypercube), ``chunks`` evaluates one chunk of samples with the batched analysis,
``dataset`` stores the chunks as an atomic, resumable Parquet dataset, ``run`` drives
the chunks over a scheduler (serial, a LocalCluster on 127.0.0.1, or a cluster) and
``plots`` draws the result; the subcommand is :mod:`..commands.explore`.  Dask, pandas and
pyarrow are imported only here, never by the one-set analysis or the node.
"""
