"""
The node's steady-turn judge (ROS-free): a turn table per model, built in the background.

:class:`TurnMonitor` keeps the :class:`~.table.TurnTable` of the current model.  It is
built in a daemon thread when the first turn is measured after a model or
turn-parameter change (answers stay straight running until it is ready; the thread
sleeps as long as it computes, so it takes at most half a processor from the node and
its neighbours), and judges a measured (v, yaw rate): the steady
turn at curvature kappa = yaw rate / v where |kappa| >= ``turning.min_curvature`` and
the table covers it, else None (straight running).  A lookup costs tens of
microseconds; the table states its interpolation error (:attr:`TurnTable.error`).
"""

from __future__ import annotations

import math
import threading
import time

from .steady import TurnSolver
from .table import TurnTable

__all__ = ['TurnMonitor']


class _Cancelled(Exception):
    """The model changed while its table was being built."""


class TurnMonitor:
    """Turn table of the current model and the judgement of each message."""

    def __init__(self):
        self._lock = threading.Lock()
        self._generation = 0
        self.table = None
        self.status = 'disabled'
        self.build_time = math.nan
        self.last = 'straight running'
        self._pending = None

    def rebuild(self, state, config, done=None):
        """Drop the table; the next turn builds that of ``state`` (.parameters)."""
        with self._lock:
            self._generation += 1
            self.table, self._pending = None, None
            key = config.turn_key() if config is not None else None
            if state is None or key is None:
                self.status = 'disabled' if key is None else 'no valid model'
                return
            self.status = 'waiting for the first turn'
            self._pending = (self._generation, state.parameters, config.turn_speeds(),
                             config.turn_max_acceleration, done)

    def _start(self):
        with self._lock:
            pending, self._pending = self._pending, None
            if pending is None:
                return
            self.status = 'building the turn table'
        threading.Thread(target=self._build, args=pending, name='turn-table',
                         daemon=True).start()

    def build_now(self):
        """
        Build the pending table in this thread, at full speed, and return the status.

        For offline use (``replay``): the answers are then those of the node once its
        table is ready. Nothing to do when no table is pending.
        """
        with self._lock:
            pending, self._pending = self._pending, None
            if pending is not None:
                self.status = 'building the turn table'
        if pending is not None:
            self._build(*pending, background=False)
        return self.status

    def _build(self, generation, parameters, speeds, max_acceleration, done,
               background=True):
        start = time.monotonic()

        def pause(seconds):
            time.sleep(seconds)
            if generation != self._generation:   # a newer model: this table is moot
                raise _Cancelled

        try:
            table = TurnTable(TurnSolver(parameters), speeds, max_acceleration,
                              pause=pause if background else None)
            status = 'ready'
        except _Cancelled:
            return
        except Exception as e:  # a model the turn code cannot handle: stay straight
            table, status = None, 'turn table failed: %s' % ' '.join(str(e).split())
        with self._lock:
            if generation != self._generation:
                return
            self.table, self.status = table, status
            self.build_time = time.monotonic() - start
        if done is not None:
            done()

    def judge(self, state, config, speed, yaw_rate):
        """Return the TurnLookup at (speed, yaw_rate), or None for straight running."""
        table = self.table
        if yaw_rate is None or config.turn_key() is None or speed == 0.0:
            self.last = 'straight running'
            return None
        kappa = yaw_rate / speed
        if not math.isfinite(kappa) or abs(kappa) < config.min_curvature:
            self.last = 'straight: |curvature| below turning.min_curvature'
            return None
        if table is None:
            self._start()
            self.last = 'straight: %s' % self.status
            return None
        turn = table.lookup(speed, kappa)
        self.last = ('steady turn' if turn is not None
                     else 'straight: no steady turn in the table at this speed and curvature')
        return turn

    def diagnostics(self, speed, yaw_rate):
        """Return the diagnostics key/values of the turn judgement."""
        out = [('turning', self.last), ('turn_table', self.status)]
        if yaw_rate is not None and speed:
            out.append(('curvature', '%.6g' % (yaw_rate / speed)))
        table = self.table
        if table is not None:
            out += [('turn_table_build_time', '%.3g s' % self.build_time)]
            out += [('turn_table_error_%s' % k, '%.3g' % v) for k, v in table.error.items()]
        return out
