"""Fixtures of the whole-graph tests: a loopback DDS domain and the launch runner."""
from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from graph_testing import LAUNCH, WORKSPACE, LaunchedGraph  # noqa: E402


def pytest_configure(config):
    # Discovery never leaves loopback, whoever runs the tests.
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)  # unicast discovery to them whatever the range
    os.environ.setdefault('ROS_DOMAIN_ID', str(50 + os.getpid() % 50))


@pytest.fixture(scope='session')
def installed_workspace():
    """The colcon install space; skip if the workspace was not built."""
    install = WORKSPACE / 'install'
    if not (install / 'setup.bash').is_file():
        pytest.skip('ros2_ws/install is missing: run bash ros2_ws/setup.sh (ros2_ws/test.sh does)')
    if 'scene_interfaces' not in os.environ.get('AMENT_PREFIX_PATH', ''):
        pytest.skip('the workspace is not sourced: source ros2_ws/env.sh (ros2_ws/test.sh does)')
    return install


@pytest.fixture
def launch_graph(installed_workspace, tmp_path):
    """Start a launch file through the runner; stops it at the end of the test."""
    graphs = []

    def start(name: str, *arguments: str) -> LaunchedGraph:
        path = LAUNCH / name if '/' not in name else Path(name)
        graph = LaunchedGraph(path, *arguments, log_path=tmp_path / f'{path.name}.log')
        graphs.append(graph)
        return graph

    yield start
    for graph in graphs:
        if graph.process.poll() is None:
            graph.stop()
            graph.process.wait(timeout=30)
        for pid in graph.child_pids():
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
