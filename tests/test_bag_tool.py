"""bag.py answers broken bags and bad options clearly, and Ctrl-C keeps a recording."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from graph_testing import WORKSPACE, wait_for

BAG_TOOL = WORKSPACE / 'tools' / 'bag.py'

PUBLISHER = '''
import rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('bag_tool_test_publisher')
pub = node.create_publisher(String, '/bag_tool_test', 10)
node.create_timer(0.05, lambda: pub.publish(String(data='x')))
try:
    rclpy.spin(node)
except (KeyboardInterrupt, Exception):  # Ctrl-C, or ExternalShutdownException
    pass
'''


def _bag(*args, timeout=60):
    return subprocess.run([sys.executable, str(BAG_TOOL), *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def _write_bag(path, messages=0):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    string = store.types['std_msgs/msg/String']
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/chatter', 'std_msgs/msg/String', typestore=store)
        for i in range(messages):
            writer.write(connection, i * 10_000_000, store.serialize_cdr(string(data='x'),
                                                                         string.__msgtype__))
    return path


def _refused(result, text):
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.startswith('bag: ') and text in result.stderr, result.stderr
    assert 'Traceback' not in result.stderr


def test_broken_bags_are_answered_without_traceback(tmp_path):
    bag = _write_bag(tmp_path / 'broken', messages=3)
    (bag / 'broken.mcap').write_bytes((bag / 'broken.mcap').read_bytes()[:100])
    _refused(_bag('info', bag), 'magic')
    bag = _write_bag(tmp_path / 'corrupt_yaml', messages=3)
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [\n')
    _refused(_bag('info', bag), 'YAML')
    _refused(_bag('play', bag), 'YAML')
    bag = _write_bag(tmp_path / 'no_storage', messages=3)
    (bag / 'no_storage.mcap').unlink()
    _refused(_bag('info', bag), 'missing')


def test_play_options_are_checked(tmp_path):
    bag = _write_bag(tmp_path / 'three', messages=3)
    _refused(_bag('play', bag, '--rate', 'nan'), 'rate: expected > 0')
    _refused(_bag('play', bag, '--start-delay', -1), 'start_delay')
    played = _bag('play', bag, '--topics', '/chatter', '/nope', '--start-delay', 0)
    assert played.returncode == 0 and 'published 3 messages' in played.stdout, played.stderr
    assert "no topic ['/nope']" in played.stderr


def test_every_option_says_what_it_does():
    for command in ('record', 'play'):
        lines = _bag(command, '--help').stdout.splitlines()
        for i, line in enumerate(lines):
            if line.startswith('  --'):
                # help text follows the metavar on the line, or fills the next, indented line
                same_line = len(line.split('  ')) > 2
                next_line = i + 1 < len(lines) and lines[i + 1].startswith(' ' * 10)
                assert same_line or next_line, f'{command}: {line.strip()} has no help text'


def test_record_options_are_checked(tmp_path):
    # They recorded nothing and closed an empty bag, exit 0.
    for option, value, text in (('--duration', 'nan', '--duration: expected seconds > 0'),
                                ('--duration', -1, '--duration: expected seconds > 0'),
                                ('--max-messages', 0, '--max-messages: expected >= 1')):
        result = _bag('record', tmp_path / 'out', '/chatter', option, value)
        assert result.returncode == 2 and text in result.stderr, result.stderr
        assert not (tmp_path / 'out').exists()


def test_empty_bag_plays_nothing_and_will_not_loop(tmp_path):
    bag = _write_bag(tmp_path / 'empty')
    info = _bag('info', bag)
    assert info.returncode == 0 and 'messages: 0' in info.stdout
    played = _bag('play', bag, '--start-delay', 0)
    assert played.returncode == 0 and 'published 0 messages' in played.stdout
    # It spun at full CPU for ever and ignored SIGTERM.
    _refused(_bag('play', bag, '--loop', '--start-delay', 0, timeout=30), 'nothing to loop')


@pytest.mark.integration
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_stopping_an_open_ended_recording_keeps_the_bag(tmp_path, sig):
    publisher = subprocess.Popen([sys.executable, '-c', PUBLISHER])
    bag = tmp_path / 'stopped'
    recorder = subprocess.Popen([sys.executable, str(BAG_TOOL), 'record', str(bag),
                                 '/bag_tool_test'], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    try:
        # The writer creates the storage file once the topic was discovered.
        assert wait_for(lambda: list(bag.glob('*.mcap')), timeout=30)
        time.sleep(1.5)
        recorder.send_signal(sig)
        out, err = recorder.communicate(timeout=30)
    finally:
        recorder.kill()
        publisher.send_signal(signal.SIGINT)
        publisher.wait(timeout=30)
    # It ended in ExternalShutdownException, exit 1 and a bag with no metadata.yaml.
    assert recorder.returncode == 0, err
    assert 'recorded' in out
    info = _bag('info', bag)
    assert info.returncode == 0, info.stderr
    count = int(info.stdout.split('messages: ')[1].split()[0])
    assert count >= 5, info.stdout
