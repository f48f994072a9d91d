"""The launch runner reads the YAML launch format (no processes started here)."""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from graph_testing import LAUNCH, RUNNER

sys.path.insert(0, str(RUNNER.parent))   # its sibling module arguments.py, as when it runs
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


@pytest.mark.parametrize('text, message', [
    ('launch:\n  - arg: rate\n', 'arg: expected a mapping'),
    ('launch:\n  - node: 5\n', 'node: expected a mapping'),
    ('launch:\n  - node: {exec: sim_bridge}\n', 'node: missing pkg'),
    ('launch:\n  - node: {pkg: $(var), exec: x}\n', r'\$\(var\) needs an argument'),
    ('launch:\n  - node: {pkg: sim_bridge, exec: sim_bridge, param: [{rate_hz: 1}]}\n',
     'param: missing name, value'),
    ('launch:\n  - node: {pkg: sim_bridge, exec: sim_bridge, remap: [a]}\n',
     'remap: expected a mapping'),
    ('launch:\n  - node: {pkg: sim_bridge, exec: sim_bridge, env: {A: b}}\n', 'env must be a list'),
])
def test_malformed_entries_are_launch_errors(installed_workspace, tmp_path, text, message):
    # They ended in TypeError / IndexError tracebacks or a bare "launch_runner: 'pkg'".
    bad = tmp_path / 'bad.launch.yaml'
    bad.write_text(text)
    with pytest.raises(launch_runner.LaunchError, match=message):
        launch_runner.parse_launch(bad, {})


def test_namespaces_are_absolute_and_node_names_unique(installed_workspace, tmp_path):
    node = '  - node: {pkg: perception_node, exec: perception_node%s}\n'
    path = tmp_path / 'two.launch.yaml'
    path.write_text('launch:\n' + node % ', namespace: a' + node % ', namespace: /b/c/')
    a, bc = launch_runner.parse_launch(path, {})
    # rcl refused '__ns:=a' (not fully qualified) and the node died at start-up.
    assert '__ns:=/a' in a.command and '__ns:=/b/c' in bc.command
    assert (a.name, bc.name) == ('/a/perception_node', '/b/c/perception_node')
    # Two nodes of one name shared one entry of the runner: the first was never stopped.
    path.write_text('launch:\n' + node % '' + node % '')
    with pytest.raises(launch_runner.LaunchError, match='more than one node named'):
        launch_runner.parse_launch(path, {})


def test_a_non_utf8_launch_file_is_answered(tmp_path, capsys):
    bad = tmp_path / 'binary.launch.yaml'
    bad.write_bytes(b'\xa2\x00\xff')
    assert launch_runner.main([str(bad)]) == 2
    assert "can't decode" in capsys.readouterr().err


@pytest.mark.parametrize('tool, argv', [('launch_runner.py', []), ('bag.py', ['info'])])
def test_tools_keep_discovery_on_loopback_whatever_the_shell_says(tmp_path, tool, argv):
    # Both only set it when unset: SUBNET from the shell reached every node.
    argv = [tool, *argv, str(tmp_path / 'none')]
    probe = ('import os, runpy, sys\n'
             f'sys.argv = {argv!r}\n'
             f'sys.path.insert(0, {str(RUNNER.parent)!r})\n'   # as running the script does
             'try:\n'
             f'    runpy.run_path({str(RUNNER.parent / tool)!r}, run_name="__main__")\n'
             'except SystemExit:\n'
             '    pass\n'
             'print(os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"])\n')
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
    result = subprocess.run([sys.executable, '-c', probe], env=env, capture_output=True,
                            text=True, timeout=60)
    assert result.stdout.split()[-1:] == ['LOCALHOST'], result.stdout + result.stderr


@pytest.mark.parametrize('value', ['nan', '-1', '0'])
def test_a_duration_of_no_time_is_refused(value, capsys):
    # nan ran the graph for ever, -1 started every node and stopped it at once.
    with pytest.raises(SystemExit) as stop:
        launch_runner.main([str(LAUNCH / 'perception.launch.yaml'), '--duration', value])
    assert stop.value.code == 2 and '--duration: expected seconds > 0' in capsys.readouterr().err


def test_only_the_launch_file_is_required(capsys):
    # 'the following arguments are required: launch_file, arguments': the optional
    # name:=value list was named as required
    with pytest.raises(SystemExit) as stop:
        launch_runner.main([])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and 'arguments are required: FILE\n' in err
    assert ' [-h] [--duration SECONDS] FILE [name:=value ...]\n' in err


def test_a_node_env_entry_reaches_the_child_and_may_override_the_runner_s(
        installed_workspace, tmp_path, capsys):
    path = tmp_path / 'env.launch.yaml'
    path.write_text('launch:\n  - arg: {name: colour, default: "1"}\n'
                    '  - node:\n      pkg: perception_node\n      exec: perception_node\n'
                    '      env:\n        - {name: HH_RUNNER_TEST, value: a$(var colour)}\n'
                    '        - {name: RCUTILS_COLORIZED_OUTPUT, value: $(var colour)}\n')
    spec, = launch_runner.parse_launch(path, {})
    assert spec.env == {'HH_RUNNER_TEST': 'a1', 'RCUTILS_COLORIZED_OUTPUT': '1'}
    # RCUTILS_COLORIZED_OUTPUT, also set by the runner, was a TypeError ('multiple values')
    probe = ('import os; print(os.environ["HH_RUNNER_TEST"], '
             'os.environ["RCUTILS_COLORIZED_OUTPUT"], os.environ["PYTHONUNBUFFERED"])')
    runner = launch_runner.Runner([launch_runner.NodeSpec('probe', [sys.executable, '-c', probe],
                                                          spec.env)])
    runner.start()
    runner.wait(duration=30)
    assert runner.shutdown() == 0
    assert '[probe] a1 1 1\n' in capsys.readouterr().out
