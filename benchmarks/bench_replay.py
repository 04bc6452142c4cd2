"""
Benchmark of ``escooter-stability replay`` (not a test): messages per second.

A bag of straight running (TwistStamped, speeds across 3-8 m/s, MCAP, written with
``rosbags``) is replayed by the subcommand's own function (bag reading and
deserialization, the speed input rules, the answer, the timeline row); the baseline,
measured in the same run on the same speeds, is the node's answer path alone
(:func:`escooter_stability.ros.core.answer.answer_speed` with its turn judge), what
the live node computes per message. Target (issue 24): >= 5,000 messages/s.

Usage::

    .venv/bin/python benchmarks/bench_replay.py [--count 20000]
    make bench
"""

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'test'))

from escooter_stability.commands.replay import replay  # noqa: E402
from escooter_stability.parameters import preset  # noqa: E402
from escooter_stability.ros.core import answer as speed_answer  # noqa: E402
from escooter_stability.ros.core import bags  # noqa: E402
from escooter_stability.ros.core import stability_config as nc  # noqa: E402
from escooter_stability.ros.core.replay import RideJudge  # noqa: E402
import numpy as np  # noqa: E402
from support.speed_bags import write_speed_bag  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--count', type=int, default=20000)
    args = parser.parse_args()
    speeds = 5.5 + 2.5 * np.sin(np.arange(args.count) / 500.0)
    values = {nc.PRESET: 'seat-exs-es2',
              **preset('seat-exs-es2', **{'handlebar.inertia_scale': 0.1}).as_dict(),
              **{s.name: s.default for s in nc.ANALYSIS_SPECS + nc.TURNING_SPECS}}
    with tempfile.TemporaryDirectory() as tmp:
        path = write_speed_bag(os.path.join(tmp, 'ride'), 'TwistStamped',
                               [(0.01 * k, float(v)) for k, v in enumerate(speeds)])
        bag = bags.open_speed_bag(path)
        start = time.perf_counter()
        rows, _ = replay(bag, values)
        replay_time = time.perf_counter() - start
    judge = RideJudge(values, 'TwistStamped')
    start = time.perf_counter()
    for v in speeds:
        speed_answer.answer_speed(judge.turns, judge.analysis, judge.config, float(v), None)
    answer_time = time.perf_counter() - start
    assert len(rows) == args.count
    rate, baseline = args.count / replay_time, args.count / answer_time
    print('replay: %d messages in %.2f s: %.0f messages/s (target >= 5000)'
          % (args.count, replay_time, rate))
    print("the node's answer path alone: %.0f answers/s; replay / answer = %.2f"
          % (baseline, rate / baseline))


if __name__ == '__main__':
    main()
