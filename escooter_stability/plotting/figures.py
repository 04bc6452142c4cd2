"""
What every figure shares: matplotlib on the Agg backend, the colour of each mode.

matplotlib is an optional extra (``pip install escooter_stability[plot]``); it is
imported only when a plot is drawn, by :func:`pyplot`.
"""

from ..analysis import CAPSIZE, CASTERING, FRONT_SUSPENSION, REAR_SUSPENSION, WEAVE

__all__ = ['MODE_COLOURS', 'PlottingError', 'pyplot']

#: Colour per mode name, shared by every plot.
MODE_COLOURS = {WEAVE: '#1f77b4', CAPSIZE: '#d62728', CASTERING: '#2ca02c',
                REAR_SUSPENSION: '#9467bd', FRONT_SUSPENSION: '#ff7f0e'}


class PlottingError(RuntimeError):
    """Plotting is not available (matplotlib is not installed)."""


def pyplot():
    """Return matplotlib.pyplot on the Agg backend; :class:`PlottingError` without it."""
    try:
        import matplotlib
    except ImportError:
        raise PlottingError('plotting needs matplotlib: pip install '
                            "'escooter_stability[plot]' (or matplotlib)") from None
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt
    return plt
