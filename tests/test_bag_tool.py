"""bag.py answers broken bags and bad options clearly, Ctrl-C keeps a recording, and
``play --clock`` publishes the bag's time on /clock."""
from __future__ import annotations

import importlib.util
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from graph_testing import WORKSPACE, wait_for
from topic_probe import received_messages

BAG_TOOL = WORKSPACE / 'tools' / 'bag.py'
sys.path.insert(0, str(BAG_TOOL.parent))   # its sibling module arguments.py, as when it runs
_spec = importlib.util.spec_from_file_location('bag_tool', BAG_TOOL)
bag_tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bag_tool)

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


def _write_bag(path, messages=0, start_ns=0, step_ns=10_000_000):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    string = store.types['std_msgs/msg/String']
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/chatter', 'std_msgs/msg/String', typestore=store)
        for i in range(messages):
            writer.write(connection, start_ns + i * step_ns,
                         store.serialize_cdr(string(data='x'), string.__msgtype__))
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
    for hz in (0, -40, 'nan', 'inf', 5000):
        _refused(_bag('play', bag, '--clock', hz), 'clock: expected a rate in (0, 1000] Hz')
    # every message at one stamp: a loop republished them without pause, at full CPU
    _refused(_bag('play', _write_bag(tmp_path / 'instant', messages=2, step_ns=0), '--loop'),
             'all messages have one stamp')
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


S = 1_000_000_000


def test_the_clock_holds_the_first_stamp_through_the_start_delay_then_runs_at_rate():
    timeline = bag_tool.Timeline(first_ns=5 * S, last_ns=9 * S, rate=2.0, start_delay_s=1.5)
    assert [timeline.clock_ns(t) for t in (0.0, 1.0, 1.5)] == [5 * S] * 3
    assert timeline.clock_ns(1.75) == 5 * S + S // 2       # 0.25 s of wall time: 0.5 s of bag
    assert timeline.clock_ns(3.5) == 9 * S                 # the last message, 4 bag s in 2 s
    assert timeline.clock_ns(60.0) == 9 * S                # one pass: it holds the last stamp
    assert timeline.due_s(5 * S) == 1.5 and timeline.due_s(7 * S) == 2.5


def test_a_loop_jumps_the_clock_back_to_the_first_stamp():
    timeline = bag_tool.Timeline(first_ns=5 * S, last_ns=9 * S, rate=2.0, start_delay_s=1.5,
                                 loop=True)
    assert timeline.clock_ns(3.25) == 9 * S - S // 2
    assert timeline.clock_ns(3.75) == 5 * S + S // 2       # 0.25 s into the second pass
    assert timeline.clock_ns(1.5 + 10 * 2.0 + 0.5) == 6 * S  # 0.5 s into the eleventh
    # the first message of a pass is due with the last one of the pass before
    assert timeline.due_s(5 * S, lap=1) == timeline.due_s(9 * S, lap=0) == 3.5


@pytest.mark.parametrize('rate, delay, loop', [(1.0, 0.0, False), (0.5, 1.0, False),
                                               (4.0, 0.25, True)])
def test_every_message_is_due_when_the_clock_reaches_its_stamp(rate, delay, loop):
    stamps = [2 * S, 2 * S + 1, 2 * S + 333_333_333, 3 * S, 7 * S]
    timeline = bag_tool.Timeline(stamps[0], stamps[-1], rate=rate, start_delay_s=delay,
                                 loop=loop)
    for lap in range(3 if loop else 1):
        # looping, the last stamp's instant is the next pass's first (the clock jumps back)
        for stamp in stamps[:-1] if loop else stamps:
            due = timeline.due_s(stamp, lap)
            assert abs(timeline.clock_ns(due) - stamp) <= 2, (lap, stamp)  # float rounding, ns


@pytest.mark.integration
def test_play_clock_publishes_the_bag_time_on_clock(tmp_path):
    """A 1 s bag from 5 s, at --rate 2 --loop --clock 50: /clock at the first stamp during the
    start delay, bag time at twice the wall time, back to 5 s at each loop, best effort."""
    from rosgraph_msgs.msg import Clock

    bag = _write_bag(tmp_path / 'second', messages=11, start_ns=5 * S, step_ns=S // 10)
    with received_messages(Clock, '/clock', bag_tool.clock_qos(), 'clock_probe') as messages:
        player = subprocess.Popen([sys.executable, str(BAG_TOOL), 'play', str(bag), '--rate',
                                   '2', '--loop', '--clock', '50', '--start-delay', '3'],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            def jumps():
                values = [m.clock.sec * S + m.clock.nanosec for _, m in messages]
                return sum(b < a for a, b in zip(values, values[1:]))
            assert wait_for(lambda: jumps() >= 2, timeout=30), messages[-5:]
            player.send_signal(signal.SIGTERM)
            out, err = player.communicate(timeout=30)
        finally:
            player.kill()
    assert player.returncode == 0 and 'published' in out, err
    received = [(wall, m.clock.sec * S + m.clock.nanosec) for wall, m in messages]
    values = [ns for _, ns in received]
    assert values[0] == 5 * S, values[:5]                  # held through the start delay
    assert all(5 * S <= v <= 6 * S for v in values)
    # one full pass between two jumps back: bag time runs at twice the wall time
    back = [i + 1 for i, (a, b) in enumerate(zip(values, values[1:])) if b < a]
    wall, bag_ns = np.array(received[back[0]:back[1]]).T
    slope = np.polyfit(wall - wall[0], (bag_ns - bag_ns[0]) / S, 1)[0]  # a fit: delivery jitters
    assert 1.5 < slope < 2.5, received[back[0]:back[1]]
    ticks = back[1] - back[0]                              # 0.5 s of wall time at 50 Hz
    assert 10 <= ticks <= 30, ticks
