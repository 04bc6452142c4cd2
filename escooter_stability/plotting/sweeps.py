"""
PNG plots in the paper's style: Re(lambda) and Im(lambda) against the speed v.

Modes keep one colour everywhere (:data:`.figures.MODE_COLOURS`), scenarios of a
study are told apart by the line style, the self-stable speed band is shaded and its
ends are annotated.
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from .figures import MODE_COLOURS, parameter_label, pyplot

__all__ = ['plot_design_map', 'plot_stability', 'plot_study']

_STYLES = ('-', '--', ':', '-.')
_BAND = '#2ca02c'


def _draw_sweep(ax_re, ax_im, sweep, style='-', label=None, seen=None):
    """Draw the physical columns of a sweep; return the mode names drawn."""
    v = sweep.speeds
    seen = set() if seen is None else seen
    for j, name in enumerate(sweep.modes):
        if sweep.trivial[j]:
            continue
        colour = MODE_COLOURS.get(name, 'k')
        lam = sweep.eigenvalues[:, j]
        legend = name if name not in seen else None
        seen.add(name)
        ax_re.plot(v, lam.real, style, color=colour, lw=1.4, label=legend)
        im = np.where(lam.imag > 0, lam.imag, np.nan)
        if ax_im is not None:
            ax_im.plot(v, im, style, color=colour, lw=1.4)
    return seen


def _shade(ax, ranges, alpha=0.12, label='self-stable'):
    for k, (lo, hi) in enumerate(ranges):
        ax.axvspan(lo, hi, color=_BAND, alpha=alpha, lw=0, label=label if k == 0 else None)


def _annotate(ax, boundaries, y=0.0):
    for b in boundaries:
        ax.axvline(b.speed, color='0.3', lw=0.8, ls=':')
        ax.annotate(f'{b.speed:.3f} ({b.mode})', xy=(b.speed, y), xytext=(-2, 4),
                    textcoords='offset points', fontsize=6.5, va='bottom', ha='right',
                    rotation=90, color='0.15')


def _re_limits(sweeps, clip):
    lo, hi = clip
    values = np.concatenate([s.eigenvalues[:, ~s.trivial].real.ravel() for s in sweeps])
    values = values[np.isfinite(values)]
    if values.size == 0:
        return lo, hi
    return max(lo, float(values.min()) - 0.5), min(hi, float(values.max()) + 0.5)


def plot_stability(result, path: str, title: Optional[str] = None,
                   re_clip: Tuple[float, float] = (-10.0, 10.0)) -> str:
    """Plot one :class:`StabilityResult` (its sweep, stable band, boundaries) to ``path``."""
    plt = pyplot()
    sweep = result.sweep
    fig, (ax_re, ax_im) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 6.5))
    _draw_sweep(ax_re, ax_im, sweep)
    ax_re.axhline(0.0, color='k', lw=0.8)
    lo, hi = _re_limits([sweep], re_clip)
    ax_re.set_ylim(lo, hi)
    for ax in (ax_re, ax_im):
        _shade(ax, result.stable_ranges, label='self-stable' if ax is ax_re else None)
    _annotate(ax_re, result.boundaries)
    ax_re.set_ylabel(r'Re($\lambda$) [1/s]')
    ax_im.set_ylabel(r'Im($\lambda$) [1/s]')
    ax_im.set_xlabel('v [m/s]')
    ax_im.set_ylim(bottom=0.0)
    ax_re.set_xlim(sweep.speeds[0], sweep.speeds[-1])
    ax_re.legend(loc='lower left', fontsize=8, ncol=3)
    ranges = ', '.join(f'{a:.2f}-{b:.2f}' for a, b in result.stable_ranges) or 'none'
    fig.suptitle((title + '\n' if title else '') + f'self-stable: {ranges} m/s', fontsize=10)
    for ax in (ax_re, ax_im):
        ax.grid(True, lw=0.3, alpha=0.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_study(study, path: str, re_clip: Tuple[float, float] = (-10.0, 10.0),
               im: bool = True) -> str:
    """Plot a :class:`~escooter_stability.analysis.Study`: one column per panel."""
    plt = pyplot()
    n = len(study.panels)
    rows = 2 if im else 1
    fig, axes = plt.subplots(rows, n, sharex=True, squeeze=False,
                             figsize=(5.2 * n + 0.6, 3.4 * rows + 0.8))
    sweeps = [c.sweep for p in study.panels for c in p.curves]
    lo, hi = _re_limits(sweeps, re_clip)
    for col, panel in enumerate(study.panels):
        ax_re = axes[0, col]
        ax_im = axes[1, col] if im else None
        seen = set()
        handles = []
        for k, curve in enumerate(panel.curves):
            style = _STYLES[k % len(_STYLES)]
            _draw_sweep(ax_re, ax_im, curve.sweep, style=style, seen=seen)
            handles.append((style, curve))
            band_alpha = 0.10 if len(panel.curves) > 1 else 0.14
            _shade(ax_re, curve.result.stable_ranges, alpha=band_alpha, label=None)
            if ax_im is not None:
                _shade(ax_im, curve.result.stable_ranges, alpha=band_alpha, label=None)
            _annotate(ax_re, curve.result.boundaries)
        ax_re.axhline(0.0, color='k', lw=0.8)
        ax_re.set_ylim(lo, hi)
        ax_re.set_title(panel.title, fontsize=9)
        ax_re.set_ylabel(r'Re($\lambda$) [1/s]')
        mode_legend = ax_re.legend(loc='lower left', fontsize=7, ncol=2, title='mode',
                                   title_fontsize=7)
        ax_re.add_artist(mode_legend)
        lines = [ax_re.plot([], [], style, color='0.2')[0] for style, _ in handles]
        labels = []
        for _, curve in handles:
            ranges = ', '.join(f'{a:.2f}-{b:.2f}' for a, b in curve.result.stable_ranges)
            labels.append(f'{curve.label}: ' + (ranges + ' m/s' if ranges else 'unstable'))
        ax_re.legend(lines, labels, loc='upper right', fontsize=7, title='scenario',
                     title_fontsize=7)
        bottom = axes[rows - 1, col]
        bottom.set_xlabel('v [m/s]')
        if ax_im is not None:
            ax_im.set_ylabel(r'Im($\lambda$) [1/s]')
            ax_im.set_ylim(bottom=0.0)
        for ax in axes[:, col]:
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.set_xlim(sweeps[0].speeds[0], sweeps[0].speeds[-1])
    fig.suptitle(f'{study.title} (paper {study.figures}); shaded: self-stable',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_design_map(dmap, path: str,
                    quantities: Sequence[str] = ('lower', 'upper', 'width')) -> str:
    """Draw heat maps of a :class:`DesignMap`: stable interval bounds and width (m/s)."""
    plt = pyplot()
    titles = {'lower': 'lower bound [m/s]', 'upper': 'upper bound [m/s]',
              'width': 'width [m/s]', 'total_width': 'total stable width [m/s]'}
    n = len(quantities)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.2), squeeze=False)
    x = _axis_values(dmap.values_x)
    y = _axis_values(dmap.values_y)
    for ax, q in zip(axes[0], quantities):
        data = np.array(getattr(dmap, q), dtype=float)
        if q in ('width', 'total_width'):
            data = np.where(dmap.valid, data, np.nan)
        # The colours span the data (a speed range of 0-15 m/s would hide a
        # variation of 4.28-5.00 m/s); widths start at 0.
        mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(data), shading='auto',
                             cmap='viridis', vmin=0.0 if q in ('width', 'total_width')
                             else None)
        fig.colorbar(mesh, ax=ax)
        if np.any(dmap.width > 0) and np.any(dmap.width == 0):
            ax.contour(x, y, (dmap.width > 0).astype(float), levels=[0.5], colors='w',
                       linewidths=1.0)
        ax.set_title(titles.get(q, q), fontsize=9)
        ax.set_xlabel(parameter_label(dmap.name_x))
        ax.set_ylabel(parameter_label(dmap.name_y))
    fig.suptitle(f'Self-stable speed interval, {dmap.v_min:g}-{dmap.v_max:g} m/s '
                 '(blank: none; white line: edge of the stable region)', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _axis_values(values):
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        return np.arange(len(values), dtype=float)
