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

from .plotting import _pyplot, MODE_COLOURS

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
    plt = _pyplot()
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


def plot_response(response, path: str, states: Sequence[str] = ('phi_b', 'delta', 'psi_b'),
                  title: Optional[str] = None) -> str:
    """Plot the chosen states and the inputs of a linear time response."""
    plt = _pyplot()
    fig, (ax, ax_u) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.6),
                                   gridspec_kw={'height_ratios': [3, 1]})
    for state in states:
        colour, label = STATE_STYLE.get(state, (None, state))
        ax.plot(response.time, response.state(state), color=colour, lw=1.4, label=label)
    ax.axhline(0.0, color='k', lw=0.5)
    ax.set_ylabel('state [rad, m]')
    ax.legend(fontsize=8)
    for name, colour in zip(response.input_names, ('#17becf', '#e377c2')):
        ax_u.plot(response.time, response.inputs[:, response.input_names.index(name)],
                  color=colour, lw=1.2, label=name)
    ax_u.set_ylabel('input [N m]')
    ax_u.set_xlabel('t [s]')
    ax_u.legend(fontsize=7)
    for a in (ax, ax_u):
        a.grid(True, lw=0.3, alpha=0.5)
    fig.suptitle((title + ': ' if title else '') +
                 f'linear response at v = {response.speed:g} m/s', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_sensitivities(result, path: str, top: int = 12, title: Optional[str] = None) -> str:
    """
    Bar charts of the elasticities of each boundary, largest |elasticity| first.

    One panel per boundary of :class:`Sensitivities` (the stable-range ends and the
    weave and capsize speeds), at most ``top`` parameters each.
    """
    plt = _pyplot()
    rows = result.boundaries
    if not rows:
        fig, ax = plt.subplots(figsize=(6.0, 2.0))
        ax.text(0.5, 0.5, 'no boundary in the speed range: nothing to differentiate',
                ha='center', va='center')
        ax.set_axis_off()
    else:
        fig, axes = plt.subplots(1, len(rows), figsize=(4.6 * len(rows), 0.32 * top + 1.6),
                                 squeeze=False)
        for ax, row in zip(axes[0], rows):
            items = sorted(row.sensitivities.items(),
                           key=lambda kv: -abs(kv[1]['elasticity']))[:top][::-1]
            names = [k for k, _ in items]
            values = [v['elasticity'] for _, v in items]
            colours = ['#2ca02c' if x > 0 else '#d62728' for x in values]
            ax.barh(range(len(items)), values, color=colours)
            ax.set_yticks(range(len(items)))
            ax.set_yticklabels(names, fontsize=7)
            ax.axvline(0.0, color='k', lw=0.6)
            ax.set_xlabel('elasticity (% change of the speed per % change)', fontsize=7)
            ax.set_title(f'{row.label}: {row.speed:.3f} m/s', fontsize=8)
            ax.tick_params(axis='x', labelsize=7)
            ax.grid(True, axis='x', lw=0.3, alpha=0.5)
    fig.suptitle((title + ': ' if title else '') + 'sensitivities of the self-stable range',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
