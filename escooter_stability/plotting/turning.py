"""
PNG plots of steady turns: the (v, R) stability map and the hands-free branch.

Take a :class:`~escooter_stability.turning.TurnMap` or
:class:`~escooter_stability.turning.HandsFreeBranch`; matplotlib is imported only here,
with the Agg backend.
"""

from __future__ import annotations

import numpy as np

from .figures import PlottingError, pyplot

__all__ = ['PlottingError', 'plot_hands_free', 'plot_turn_map']


def plot_turn_map(m, path: str, title: str = None) -> None:
    """Write the margin over speed x radius, the stable region outlined."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), layout='constrained')
    limit = 5.0
    # One side: against R; both: against the curvature 1/R (straight running is 0).
    one_side = np.all(m.radii > 0) or np.all(m.radii < 0)
    x = m.radii if one_side else 1.0 / m.radii
    order = np.argsort(x)
    x = x[order]
    margin, lean, stable = m.margin[:, order], m.lean[:, order], m.is_stable[:, order]
    xlabel = ('radius R of the rear contact path [m]' if one_side
              else 'curvature 1/R of the rear contact path [1/m]') + ' (> 0 left)'
    for ax, (name, values, label, cmap) in zip(axes, (
            ('margin', np.clip(margin, -limit, limit), 'margin [1/s] (clipped at +-5)',
             'RdBu_r'),
            ('lean', np.degrees(lean), 'lean [deg] (> 0 right)', 'PuOr'))):
        mesh = ax.pcolormesh(x, m.speeds, values, cmap=cmap, shading='nearest',
                             vmin=-np.nanmax(np.abs(values)) if name == 'lean' else -limit,
                             vmax=np.nanmax(np.abs(values)) if name == 'lean' else limit)
        fig.colorbar(mesh, ax=ax, label=label)
        if np.any(stable):
            ax.contourf(x, m.speeds, stable.astype(float), levels=[0.5, 1.5],
                        colors='none', hatches=['//'])
            ax.contour(x, m.speeds, stable.astype(float), levels=[0.5],
                       colors='k', linewidths=1.2)
        missing = np.isnan(margin)
        if np.any(missing):
            ax.contourf(x, m.speeds, missing.astype(float), levels=[0.5, 1.5],
                        colors=['0.6'])
        ax.set_xlabel(xlabel)
        ax.set_ylabel('speed v [m/s]')
    axes[0].set_title('stable turns hatched and outlined; grey: no steady turn')
    axes[1].set_title('lean of the steady turn')
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_hands_free(b, path: str, title: str = None) -> None:
    """Write radius, lean and steer of the hands-free branch against the speed."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout='constrained')
    stable = b.is_stable
    for ax, (values, label) in zip(axes, ((b.radius, 'radius R [m]'),
                                          (np.degrees(b.lean), 'lean [deg] (> 0 right)'),
                                          (np.degrees(b.steer), 'steer [deg] (> 0 left)'))):
        ax.plot(b.speed, values, color='0.6', lw=1.0)
        ax.plot(b.speed[~stable], values[~stable], 'o', ms=3, color='#d62728',
                label='unstable')
        if np.any(stable):
            ax.plot(b.speed[stable], values[stable], 'o', ms=3, color='#2ca02c',
                    label='stable')
        ax.axvline(b.capsize_speed, color='k', ls=':', lw=1)
        ax.set_xlabel('speed v [m/s]')
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_yscale('log')
    axes[0].legend(fontsize=8, title=f'capsize speed {b.capsize_speed:.4f} m/s',
                   title_fontsize=8)
    fig.suptitle((title + ': ' if title else '')
                 + 'hands-free steady turns (T_delta = 0), left half')
    fig.savefig(path, dpi=110)
    plt.close(fig)
