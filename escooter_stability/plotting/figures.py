"""
What every figure shares: matplotlib on the Agg backend, the colour of each mode.

matplotlib is an optional extra (``pip install escooter_stability[plot]``); it is
imported only when a plot is drawn, by :func:`pyplot`.
"""

from ..analysis import CAPSIZE, CASTERING, FRONT_SUSPENSION, REAR_SUSPENSION, WEAVE
from ..parameters import MODEL_SPECS

__all__ = ['MODE_COLOURS', 'parameter_label', 'PlottingError', 'pyplot']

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


def parameter_label(name: str) -> str:
    """
    Return an axis label for a parameter ``name`` (or component ``name[k]``) with its unit.

    The unit is the parameter's spec unit (:data:`..parameters.MODEL_SPECS`): ``m``,
    ``kg m^2``, ...; a dimensionless parameter gets ``[-]``.
    """
    base = name.split('[', 1)[0]
    unit = next((spec.unit for spec in MODEL_SPECS if spec.name == base), '')
    return f'{name} [{unit if unit not in ("", "1") else "-"}]'
