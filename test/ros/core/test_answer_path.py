"""
The node's answer path without ROS (:mod:`escooter_stability.ros.core.answer_path`).

The order is the one docs/ros.md ("Topics") gives: ``~/eigenvalues``, then ``~/turn``,
then the verdict, margin and Jacobian, all before the next answer's. The margins are
the published ones of the Meijaard et al. (2007) benchmark bicycle
(``test/support/meijaard2007.py``, Table 2); the warm-ups last "a second after the last
speed" (docs/ros.md, "The answer path"). The publishers, the turn judge and the clock
are stand-ins that record what they are handed.
"""

from types import SimpleNamespace

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.ros.core.answer_path import AnswerPath
from escooter_stability.ros.core.stability_config import ANALYSIS_SPECS
from escooter_stability.ros.core.stability_config import Config
import numpy as np
import pytest
from support import meijaard2007 as mj

BICYCLE = SimpleNamespace(model=LinearizedModel(preset('meijaard2007-bicycle')))
CONFIG = Config({s.name: s.default for s in ANALYSIS_SPECS})


def published_margin(v):
    return max(z.real for z in mj.published_eigenvalues(v))


class Recorder:
    """The result publishers, the turn judge, the node's callbacks and a clock, recorded."""

    def __init__(self, turn=None):
        self.calls = []
        self.turn = turn
        self.now = 100.0

    def publish_eigenvalues(self, state, answer):
        self.calls.append(('eigenvalues', answer.eigenvalues.copy()))

    def publish_turn(self, turn):
        self.calls.append(('turn', turn))

    def publish_rest(self, state, answer):
        self.calls.append(('rest', answer.margin, answer.jacobian.shape))

    def judge(self, state, config, v, yaw):
        return self.turn if yaw is not None else None

    def path(self):
        return AnswerPath(self, self, lambda: self.calls.append(('owing',)),
                          lambda: self.calls.append(('announce',)),
                          lambda counter, text: self.calls.append(('drop', counter, text)),
                          clock=lambda: self.now)

    def names(self):
        return [call[0] for call in self.calls]


def test_eigenvalues_first_the_rest_owed_and_published_once():
    rec = Recorder()
    path = rec.path()
    assert path.owed_since is None and path.flush() is False
    assert path.answer(BICYCLE, CONFIG, 5.0)
    assert rec.names() == ['eigenvalues', 'owing']
    z = rec.calls[0][1]
    np.testing.assert_allclose(np.sort_complex(z[np.abs(z) > 1e-9]),
                               mj.published_eigenvalues(5.0), rtol=0, atol=1e-8)
    assert path.owed_since == 100.0
    rec.now = 100.0005
    assert path.flush() is True
    assert rec.names() == ['eigenvalues', 'owing', 'rest', 'announce']
    assert rec.calls[2][1] == pytest.approx(published_margin(5.0), abs=1e-8)
    assert rec.calls[2][2] == (BICYCLE.model.size, BICYCLE.model.size)
    assert path.owed_since is None and path.flush() is False
    assert len(rec.calls) == 4


def test_an_answer_owed_goes_out_before_the_next_one():
    rec = Recorder()
    path = rec.path()
    path.answer(BICYCLE, CONFIG, 2.0)
    path.answer(BICYCLE, CONFIG, 8.0)
    assert rec.names() == ['eigenvalues', 'owing', 'rest', 'announce', 'eigenvalues', 'owing']
    assert rec.calls[2][1] == pytest.approx(published_margin(2.0), abs=1e-8)
    # the diagnostics flush without announcing (they are what would be announced)
    assert path.flush(announce=False) is True
    assert rec.names()[6:] == ['rest']
    assert rec.calls[6][1] == pytest.approx(published_margin(8.0), abs=1e-8)


def test_the_last_answer_is_kept_for_the_diagnostics():
    rec = Recorder()
    path = rec.path()
    assert (path.speed, path.yaw, path.stamp, path.result, path.age()) == (
        None, None, None, None, None)
    assert np.isnan(path.margin)
    path.answer(BICYCLE, CONFIG, 8.0)
    rec.now = 102.5
    assert path.speed == 8.0 and path.yaw is None and path.stamp == 100.0
    assert path.age() == 2.5
    assert path.margin == pytest.approx(published_margin(8.0), abs=1e-8)
    # 8 m/s is above the published capsize speed: not self-stable
    assert mj.PUBLISHED['v_c'] < 8.0 and path.margin > 0.0 and not path.result.is_stable


def test_speeds_without_an_answer_are_dropped_and_change_nothing():
    rec = Recorder()
    path = rec.path()
    assert not path.answer(None, CONFIG, 5.0, model_error='rear_body.mass must be positive')
    assert rec.calls == [('drop', 'dropped_no_model',
                          'speed dropped: no valid model (rear_body.mass must be positive)')]
    assert path.speed is None and path.result is None and path.owed_since is None
    path.answer(BICYCLE, CONFIG, 5.0)
    path.flush()
    rec.calls.clear()
    result = path.result
    with np.errstate(all='ignore'):
        assert not path.answer(BICYCLE, CONFIG, 1e300)  # overflows the model
    assert rec.names() == ['drop']
    assert rec.calls[0][1] == 'dropped_unusable'
    assert rec.calls[0][2].startswith('speed 1e+300 dropped: ')
    assert path.speed == 5.0 and path.result is result and path.owed_since is None


def test_a_turn_goes_out_after_the_eigenvalues_with_its_own_verdict():
    turn = SimpleNamespace(eigenvalues=[complex(-1, 2), complex(-1, -2), -0.5], margin=-0.5)
    rec = Recorder(turn)
    path = rec.path()
    path.answer(BICYCLE, CONFIG, 6.0, yaw=0.3)
    assert rec.names() == ['eigenvalues', 'turn', 'owing']
    np.testing.assert_array_equal(rec.calls[0][1], [-1 + 2j, -1 - 2j, -0.5])
    assert rec.calls[1][1] is turn
    assert path.result is turn and path.margin == -0.5 and path.yaw == 0.3


def test_a_republication_is_whole_and_keeps_the_speed_answered():
    rec = Recorder()
    path = rec.path()
    path.answer(BICYCLE, CONFIG, 5.0)
    rec.calls.clear()
    rec.now = 101.0
    path.publish(BICYCLE, CONFIG, 2.0)  # e.g. after a model change
    assert rec.names() == ['rest', 'announce', 'eigenvalues', 'rest']
    assert rec.calls[3][1] == pytest.approx(published_margin(2.0), abs=1e-8)
    assert path.speed == 5.0 and path.stamp == 100.0 and path.owed_since is None
    rec.calls.clear()
    path.republish(BICYCLE, CONFIG)  # at the last speed answered
    assert rec.names() == ['eigenvalues', 'rest']
    assert rec.calls[1][1] == pytest.approx(published_margin(5.0), abs=1e-8)


def test_nothing_to_republish_before_the_first_answer():
    rec = Recorder()
    path = rec.path()
    path.republish(BICYCLE, CONFIG)
    assert rec.calls == [] and path.result is None


def test_warm_ups_for_a_second_after_the_last_answer_publish_nothing():
    rec = Recorder()
    path = rec.path()
    assert not path.wants_warm()
    path.warm(BICYCLE)  # nothing answered yet: nothing to rerun
    path.answer(BICYCLE, CONFIG, 5.0)
    path.flush()
    rec.calls.clear()
    rec.now = 100.999
    assert path.wants_warm()
    path.warm(BICYCLE)
    path.warm(None)
    assert rec.calls == []
    rec.now = 101.0
    assert not path.wants_warm()
    rec.now = 100.5
    path.answer(BICYCLE, CONFIG, 6.0)
    rec.now = 101.4
    assert path.wants_warm()  # from the newest answer


def test_a_warm_up_the_model_cannot_answer_is_left_alone():
    rec = Recorder()
    path = rec.path()
    path.answer(BICYCLE, CONFIG, 5.0)
    path.flush()
    rec.calls.clear()
    path.speed = 1e300  # as if a model change left the last speed without an answer
    with np.errstate(all='ignore'):
        path.warm(BICYCLE)
    assert rec.calls == []
