"""
Reading, counting, coalescing and rate-limiting speeds (:mod:`~.ros.core.speed_input`).

Plain stand-in messages and a hand-driven clock; no ROS.
"""

from types import SimpleNamespace

from escooter_stability.ros.core.speed_input import SPEED_DRAIN
from escooter_stability.ros.core.speed_input import SpeedInput
from escooter_stability.ros.core.status import new_counts
import pytest


def extract(msg):
    return msg.v, msg.yaw


def msg(v, yaw=None):
    return SimpleNamespace(v=v, yaw=yaw)


@pytest.fixture
def speeds():
    dropped = []
    counts = new_counts()
    s = SpeedInput(counts, lambda counter, text: (counts.__setitem__(
        counter, counts[counter] + 1), dropped.append((counter, text))))
    s.dropped = dropped
    return s


def queue(*messages):
    """Return take(): the messages in order, then None; it records how often it ran."""
    items = list(messages)

    def take():
        take.calls += 1
        return items.pop(0) if items else None
    take.calls = 0
    return take


def test_read_converts_counts_and_drops(speeds):
    assert speeds.read(extract, msg(5, 1)) == (5.0, 1.0)
    assert type(speeds.read(extract, msg(5))[0]) is float
    assert speeds.read(extract, msg(3.5)) == (3.5, None)
    for bad in (float('nan'), float('inf'), -float('inf')):
        assert speeds.read(extract, msg(bad)) is None
    assert speeds.read(extract, msg('fast')) is None          # ValueError
    assert speeds.read(extract, msg(None)) is None            # TypeError
    assert speeds.read(extract, SimpleNamespace()) is None    # AttributeError
    assert speeds.read(extract, msg(2.0, 'left')) is None     # a yaw rate that is no number
    c = speeds.counts
    assert (c['speed_messages'], c['dropped_non_finite'], c['dropped_unusable']) == (10, 3, 4)
    assert speeds.dropped[0] == ('dropped_non_finite', 'non-finite speed nan dropped')
    assert speeds.dropped[-1] == ('dropped_unusable', 'speed message without a usable speed')


def test_newest_reads_the_queue_and_supersedes_all_but_the_newest(speeds):
    take = queue(msg(2.0), msg(float('nan')), msg(3.0, 0.1), msg('x'))
    assert speeds.newest(extract, msg(1.0), take) == (3.0, 0.1)
    c = speeds.counts
    # 5 read: 3 usable (2 superseded), 1 non-finite, 1 unusable; every one counted once
    assert c['speed_messages'] == 5 and c['speeds_superseded'] == 2
    assert c['dropped_non_finite'] == 1 and c['dropped_unusable'] == 1
    assert take.calls == 5  # four messages and the None that ends the queue


def test_newest_of_nothing_usable_is_none(speeds):
    assert speeds.newest(extract, msg(float('nan')), queue(msg('x'))) is None
    assert speeds.counts['speeds_superseded'] == 0
    assert speeds.newest(extract, msg(4.0), queue()) == (4.0, None)
    assert speeds.counts['speeds_superseded'] == 0


def test_newest_reads_at_most_drain_more():
    counts = new_counts()
    s = SpeedInput(counts, lambda counter, text: None)
    take = queue(*[msg(float(k)) for k in range(10)])
    assert s.newest(extract, msg(0.5), take, drain=4) == (3.0, None)
    assert take.calls == 4 and counts['speed_messages'] == 5
    assert counts['speeds_superseded'] == 4
    assert SPEED_DRAIN == 1000


def test_without_a_rate_limit_every_newest_speed_is_answered_at_once(speeds):
    speeds.answered(10.0)
    assert speeds.offer((5.0, None), 10.0, 0.0) == (5.0, None)
    assert speeds.held is None and speeds.due(10.0, 0.0) is None


def test_the_rate_limit_holds_and_supersedes(speeds):
    rate = 10.0  # Hz: at least 0.1 s between answers
    assert speeds.offer((1.0, None), 0.0, rate) == (1.0, None)  # nothing answered yet
    speeds.answered(1.0)
    assert speeds.offer((2.0, None), 1.05, rate) is None
    assert speeds.held == (2.0, None)
    assert speeds.offer((3.0, None), 1.06, rate) is None  # supersedes the held one
    assert speeds.counts['speeds_superseded'] == 1 and speeds.held == (3.0, None)
    assert speeds.due(1.0999, rate) is None
    assert speeds.due(1.1, rate) == (3.0, None) and speeds.held is None
    assert speeds.due(1.2, rate) is None  # nothing held
    speeds.answered(1.1)
    assert speeds.offer((4.0, None), 1.25, rate) == (4.0, None)  # 0.15 s later
    assert speeds.counts['speeds_superseded'] == 1


def test_release_hands_back_the_held_speed_once(speeds):
    speeds.answered(0.0)
    assert speeds.offer((7.0, 0.2), 0.01, 2.0) is None
    assert speeds.release() == (7.0, 0.2)
    assert speeds.release() is None


def test_defect1_negative_and_huge_speeds_were_answered():
    """Outside [0, speed.max] a speed is dropped and counted; -0 is answered as +0."""
    import math
    counts, dropped = new_counts(), []

    def drop(counter, text):
        counts[counter] += 1
        dropped.append((counter, text))
    s = SpeedInput(counts, drop, 100.0)
    for v in (-5.0, -1e-300, 1e80, 1e100, math.nextafter(100.0, 200.0), -1e300):
        assert s.read(extract, msg(v)) is None, v
    assert counts['dropped_out_of_range'] == 6 and counts['dropped_non_finite'] == 0
    assert dropped[2] == ('dropped_out_of_range',
                          'speed 1e+80 m/s dropped: outside [0, 100] m/s (speed.max)')
    zero = s.read(extract, msg(-0.0))
    assert zero == (0.0, None) and math.copysign(1.0, zero[0]) == 1.0
    assert s.read(extract, msg(100.0)) == (100.0, None)
    s.speed_max = 20.0
    assert s.read(extract, msg(20.5)) is None and counts['dropped_out_of_range'] == 7
    assert s.read(extract, msg(3.0, float('nan'))) is None
    assert counts['dropped_non_finite'] == 1
