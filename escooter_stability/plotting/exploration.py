"""
The picture of an exploration: marginals, pairwise heat maps, fraction self-stable.

First row: for each varied quantity, the fraction of self-stable designs against it
(binned); second row: the mean width of the widest stable range.  Below: for each pair
of varied quantities, the mean widest stable width (m/s) over the pair (binned),
averaged over the other quantities.  The title gives the fraction of valid designs that are
self-stable somewhere in the speed range.
"""

from __future__ import annotations

from itertools import combinations
import math
from typing import Sequence

import numpy as np

from .figures import parameter_label, pyplot

__all__ = ['plot_exploration']


def _bins(values, count):
    lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
    unique = np.unique(values)
    if len(unique) <= count:  # a grid axis: one bin per value
        edges = np.concatenate([[unique[0] - 0.5], (unique[1:] + unique[:-1]) / 2,
                                [unique[-1] + 0.5]]) if len(unique) > 1 else \
            np.array([lo - 0.5, lo + 0.5])
        return edges, unique
    edges = np.linspace(lo, hi, count + 1)
    return edges, (edges[1:] + edges[:-1]) / 2


def _binned_mean(x_idx, y, n):
    total = np.bincount(x_idx, weights=y, minlength=n)
    count = np.bincount(x_idx, minlength=n)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(count > 0, total / count, np.nan)


def plot_exploration(frame, names: Sequence[str], path: str, title: str = '') -> None:
    """Draw the exploration in ``frame`` (one row per sample) over ``names`` to PNG."""
    plt = pyplot()
    valid = frame[frame['valid']]
    d, n = len(names), len(valid)
    pairs = list(combinations(range(d), 2))
    cols = max(d, min(len(pairs), 4), 1)
    rows = 2 + math.ceil(len(pairs) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.9 * rows), squeeze=False,
                             layout='constrained')
    width = valid['widest_width'].to_numpy(float)
    stable = valid['self_stable'].to_numpy(float)
    # About 25 samples per bin on the marginals, 8 per cell on the heat maps.
    bins_1d = int(np.clip(n // 25, 4, 25))
    bins_2d = int(np.clip(math.isqrt(max(n // 8, 1)), 4, 20))
    for j, name in enumerate(names):
        x = valid[name].to_numpy(float)
        idx, centres = _binned(x, bins_1d)
        axes[0, j].plot(centres, _binned_mean(idx, stable, len(centres)), 'o-',
                        color='#2ca02c', ms=3)
        axes[0, j].set_ylim(-0.02, 1.02)
        axes[0, j].set_xlabel(parameter_label(name), fontsize=8)
        axes[1, j].plot(centres, _binned_mean(idx, width, len(centres)), 's-',
                        color='#1f77b4', ms=3)
        axes[1, j].set_xlabel(parameter_label(name), fontsize=8)
    axes[0, 0].set_ylabel('fraction self-stable')
    axes[1, 0].set_ylabel('mean widest\nstable width [m/s]')
    for r in (0, 1):
        for j in range(d, cols):
            axes[r, j].axis('off')
    image = None
    vmax = max(float(np.nanmax(width)) if n else 0.0, 1e-9)
    for k, (a, b) in enumerate(pairs):
        ax = axes[2 + k // cols, k % cols]
        ia, ca = _binned(valid[names[a]].to_numpy(float), bins_2d)
        ib, cb = _binned(valid[names[b]].to_numpy(float), bins_2d)
        grid = _binned_mean(ib * len(ca) + ia, width, len(ca) * len(cb))
        image = ax.pcolormesh(*_corners(ca, cb), grid.reshape(len(cb), len(ca)),
                              cmap='viridis', vmin=0.0, vmax=vmax, shading='flat')
        ax.set_xlabel(parameter_label(names[a]), fontsize=8)
        ax.set_ylabel(parameter_label(names[b]), fontsize=8)
    for k in range(len(pairs), (rows - 2) * cols):
        axes[2 + k // cols, k % cols].axis('off')
    if image is not None:
        fig.colorbar(image, ax=axes[2:].ravel().tolist(),
                     label='mean widest stable width [m/s]')
    total = len(frame)
    fraction = float(stable.mean()) if n else 0.0
    fig.suptitle(f'{title}{": " if title else ""}{fraction:.1%} of {n} valid designs '
                 f'self-stable ({total - n} invalid of {total})')
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _binned(x, count):
    """Return (bin index per value, bin centres); a grid axis gets a bin per value."""
    if not len(x):
        return np.zeros(0, dtype=int), np.array([0.0])
    edges, centres = _bins(x, count)
    return np.clip(np.searchsorted(edges, x, 'right') - 1, 0, len(centres) - 1), centres


def _corners(cx, cy):
    def edges(c):
        if len(c) == 1:
            return np.array([c[0] - 0.5, c[0] + 0.5])
        mid = (c[1:] + c[:-1]) / 2
        return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])
    return np.meshgrid(edges(np.asarray(cx, float)), edges(np.asarray(cy, float)))
