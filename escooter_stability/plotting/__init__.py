"""
PNG figures with matplotlib (Agg), one module per kind of result.

Nothing here is imported at start-up: the commands import a plotting module only
when a plot is asked for, so matplotlib stays an optional dependency (the ``plot``
extra). The plotting modules import the science layers (results, parameters) and
never :mod:`..commands` or :mod:`..ros`.
"""
