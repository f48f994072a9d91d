"""run_node, the main of every node: refused start-up parameters end the process with one
line and exit code 2; a bug keeps its traceback; Ctrl-C stops the node cleanly.

Each case runs in a process of its own, as a console script would.
"""
import os
import signal
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')

PROGRAM = '''
import rclpy
from rclpy.node import Node
from perception_node.run_node import run_node


class Refusing(Node):
    def __init__(self):
        raise ValueError('top_k: expected int >= 1, got 0')


class Buggy(Node):
    def __init__(self):
        raise RuntimeError('a bug')


class Interrupted(Node):
    def __init__(self):
        super().__init__('interrupted_node')
        self._timer = self.create_timer(0.01, self.announce)

    def announce(self):
        self._timer.cancel()
        print('spinning', flush=True)

    def destroy_node(self):
        print('destroyed', flush=True)
        super().destroy_node()


class LateInterrupt(Interrupted):
    def destroy_node(self):
        super().destroy_node()
        raise KeyboardInterrupt   # the stop signal reaching Python only after the spin


run_node({case}, '{name}', args=['prog', '--ros-args', '--log-level', '{level}'])
print('after: ok' if not rclpy.ok() else 'after: still initialised', flush=True)
'''


def _start(case, name='test_node', level='info'):
    code = textwrap.dedent(PROGRAM).format(case=case, name=name, level=level)
    return subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _run(case, **kwargs):
    process = _start(case, **kwargs)
    stdout, stderr = process.communicate(timeout=60)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def test_refused_start_up_parameters_end_with_one_line_and_exit_code_2():
    done = _run('Refusing', name='placing_node')
    assert done.returncode == 2, done.stderr
    assert '[placing_node]: cannot start: top_k: expected int >= 1, got 0' in done.stderr
    assert 'Traceback' not in done.stderr


def test_the_refusals_traceback_is_logged_at_debug_level():
    done = _run('Refusing', level='debug')
    assert done.returncode == 2 and 'Traceback' in done.stderr, done.stderr


def test_a_bug_at_start_up_keeps_its_traceback():
    done = _run('Buggy')
    assert done.returncode == 1
    assert 'Traceback' in done.stderr and 'RuntimeError: a bug' in done.stderr


@pytest.mark.parametrize('case', ['Interrupted', 'LateInterrupt'])
def test_ctrl_c_destroys_the_node_and_shuts_rclpy_down(case):
    """LateInterrupt: the SIGINT reaching Python only during the clean-up is no traceback."""
    process = _start(case)
    try:
        assert process.stdout.readline().strip() == 'spinning'
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr, stderr
    assert stdout.split() == ['destroyed', 'after:', 'ok'], stdout
