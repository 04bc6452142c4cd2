"""
Bags written by ``simulate --bag`` (and the node's ``record.path``) read by an independent reader.

The reader is the ``mcap`` library with ``mcap-ros2-support`` (its own CDR decoder and
message-definition parser; not ``rosbags``, which writes the bags): the topics, their
types and message counts, and the messages themselves against the simulation's own
output (``simulate --format json`` of the same run). The ``metadata.yaml`` is checked
as ``ros2 bag info`` reads it (rosbag2 version 8: the storage, files, topics with
their types and counts).
"""

import json

from escooter_stability.ros.core import bags
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
from support.cli_runner import run
import yaml

TOPICS = {'odom': 'nav_msgs/msg/Odometry', 'joint_states': 'sensor_msgs/msg/JointState',
          'cmd_vel': 'geometry_msgs/msg/Twist'}


@pytest.fixture(scope='module')
def ride(tmp_path_factory):
    """Return (bag, simulate's JSON) of a 1 s ride from 4 m/s with a 6 m/s command."""
    import contextlib
    import io

    from escooter_stability.cli import main
    path = tmp_path_factory.mktemp('ride') / 'bag'
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(['simulate', '--speed', '4', '--speed-command', '6', '--duration', '1',
                     '--dt', '0.01', '--set', 'handlebar.inertia_scale=0.1',
                     '--initial', 'omega_phi=0.3', '--bag', str(path), '--format', 'json'])
    assert code == 0
    return path, json.loads(out.getvalue())


def test_the_mcap_library_reads_the_topics_types_and_counts(ride):
    path, sim = ride
    files = sorted(path.glob('*.mcap'))
    assert len(files) == 1
    with open(files[0], 'rb') as f:
        summary = make_reader(f).get_summary()
    counts = summary.statistics.channel_message_counts
    found = {c.topic: (summary.schemas[c.schema_id].name, counts[c.id])
             for c in summary.channels.values()}
    n = len(sim['time'])
    assert found == {'odom': (TOPICS['odom'], n), 'joint_states': (TOPICS['joint_states'], n),
                     'cmd_vel': (TOPICS['cmd_vel'], 1)}
    assert all(c.message_encoding == 'cdr' for c in summary.channels.values())


def decoded(path, topic):
    """Return [(log time ns, message)] of ``topic``, decoded by mcap-ros2-support."""
    with open(next(path.glob('*.mcap')), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(m.log_time, msg) for _, _, m, msg in
                reader.iter_decoded_messages(topics=[topic], log_time_order=True)]


def test_the_messages_decode_to_the_simulation(ride):
    path, sim = ride
    odom = decoded(path, 'odom')
    joints = [m for _, m in decoded(path, 'joint_states')]
    command = [m for _, m in decoded(path, 'cmd_vel')]
    assert [t for t, _ in odom] == [round(t * 1e9) for t in sim['time']]
    odom = [m for _, m in odom]
    np.testing.assert_array_equal([m.twist.twist.linear.x for m in odom],
                                  sim['forward_speed'])
    np.testing.assert_array_equal([m.pose.pose.position.x for m in odom],
                                  sim['contacts']['rear_x'])
    heading = 2 * np.arctan2([m.pose.pose.orientation.z for m in odom],
                             [m.pose.pose.orientation.w for m in odom])
    np.testing.assert_allclose(heading, sim['coordinates']['psi_b'], rtol=0, atol=1e-12)
    lean = [m.position[list(m.name).index('lean')] for m in joints]
    np.testing.assert_array_equal(lean, sim['coordinates']['phi_b'])
    assert max(abs(x) for x in lean) > 0.01  # the kick shows
    assert command[0].linear.x == 6.0


def test_metadata_is_what_ros2_bag_info_reads(ride):
    path, sim = ride
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == bags.METADATA_VERSION == 8
    assert info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == [next(path.glob('*.mcap')).name]
    n = len(sim['time'])
    assert info['message_count'] == 2 * n + 1
    topics = {t['topic_metadata']['name']: (t['topic_metadata']['type'], t['message_count'])
              for t in info['topics_with_message_count']}
    assert topics == {'odom': (TOPICS['odom'], n), 'joint_states': (TOPICS['joint_states'], n),
                      'cmd_vel': (TOPICS['cmd_vel'], 1)}
    assert info['duration']['nanoseconds'] == round(sim['time'][-1] * 1e9)


def test_replay_reads_the_odometry(ride, capsys):
    path, sim = ride
    # Without the steady turns: the kick gives yaw rates, whose turn table takes tens of
    # seconds to build (test_replay.py covers the turns).
    code, out, err = run(capsys, 'replay', str(path), '--format', 'json', '--quiet',
                         '--set', 'handlebar.inertia_scale=0.1',
                         '--set', 'turning.enabled=false')
    assert code == 0, err
    doc = json.loads(out)
    assert doc['topic'] == 'odom' and doc['type'] == 'Odometry'
    assert doc['timeline']['speed'] == sim['forward_speed']


def test_the_writer_refuses_an_existing_directory(tmp_path):
    with pytest.raises(bags.BagError, match='exists'):
        bags.BagWriter(tmp_path, [('odom', TOPICS['odom'])])
