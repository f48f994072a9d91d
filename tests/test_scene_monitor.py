"""scene_monitor.py: its exit codes and what its summary line says."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

from graph_testing import WORKSPACE

MONITOR = WORKSPACE / 'tools' / 'scene_monitor.py'
# A topic nobody publishes, so that other graphs on the domain do not count.
TOPIC = '/scene_monitor_test_nobody'


def _monitor(*args):
    return subprocess.run([sys.executable, str(MONITOR), '--topic', TOPIC, *map(str, args)],
                          capture_output=True, text=True, timeout=60)


def test_a_duration_that_is_no_time_is_refused(installed_workspace):
    for value in (-1, 0, 'nan'):
        result = _monitor('--duration', value)
        # It listened for no time and reported '0 segment arrays in -1 s', exit 0.
        assert result.returncode == 2 and '--duration: expected seconds > 0' in result.stderr


def test_exit_code_follows_require(installed_workspace):
    result = _monitor('--duration', 1)
    assert result.returncode == 0 and 'scene_monitor: 0 segment arrays in 1 s' in result.stdout
    assert _monitor('--duration', 1, '--require', 1).returncode == 1


def test_ctrl_c_reports_the_time_listened(installed_workspace):
    monitor = subprocess.Popen([sys.executable, str(MONITOR), '--topic', TOPIC, '--duration', '600'],
                               stdout=subprocess.PIPE, text=True)
    time.sleep(6)  # past the interpreter's start-up (rclpy import), into the spin loop
    monitor.send_signal(signal.SIGINT)
    out, _ = monitor.communicate(timeout=30)
    assert monitor.returncode == 0
    listened = int(out.split('segment arrays in ')[1].split()[0])
    assert listened < 600, out  # it said 600 s
