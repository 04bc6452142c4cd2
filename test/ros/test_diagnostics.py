"""The ``/diagnostics`` message of both nodes (:mod:`escooter_stability.ros.diagnostics`)."""

from builtin_interfaces.msg import Time
from escooter_stability.ros.diagnostics import diagnostic_array
from escooter_stability.ros.diagnostics import LEVELS
import pytest


def test_levels_are_those_of_diagnostic_msgs():
    # diagnostic_msgs/msg/DiagnosticStatus.msg: byte OK=0, WARN=1, ERROR=2, STALE=3
    assert LEVELS == {'OK': b'\x00', 'WARN': b'\x01', 'ERROR': b'\x02', 'STALE': b'\x03'}


def test_one_status_with_its_values_in_order():
    stamp = Time(sec=12, nanosec=345)
    msg = diagnostic_array(stamp, 'WARN', 'escooter_stability: self-stability',
                           'not self-stable', 'e-scooter model (p)',
                           [('speed', '5.000000'), ('b', ''), ('a', '1')])
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345)
    (status,) = msg.status
    assert status.level == b'\x01'
    assert status.name == 'escooter_stability: self-stability'
    assert status.message == 'not self-stable'
    assert status.hardware_id == 'e-scooter model (p)'
    assert [(kv.key, kv.value) for kv in status.values] == [
        ('speed', '5.000000'), ('b', ''), ('a', '1')]


def test_an_unknown_level_is_an_error():
    with pytest.raises(KeyError):
        diagnostic_array(Time(), 'FINE', 'n', 'm', 'h', [])
