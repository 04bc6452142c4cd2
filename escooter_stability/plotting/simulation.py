"""
PNG plots of time responses: lean, steer, yaw and forward speed, and the ground track.

Takes the output dict of ``escooter-stability simulate`` (see
:mod:`escooter_stability.commands.simulate`); a linear response in ``out['linear']``
is overlaid dashed.  matplotlib is imported only here, with the Agg backend.
"""

from __future__ import annotations

from .figures import PlottingError, pyplot

__all__ = ['PlottingError', 'plot_simulation']


def plot_simulation(out, path: str, title: str = None) -> None:
    """Write lean, steer, yaw, speed against time and the contact-point track."""
    plt = pyplot()
    t, s = out['time'], out['states']
    linear = out.get('linear', {}).get('states')
    fig = plt.figure(figsize=(11, 7), layout='constrained')
    grid = fig.add_gridspec(4, 2, width_ratios=(1.3, 1))
    rows = [('phi_b', 'lean phi_b [rad]'), ('delta', 'steer delta [rad]'),
            ('psi_b', 'yaw psi_b [rad]')]
    axes = []
    for k, (name, label) in enumerate(rows):
        ax = fig.add_subplot(grid[k, 0], sharex=axes[0] if axes else None)
        ax.plot(t, s[name], color='#1f77b4', lw=1.3, label=out['model'])
        if linear is not None:
            ax.plot(t, linear[name], '--', color='#d62728', lw=1.1, label='linear')
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        axes.append(ax)
    axes[0].legend(loc='upper right', fontsize=8)
    ax = fig.add_subplot(grid[3, 0], sharex=axes[0])
    if 'forward_speed' in out:
        ax.plot(t, out['forward_speed'], color='#2ca02c', lw=1.3)
        ax.set_ylabel('forward speed [m/s]')
    else:
        ax.plot(t, out['speed'] + s['v_xb'], color='#2ca02c', lw=1.3)
        ax.set_ylabel('v + v_xb [m/s]')
    ax.set_xlabel('time [s]')
    ax.grid(alpha=0.3)
    track = fig.add_subplot(grid[:, 1])
    if 'contacts' in out:
        c = out['contacts']
        track.plot(c['rear_x'], c['rear_y'], color='#1f77b4', lw=1.2, label='rear contact P')
        track.plot(c['front_x'], c['front_y'], color='#ff7f0e', lw=1.0,
                   label='front contact Q')
    else:
        track.plot(out['speed'] * t + s['x_b'], s['y_b'], color='#1f77b4', lw=1.2,
                   label='G_B (linear)')
    track.set_xlabel('x [m]')
    track.set_ylabel('y [m]')
    track.set_aspect('equal', adjustable='datalim')  # metres the same both ways
    track.set_title('ground track')
    track.legend(fontsize=8)
    track.grid(alpha=0.3)
    fall = out.get('fall')
    fig.suptitle((f'{title}: ' if title else '')
                 + f'{out["model"]} response from v = {out["speed"]:g} m/s'
                 + (f' - {fall}' if fall else ''), fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
