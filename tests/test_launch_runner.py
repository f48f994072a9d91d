"""The launch runner reads the YAML launch format (no processes started here)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from graph_testing import LAUNCH, RUNNER

spec = importlib.util.spec_from_file_location('launch_runner', RUNNER)
launch_runner = importlib.util.module_from_spec(spec)
sys.modules['launch_runner'] = launch_runner  # dataclasses look their module up
spec.loader.exec_module(launch_runner)


def test_substitutions(monkeypatch):
    monkeypatch.setenv('HH_TEST_VALUE', 'abc')
    args = {'rate': '2.0'}
    assert launch_runner.substitute('x $(var rate) y', args) == 'x 2.0 y'
    assert launch_runner.substitute('$(env HH_TEST_VALUE)', args) == 'abc'
    assert launch_runner.substitute('$(env HH_NOT_SET fallback)', args) == 'fallback'
    with pytest.raises(launch_runner.LaunchError, match='undefined launch argument'):
        launch_runner.substitute('$(var missing)', args)
    with pytest.raises(launch_runner.LaunchError, match='unsupported substitution'):
        launch_runner.substitute('$(command ls)', args)


def test_graph_launch_file_resolves_to_ros2_run_commands(installed_workspace):
    specs = launch_runner.parse_launch(LAUNCH / 'scene_graph.launch.yaml', {'rate_hz': '3.5'})
    names = [s.name for s in specs]
    assert names == ['sim_bridge', 'perception_node', 'ilcrf_node', 'anticipation_node',
                     'placing_node']
    sim = specs[0].command
    assert sim[0].endswith('/lib/sim_bridge/sim_bridge')
    assert sim[1] == '--ros-args' and '__node:=sim_bridge' in sim
    assert 'rate_hz:=3.5' in sim
    params = sim[sim.index('--params-file') + 1]
    assert Path(params).is_file() and params.endswith('share/sim_bridge/config/sim_bridge.yaml')
    perception = specs[1].command
    assert 'camera/depth/points:=/camera/depth/points' in perception


def test_unknown_argument_and_missing_package_are_errors(installed_workspace, tmp_path):
    with pytest.raises(launch_runner.LaunchError, match='unknown launch arguments'):
        launch_runner.parse_launch(LAUNCH / 'scene_graph.launch.yaml', {'nope': '1'})
    bad = tmp_path / 'bad.launch.yaml'
    bad.write_text('launch:\n  - node: {pkg: no_such_package, exec: x}\n')
    with pytest.raises(launch_runner.LaunchError, match='not in the ament index'):
        launch_runner.parse_launch(bad, {})
    bad.write_text('nodes: []\n')
    with pytest.raises(launch_runner.LaunchError, match='top-level'):
        launch_runner.parse_launch(bad, {})
