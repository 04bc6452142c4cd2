"""
PNG plots of periodic motion: one orbit, a branch of limit cycles and a slalom map.

Takes plain data (the JSON documents of ``slalom`` and ``limit-cycle``, the arrays of
``slalom-map``), so that the plotting layer knows nothing of the shooting.  matplotlib
is imported only here, with the Agg backend.
"""

from __future__ import annotations

import numpy as np

from .figures import PlottingError, pyplot

__all__ = ['PlottingError', 'plot_branch', 'plot_orbit', 'plot_slalom_map']

_HISTORIES = (('phi_b', 'lean phi_b [rad]'), ('delta', 'steer delta [rad]'),
              ('psi_b', 'yaw psi_b [rad]'), ('y_b', 'lateral y_b [m]'))


def plot_orbit(orbit, path: str, title: str = None) -> None:
    """
    Write one period's time histories and the lean-steer phase portrait.

    ``orbit``: {'time': [...], 'trajectory': {name: [...]}, 'period', 'speed',
    'is_stable'} (``PeriodicOrbit.as_dict(samples=True)``).
    """
    plt = pyplot()
    t, x = np.asarray(orbit['time']), orbit['trajectory']
    fig = plt.figure(figsize=(11, 6.5), layout='constrained')
    grid = fig.add_gridspec(len(_HISTORIES), 2, width_ratios=(1.3, 1))
    axes = []
    for k, (name, label) in enumerate(_HISTORIES):
        ax = fig.add_subplot(grid[k, 0], sharex=axes[0] if axes else None)
        ax.plot(t, x[name], color='#1f77b4', lw=1.3)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        axes.append(ax)
    axes[-1].set_xlabel('time over one period [s]')
    ax = fig.add_subplot(grid[:, 1])
    ax.plot(x['phi_b'], x['delta'], color='#1f77b4', lw=1.3)
    ax.plot(x['phi_b'][0], x['delta'][0], 'o', color='#d62728', label='t = 0')
    ax.set_xlabel('lean phi_b [rad]')
    ax.set_ylabel('steer delta [rad]')
    ax.set_title('lean-steer phase portrait', fontsize=10)
    ax.locator_params(axis='x', nbins=5)  # small leans' long tick labels must not touch
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    verdict = 'stable' if orbit['is_stable'] else 'unstable'
    fig.suptitle(f'{title + ": " if title else ""}v = {orbit["speed"]:.4g} m/s, '
                 f'T = {orbit["period"]:.4g} s, {verdict}', fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_branch(branches, path: str, title: str = None) -> None:
    """
    Write lean amplitude against speed (stable solid, unstable dashed) and the period.

    ``branches``: [(label, {'hopf': {'speed', 'period'}, 'orbits': [{'speed',
    'period', 'amplitudes': {'lean'}, 'is_stable'}]})], one per vehicle.
    """
    if not branches:
        raise PlottingError('no branch to plot')
    plt = pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5), layout='constrained')
    colours = ('#1f77b4', '#d62728', '#2ca02c', '#9467bd')
    for (label, doc), colour in zip(branches, colours):
        v = np.array([o['speed'] for o in doc['orbits']])
        a = np.array([o['amplitudes']['lean'] for o in doc['orbits']])
        T = np.array([o['period'] for o in doc['orbits']])
        stable = np.array([o['is_stable'] for o in doc['orbits']])
        v, a, T = (np.concatenate([[doc['hopf']['speed']], v]), np.concatenate([[0.0], a]),
                   np.concatenate([[doc['hopf']['period']], T]))
        stable = np.concatenate([[stable[0]], stable])
        for k in range(len(v) - 1):  # each segment drawn as its far end's verdict
            style = '-' if stable[k + 1] else '--'
            ax.plot(v[k:k + 2], a[k:k + 2], style, color=colour, lw=1.6,
                    label=label if k == 0 else None)
            bx.plot(v[k:k + 2], T[k:k + 2], style, color=colour, lw=1.6)
        ax.plot(v[0], 0.0, 'o', color=colour)
        ax.axvline(v[0], color=colour, lw=0.6, alpha=0.5)
    ax.set_xlabel('forward speed v [m/s]')
    ax.set_ylabel('lean amplitude [rad]')
    ax.set_title('weave limit cycles (solid stable, dashed unstable; o: Hopf point)',
                 fontsize=9)
    ax.legend(fontsize=8)
    bx.set_xlabel('forward speed v [m/s]')
    bx.set_ylabel('period T [s]')
    for a_ in (ax, bx):
        a_.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_slalom_map(speeds, frequencies, lean, modulus, path: str, title: str = None,
                    axis_label: str = 'steer torque frequency [Hz]') -> None:
    """
    Write the slalom map: lean amplitude and the largest non-trivial |mu|.

    ``lean`` and ``modulus`` are (len(speeds), len(frequencies)) arrays, NaN where no
    orbit was found; the unit circle |mu| = 1 is drawn on both panels.
    """
    plt = pyplot()
    speeds, frequencies = np.asarray(speeds), np.asarray(frequencies)
    lean, modulus = np.asarray(lean, dtype=float), np.asarray(modulus, dtype=float)
    if not np.isfinite(lean).any():
        raise PlottingError('no orbit in the map: nothing to plot')
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout='constrained')
    X, Y = np.meshgrid(speeds, frequencies, indexing='ij')
    with np.errstate(divide='ignore', invalid='ignore'):
        log_lean = np.log10(np.where(lean > 0, lean, np.nan))
        log_mu = np.log10(np.where(modulus > 0, modulus, np.nan))
    panels = ((axes[0], log_lean, 'log10 lean amplitude [rad]', 'viridis'),
              (axes[1], log_mu, 'log10 largest non-trivial |mu|', 'coolwarm'))
    for ax, data, label, cmap in panels:
        finite = data[np.isfinite(data)]
        kwargs = {}
        if cmap == 'coolwarm' and finite.size:  # centred on the unit circle
            spread = max(float(np.max(np.abs(finite))), 1e-6)
            kwargs = {'vmin': -spread, 'vmax': spread}
        mesh = ax.pcolormesh(X, Y, data, cmap=cmap, shading='nearest', **kwargs)
        fig.colorbar(mesh, ax=ax, label=label)
        if np.isfinite(log_mu).sum() >= 4 and np.nanmin(log_mu) < 0 < np.nanmax(log_mu):
            ax.contour(X, Y, np.where(np.isfinite(log_mu), log_mu, 1e9), levels=[0.0],
                       colors='k', linewidths=1.2)
        ax.set_xlabel('forward speed v [m/s]')
        ax.set_ylabel(axis_label)
        ax.grid(alpha=0.2)
    axes[0].set_title('slalom lean amplitude (white: no orbit; black: |mu| = 1)',
                      fontsize=9)
    axes[1].set_title('Floquet stability: blue |mu| < 1 stable, red unstable', fontsize=9)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
