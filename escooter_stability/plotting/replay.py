"""
The plot of a replayed ride: speed over time in the self-stable band, and the margin.

Takes the timeline rows of ``escooter-stability replay`` (the columns of
:data:`escooter_stability.ros.core.replay.COLUMNS`) and the self-stable speed ranges.
matplotlib is imported only here, with the Agg backend.
"""

from __future__ import annotations

from .figures import PlottingError, pyplot

__all__ = ['PlottingError', 'plot_replay']


def _stretches(times, flags, end):
    """Return [(start, end)] of the runs of true ``flags`` (each holds to the next time)."""
    out, start = [], None
    for k, flag in enumerate(flags):
        if flag and start is None:
            start = times[k]
        if not flag and start is not None:
            out.append((start, times[k]))
            start = None
    if start is not None:
        out.append((start, end))
    return out


def plot_replay(rows, ranges, path: str, title: str = None) -> None:
    """Write speed against time with the self-stable band shaded, and the margin below."""
    plt = pyplot()
    answered = [r for r in rows if r[3] != 'dropped']
    t = [r[0] for r in answered]
    v = [r[1] for r in answered]
    margin = [r[4] for r in answered]
    end = rows[-1][0] if rows else 0.0
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6), sharex=True,
                                      height_ratios=(2, 1), layout='constrained')
    for k, (low, high) in enumerate(ranges):
        top.axhspan(low, high, color='#2ca02c', alpha=0.15,
                    label='self-stable speeds' if k == 0 else None)
    stretches = _stretches(t, [r[3] == 'unstable' for r in answered], end)
    for k, (a, b) in enumerate(stretches):
        for ax in (top, bottom):
            ax.axvspan(a, b, color='#d62728', alpha=0.12,
                       label='not self-stable' if k == 0 and ax is top else None)
    top.plot(t, v, color='#1f77b4', lw=1.3, label='speed')
    top.set_ylabel('speed [m/s]')
    top.grid(alpha=0.3)
    top.legend(loc='best', fontsize=8)
    bottom.plot(t, margin, color='#9467bd', lw=1.2)
    bottom.axhline(0.0, color='k', lw=0.8)
    bottom.set_ylabel('margin max Re(lambda) [1/s]')
    bottom.set_xlabel('time [s]')
    bottom.grid(alpha=0.3)
    fig.suptitle(title or 'replay', fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
