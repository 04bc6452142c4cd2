"""
The picture of an exploration: marginals, pairwise heat maps, fraction self-stable.

Top row: for each varied quantity, the fraction of self-stable designs and the mean
widest stable width against that quantity (binned).  Below: for each pair of varied
quantities, the mean widest stable width (m/s) over the pair (binned), averaged over
the other quantities.  The title gives the fraction of valid designs that are
self-stable somewhere in the speed range.
"""

from __future__ import annotations

from itertools import combinations
import math
from typing import Sequence

import numpy as np

from ..plotting import _pyplot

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


def plot_exploration(frame, names: Sequence[str], path: str, bins: int = 20,
                     title: str = '') -> None:
    """Draw the exploration in ``frame`` (one row per sample) over ``names`` to PNG."""
    plt = _pyplot()
    valid = frame[frame['valid']]
    d = len(names)
    pairs = list(combinations(range(d), 2))
    cols = max(d, min(len(pairs), 4), 1)
    rows = 1 + math.ceil(len(pairs) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 3.0 * rows), squeeze=False)
    width = valid['widest_width'].to_numpy(float)
    stable = valid['self_stable'].to_numpy(bool)
    binned = {}
    for j, name in enumerate(names):
        x = valid[name].to_numpy(float)
        edges, centres = _bins(x, bins) if len(x) else (np.array([0, 1]), np.array([0.5]))
        idx = np.clip(np.searchsorted(edges, x, 'right') - 1, 0, len(centres) - 1)
        binned[j] = (idx, centres)
        ax = axes[0, j]
        ax.plot(centres, _binned_mean(idx, stable.astype(float), len(centres)), 'o-',
                color='#2ca02c', ms=3, label='fraction self-stable')
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(name, fontsize=8)
        ax2 = ax.twinx()
        ax2.plot(centres, _binned_mean(idx, width, len(centres)), 's--', color='#1f77b4',
                 ms=3, label='mean widest width')
        ax2.set_ylabel('mean widest width [m/s]', fontsize=7, color='#1f77b4')
        if j == 0:
            ax.set_ylabel('fraction self-stable', fontsize=7, color='#2ca02c')
    for j in range(d, cols):
        axes[0, j].axis('off')
    image = None
    vmax = max(float(np.nanmax(width)) if len(width) else 0.0, 1e-9)
    for k, (a, b) in enumerate(pairs):
        ax = axes[1 + k // cols, k % cols]
        (ia, ca), (ib, cb) = binned[a], binned[b]
        cell = ib * len(ca) + ia
        grid = _binned_mean(cell, width, len(ca) * len(cb)).reshape(len(cb), len(ca))
        image = ax.pcolormesh(*_corners(ca, cb), grid, cmap='viridis', vmin=0.0,
                              vmax=vmax, shading='flat')
        ax.set_xlabel(names[a], fontsize=8)
        ax.set_ylabel(names[b], fontsize=8)
    for k in range(len(pairs), (rows - 1) * cols):
        axes[1 + k // cols, k % cols].axis('off')
    if image is not None:
        fig.colorbar(image, ax=axes[1:].ravel().tolist(), label='mean widest stable width [m/s]')
    total = len(frame)
    fraction = float(stable.mean()) if len(stable) else 0.0
    fig.suptitle(f'{title}{": " if title else ""}{fraction:.1%} of {len(valid)} valid designs '
                 f'self-stable ({total - len(valid)} invalid of {total})', fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _corners(cx, cy):
    def edges(c):
        if len(c) == 1:
            return np.array([c[0] - 0.5, c[0] + 0.5])
        mid = (c[1:] + c[:-1]) / 2
        return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])
    return np.meshgrid(edges(np.asarray(cx, float)), edges(np.asarray(cy, float)))
