"""The figure of ``study tyres``: the stable interval and the wobble speed over the tyres."""

from __future__ import annotations

import numpy as np

from .figures import pyplot

__all__ = ['plot_tyre_study']

_ROWS = (('lower', 'lower end of the widest stable interval [m/s]'),
         ('upper', 'upper end [m/s]'),
         ('wobble_speed', 'wobble speed [m/s]'))


def plot_tyre_study(study, path: str, title: str = '') -> str:
    """
    Draw a :class:`~escooter_stability.analysis.tyre_study.TyreStudy` to ``path``.

    One column per scenario (alpha, wheels) and three heat maps over (C_alpha, sigma):
    the widest stable interval's lower and upper ends (the white line is the edge of
    the self-stable region) and the wobble speed, blank where there is none; under
    each column its nonholonomic stable range, the stiff-tyre limit.  A red cross marks
    the base set's tyre (the preset's estimate unless changed).  A scenario with
    neither a stable interval nor a wobble in any cell gets no column: the title says so.
    """
    plt = pyplot()
    shown = [s for s in range(len(study.scenarios)) if np.any(study.valid[s] & (
        (study.width[s] > 0) | np.isfinite(study.wobble_speed[s])))]
    empty = [study.scenarios[s] for s in range(len(study.scenarios)) if s not in shown]
    n = max(len(shown), 1)
    fig, axes = plt.subplots(len(_ROWS), n, figsize=(4.6 * n, 9.0), squeeze=False)
    x, y = np.asarray(study.cornering, float), np.asarray(study.relaxation, float)
    for k, s in enumerate(shown):
        label = study.scenarios[s]
        ranges = study.nonholonomic[s]
        rolling = ('invalid' if ranges is None else ', '.join(
            f'{lo:.2f}-{hi:.2f}' for lo, hi in ranges) + ' m/s' if ranges else 'none')
        width = study.width[s]
        edge = np.any(width > 0) and np.any(width == 0) and len(x) > 1 and len(y) > 1
        for r, (name, what) in enumerate(_ROWS):
            ax = axes[r, k]
            data = np.where(study.valid[s], np.asarray(getattr(study, name)[s], float),
                            np.nan)
            if np.any(np.isfinite(data)):
                mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(data), shading='auto',
                                     cmap='viridis')
                fig.colorbar(mesh, ax=ax)
            else:
                ax.text(0.5, 0.5, f'none in {study.v_min:g}-{study.v_max:g} m/s',
                        ha='center', va='center', transform=ax.transAxes, fontsize=9)
                ax.set_xlim(x.min(), x.max() if x.max() > x.min() else x.min() + 1)
                ax.set_ylim(y.min(), y.max() if y.max() > y.min() else y.min() + 0.1)
            if edge:
                ax.contour(x, y, (width > 0).astype(float), levels=[0.5], colors='w',
                           linewidths=1.0)
            c0, s0 = study.base_tyre
            if x.min() <= c0 <= x.max() and y.min() <= s0 <= y.max():
                ax.plot([c0], [s0], marker='+', color='r', ms=9, mew=1.5)
            if len(x) > 1 and x.min() > 0:
                ax.set_xscale('log')
                ticks = [t for t in (5, 10, 20, 50, 100, 200, 500) if x.min() <= t <= x.max()]
                ax.set_xticks(ticks, [f'{t:g}' for t in ticks])
                ax.minorticks_off()
            ax.set_title(f'{label}\n{what}' if r == 0 else what, fontsize=9)
            ax.set_xlabel('cornering coefficient C_alpha [1/rad]', fontsize=8)
            ax.set_ylabel('relaxation length sigma [m]', fontsize=8)
        axes[-1, k].annotate(f'nonholonomic: self-stable {rolling}', (0.5, -0.3),
                             xycoords='axes fraction', ha='center', fontsize=8)
    if not shown:
        for ax in axes.ravel():
            ax.set_axis_off()
    head = 'Linear tyres on both wheels: the self-stable range and the wobble'
    head = f'{head}\n{title}' if title else head
    if empty:
        head += (f'\n{"; ".join(empty)}: never self-stable and no wobble in '
                 f'{study.v_min:g}-{study.v_max:g} m/s')
    fig.suptitle(head, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
