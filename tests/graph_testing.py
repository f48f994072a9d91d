"""Helpers of the whole-graph tests: paths, the launch runner as a process, polling."""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
WORKSPACE = REPO / 'ros2_ws'
RUNNER = WORKSPACE / 'tools' / 'launch_runner.py'
LAUNCH = WORKSPACE / 'launch'


class LaunchedGraph:
    """A launch_runner process and what it printed."""

    def __init__(self, launch_file: Path, *arguments: str, log_path: Path):
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.process = subprocess.Popen(
            [sys.executable, str(RUNNER), str(launch_file), *arguments],
            stdout=self._log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors='replace')

    def child_pids(self):
        """Pids of the nodes the runner said it started."""
        pids = []
        for line in self.output().splitlines():
            if line.startswith('[launch] started ') and '(pid ' in line:
                pids.append(int(line.split('(pid ')[1].split(')')[0]))
        return pids

    def stop(self, sig=signal.SIGTERM, timeout=30.0) -> int:
        if self.process.poll() is None:
            self.process.send_signal(sig)
        try:
            return self.process.wait(timeout=timeout)
        finally:
            self._log.close()


def wait_for(predicate, timeout: float, interval: float = 0.2):
    """Poll predicate() until it is true or timeout seconds pass; return its last value."""
    deadline = time.monotonic() + timeout
    value = predicate()
    while not value and time.monotonic() < deadline:
        time.sleep(interval)
        value = predicate()
    return value
