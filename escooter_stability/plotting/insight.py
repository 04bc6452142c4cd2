"""
PNG plots of the insight tools: mode shapes, linear time responses, sensitivities.

* :func:`plot_modes`: per mode a phasor diagram of its eigenvector (like
  bicycleparameters' ``plot_eigenvectors``) and its free time history of lean, steer
  and yaw (like ``plot_mode_simulations``);
* :func:`plot_response`: the states of a :class:`~.analysis.LinearResponse`;
* :func:`plot_sensitivities`: bar charts of the elasticities of the boundaries.

matplotlib is imported only when a plot is drawn (see :mod:`.plotting`).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from .figures import MODE_COLOURS, pyplot

__all__ = ['plot_modes', 'plot_response', 'plot_sensitivities']

#: Colour and label of the states drawn in the mode and response plots.
STATE_STYLE = {
    'phi_b': ('#1f77b4', r'lean $\phi_b$'), 'delta': ('#d62728', r'steer $\delta$'),
    'psi_b': ('#2ca02c', r'yaw $\psi_b$'), 's': ('#ff7f0e', '$s$'),
    'theta_SR': ('#9467bd', r'$\theta_{SR}$'), 'y_b': ('#8c564b', '$y_b$'),
}
_LATERAL_SHOWN = ('phi_b', 'delta', 'psi_b')
_SUSPENSION_SHOWN = ('s', 'theta_SR')


def _shown(mode):
    return _SUSPENSION_SHOWN if 'suspension' in mode.name else _LATERAL_SHOWN


def _history_span(mode) -> float:
    """Two periods or three time constants (the longer), within 0.2-10 s."""
    z = mode.eigenvalue
    spans = [3.0 / abs(z.real) if z.real != 0 else 10.0]
    if z.imag != 0:
        spans.append(2.0 * 2.0 * math.pi / abs(z.imag))
    return min(max(max(spans), 0.2), 10.0)


def plot_modes(result, path: str, title: Optional[str] = None) -> str:
    """
    Plot the phasors and time histories of every mode of a :class:`ModeShapes`.

    The phasors of lean, steer and yaw (s and theta_SR for a suspension mode) are
    scaled to the largest of them, so each diagram is readable; the time histories
    Re(w e^{lambda t}) use the eigenvector's own scaling (largest coordinate 1).
    """
    plt = pyplot()
    modes = result.modes
    n = len(modes)
    fig = plt.figure(figsize=(3.0 * n + 0.4, 6.4))
    for k, mode in enumerate(modes):
        shown = _shown(mode)
        comps = np.array([mode.component(s) for s in shown])
        scale = np.max(np.abs(comps)) or 1.0
        ax = fig.add_subplot(2, n, k + 1, projection='polar')
        for state, c in zip(shown, comps / scale):
            colour, label = STATE_STYLE[state]
            ax.annotate('', xy=(np.angle(c), abs(c)), xytext=(0.0, 0.0),
                        arrowprops={'arrowstyle': '->', 'color': colour, 'lw': 1.6})
            ax.plot([], [], color=colour, label=label)
        ax.set_rmax(1.05)
        ax.set_rticks([0.5, 1.0])
        ax.tick_params(labelsize=6)
        z = mode.eigenvalue
        ax.set_title(f'{mode.name}\n$\\lambda$ = {z.real:.3g} {z.imag:+.3g}i 1/s',
                     fontsize=8, color=MODE_COLOURS.get(mode.name, 'k'))
        if k == 0 or shown != _shown(modes[k - 1]):
            ax.legend(loc='upper left', bbox_to_anchor=(-0.35, 1.25), fontsize=6)
        ax_t = fig.add_subplot(2, n, n + k + 1)
        t = np.linspace(0.0, _history_span(mode), 400)
        x = mode.history(t)
        for state in shown:
            colour, label = STATE_STYLE[state]
            ax_t.plot(t, x[:, result.states.index(state)], color=colour, lw=1.2,
                      label=label)
        ax_t.axhline(0.0, color='k', lw=0.5)
        ax_t.set_xlabel('t [s]', fontsize=8)
        ax_t.tick_params(labelsize=7)
        ax_t.grid(True, lw=0.3, alpha=0.5)
        if k == 0:
            ax_t.set_ylabel('free motion [rad, m]', fontsize=8)
        ax_t.legend(fontsize=6, loc='best')
    fig.suptitle((title + ': ' if title else '') + f'mode shapes at v = {result.speed:g} m/s '
                 '(phasors scaled to the largest shown)', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_response(response, path: str,
                  panels: Sequence[Sequence[str]] = (('phi_b', 'delta'), ('psi_b',)),
                  title: Optional[str] = None) -> str:
    """Plot groups of states (one panel each: lean and steer, yaw) and the inputs."""
    plt = pyplot()
    n = len(panels)
    fig, axes = plt.subplots(n + 1, 1, sharex=True, figsize=(7.0, 2.2 * n + 2.0),
                             gridspec_kw={'height_ratios': [3] * n + [1.4]})
    for ax, states in zip(axes[:-1], panels):
        for state in states:
            colour, label = STATE_STYLE.get(state, (None, state))
            ax.plot(response.time, response.states[:, response.state_names.index(state)],
                    color=colour, lw=1.4, label=label)
        ax.axhline(0.0, color='k', lw=0.5)
        ax.set_ylabel('[rad, m]')
        ax.legend(fontsize=8)
    ax_u = axes[-1]
    for name, colour in zip(response.input_names, ('#17becf', '#e377c2')):
        ax_u.plot(response.time, response.inputs[:, response.input_names.index(name)],
                  color=colour, lw=1.2, label=name)
    ax_u.set_ylabel('input [N m]')
    ax_u.set_xlabel('t [s]')
    ax_u.legend(fontsize=7)
    for a in axes:
        a.grid(True, lw=0.3, alpha=0.5)
    fig.suptitle((title + ': ' if title else '') +
                 f'linear response at v = {response.speed:g} m/s', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


#: Bar colours: green where raising the parameter widens the stable range, red where it
#: narrows it.
WIDENS, NARROWS = '#2ca02c', '#d62728'


def _bars(ax, items, xlabel, title, widens_when_positive=True):
    """
    Horizontal bars of ``items`` [(name, value)], coloured by their effect on the range.

    ``widens_when_positive``: a positive value widens the stable range (the width, the
    upper end); False for a lower end (a stabilizing boundary), where raising the
    boundary narrows the range.
    """
    items = items[::-1]
    values = [x for _, x in items]
    ax.barh(range(len(items)), values,
            color=[WIDENS if (x > 0) == widens_when_positive else NARROWS for x in values])
    ax.set_yticks(range(len(items)))
    ax.set_yticklabels([n for n, _ in items], fontsize=7)
    ax.axvline(0.0, color='k', lw=0.6)
    ax.set_xlabel(xlabel, fontsize=7)
    ax.set_title(title, fontsize=8)
    ax.tick_params(axis='x', labelsize=7)
    ax.grid(True, axis='x', lw=0.3, alpha=0.5)


def plot_sensitivities(result, path: str, top: int = 12, title: Optional[str] = None) -> str:
    """
    Bar charts: the width change of the stable range, then each boundary's elasticities.

    The first panel ranks the parameters by the change of the width of the widest
    self-stable range per +1 % (when there is one); then one panel per distinct
    boundary speed of :class:`Sensitivities`, the ``top`` largest |elasticities|.
    Green bars widen the range, red ones narrow it: on a lower end (the weave speed)
    a positive elasticity raises the end and so narrows the range.
    """
    plt = pyplot()
    rows, seen = [], set()
    for row in result.boundaries:
        key = round(row.speed, 9)
        if key not in seen:
            seen.add(key)
            rows.append(row)
    panels = len(rows) + (1 if result.ranking else 0)
    if not panels:
        fig, ax = plt.subplots(figsize=(6.0, 2.0))
        ax.text(0.5, 0.5, 'no boundary in the speed range: nothing to differentiate',
                ha='center', va='center')
        ax.set_axis_off()
    else:
        fig, axes = plt.subplots(1, panels, figsize=(4.4 * panels, 0.3 * top + 1.8),
                                 squeeze=False)
        axes = list(axes[0])
        if result.ranking:
            ranked = sorted(result.ranking, key=lambda kv: -abs(kv[1]))[:top]
            lo, hi = result.stable_range
            _bars(axes.pop(0), sorted(ranked, key=lambda kv: -kv[1]),
                  'width change [m/s] per +1 %', f'stable range {lo:.2f}-{hi:.2f} m/s')
        for ax, row in zip(axes, rows):
            items = [(k, v['elasticity']) for k, v in row.sensitivities.items()
                     if v['elasticity'] is not None]
            items = sorted(items, key=lambda kv: -abs(kv[1]))[:top]
            _bars(ax, sorted(items, key=lambda kv: -kv[1]), 'elasticity [% per %]',
                  f'{row.mode} {row.direction} at {row.speed:.3f} m/s',
                  widens_when_positive=row.direction != 'stabilizing')
    fig.suptitle((title + ': ' if title else '') + 'sensitivities of the self-stable range '
                 '(green: raising the parameter widens the range, red: narrows it)',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
