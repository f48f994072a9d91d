"""One launch file means the same to ``ros2 launch`` (launch_ros' YAML frontend) and the runner.

``ros2 launch`` is not installable here (launch and launch_ros are not on PyPI), so the
frontend's schema is written down from its Jazzy sources: ``launch_ros/actions/node.py``
``Node.parse`` (pkg, exec, name, namespace, param, remap, args, ros_args, exec_name, node-name),
``launch/actions/execute_process.py`` ``ExecuteProcess.parse`` (cwd, name, on_exit,
launch-prefix, output, respawn*, sig*_timeout, shell, emulate_tty, env), ``Action.parse`` (if,
unless) and ``DeclareLaunchArgument.parse`` (name, default, description, choices). Actions are
parsed strictly there (``expose_action`` asserts every attribute was read: "Unexpected
attribute(s) found"), so the runner refuses what it does not implement instead of ignoring it.
Parameter values follow ``launch_ros/utilities/normalize_parameters.py``: a literal string is
``yaml.dump``-ed (it stays a string), what substitutions make is read as YAML.
"""
from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from graph_testing import LAUNCH, RUNNER

sys.path.insert(0, str(RUNNER.parent))
spec = importlib.util.spec_from_file_location('launch_runner', RUNNER)
launch_runner = importlib.util.module_from_spec(spec)
sys.modules.setdefault('launch_runner', launch_runner)
spec.loader.exec_module(launch_runner)

FRONTEND = {
    'arg': {'name', 'default', 'description', 'choices'},
    'node': {'pkg', 'exec', 'name', 'namespace', 'param', 'remap', 'args', 'ros_args',
             'exec_name', 'node-name', 'cwd', 'on_exit', 'launch-prefix', 'output', 'respawn',
             'respawn_delay', 'respawn_max_retries', 'sigterm_timeout', 'sigkill_timeout',
             'shell', 'emulate_tty', 'env', 'if', 'unless'},
    'remap': {'from', 'to'},
    'env': {'name', 'value'},
}
LAUNCH_FILES = sorted(LAUNCH.glob('*.launch.yaml'))


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_the_launch_files_use_only_what_the_jazzy_frontend_reads(path):
    doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    assert list(doc) == ['launch']
    for entry in doc['launch']:
        (kind, body), = entry.items()
        assert kind in ('arg', 'node'), kind
        assert set(body) <= FRONTEND[kind], (kind, set(body) - FRONTEND[kind])
        assert set(body) <= launch_runner.ATTRIBUTES[kind], 'the runner must implement them'
        for param in body.get('param', []):
            assert set(param) in ({'from'}, {'name', 'value'}), param
            # a literal quoted number is a string to launch_ros; numbers come from $(var ...)
            value = param.get('value')
            if isinstance(value, str) and '$(' not in value:
                with pytest.raises(ValueError):
                    float(value)
        for remap in body.get('remap', []):
            assert set(remap) == FRONTEND['remap'], remap


def test_every_launch_file_parses_in_the_runner(installed_workspace):
    for path in LAUNCH_FILES:
        specs = launch_runner.parse_launch(path, {})
        assert specs, path


def _node(tmp_path, body, args=''):
    path = tmp_path / 'one.launch.yaml'
    path.write_text(f'launch:\n{args}  - node:\n      pkg: perception_node\n'
                    f'      exec: perception_node\n{body}')
    return path


@pytest.mark.parametrize('attribute, message', [
    ('      parms: []\n', r"unknown attributes \['parms'\]"),
    ("      if: 'false'\n", r"\['if'\] not implemented by this runner"),
    ('      respawn: true\n', r"\['respawn'\] not implemented"),
    ('      remap: [{from: a, to: b, too: c}]\n', r"remap: unknown attributes \['too'\]"),
    ('      env: [{name: A, value: b, c: d}]\n', r"env: unknown attributes \['c'\]"),
    ('      param: [{from: x.yaml, name: y}]\n', 'mutually exclusive'),
    ('      param: [{name: a, value: {b: 1}}]\n', 'value must be a string, number'),
    ('      args: "$(eval 1 + 1)"\n', r'unsupported substitution \$\(eval'),
    ('      param: [{name: a, value: "x $( y"}]\n', 'unsupported or malformed substitution'),
])
def test_what_the_runner_would_ignore_is_refused(installed_workspace, tmp_path, attribute,
                                                  message):
    # Ignored, a typo ran the node without its parameters and an `if` node started anyway.
    with pytest.raises(launch_runner.LaunchError, match=message):
        launch_runner.parse_launch(_node(tmp_path, attribute), {})


def test_an_argument_outside_its_choices_is_refused(installed_workspace, tmp_path):
    arg = '  - arg: {name: level, default: info, choices: [info, debug]}\n'
    path = _node(tmp_path, '      ros_args: --log-level $(var level)\n', arg)
    spec_, = launch_runner.parse_launch(path, {'level': 'debug'})
    assert spec_.command[-2:] == ['--log-level', 'debug']
    with pytest.raises(launch_runner.LaunchError, match="'loud' is not one of"):
        launch_runner.parse_launch(path, {'level': 'loud'})


def test_a_node_without_name_keeps_its_own(installed_workspace, tmp_path):
    spec_, = launch_runner.parse_launch(_node(tmp_path, ''), {})
    assert not any(a.startswith('__node:=') for a in spec_.command)
    named, = launch_runner.parse_launch(_node(tmp_path, '      name: seg\n'), {})
    assert named.command[named.command.index('-r') + 1] == '__node:=seg'


@pytest.mark.parametrize('value, text', [
    ('"2.0"', '"2.0"'),             # a literal string stays a string
    ('"$(var rate)"', '2.5'),       # a substitution's text is read as YAML: the double 2.5
    ('2.0', '2.0'),
    ('3', '3'),
    ('true', 'true'),
    ('[1, 2]', '[1, 2]'),
    ('[a, b]', '["a", "b"]'),
    ('["$(var rate)", "$(var rate)"]', '[2.5, 2.5]'),
    ('world', '"world"'),
    ('.inf', '.inf'),               # a YAML float: launch_ros passes it on (the node refuses it)
    ('-.inf', '-.inf'),
    ('.nan', '.nan'),
    ('[.inf, 1.0]', '[.inf, 1.0]'),
])
def test_parameter_values_are_typed_as_launch_ros_types_them(value, text):
    parsed = yaml.safe_load(f'v: {value}')['v']
    assert launch_runner.parameter_value(parsed, {'rate': '2.5'}, 'p') == text


def test_rcl_reads_the_parameter_texts_with_those_types():
    probe = (
        'import rclpy\n'
        'from rclpy.node import Node\n'
        'rclpy.init(args=["--ros-args", "-p", \'a:="2.0"\', "-p", "b:=2.5", "-p", \'c:=["x", "y"]\',\n'
        '                 "-p", "d:=-.inf", "-p", "e:=.nan"])\n'
        'n = Node("probe", automatically_declare_parameters_from_overrides=True)\n'
        'print([type(n.get_parameter(k).value).__name__ for k in "abcde"], n.get_parameter("d").value)\n'
        'n.destroy_node(); rclpy.shutdown()\n')
    result = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout.strip().splitlines()[-1:] == [
        "['str', 'float', 'list', 'float', 'float'] -inf"], result.stderr


@pytest.mark.parametrize('text, words', [
    ('--log-level $(var level)', ['--log-level', 'a b']),   # a value's space does not split it
    ("--name 'x y'", ['--name', "'x", "y'"]),                # no shell quoting, as in launch
    ('  -v   --x=$(var level)/z  ', ['-v', '--x=a b/z']),
    ('', []),
])
def test_args_split_as_launch_splits_them(text, words):
    assert launch_runner.command_line(text, {'level': 'a b'}) == words


def test_the_launch_files_are_run_by_path_as_the_readme_says():
    # ros2 launch takes a file path as well as <package> <file>; no package installs these
    # files, so the README must name them by path.
    readme = (Path(__file__).resolve().parents[1] / 'README.md').read_text(encoding='utf-8')
    assert 'ros2 launch ros2_ws/launch/scene_graph.launch.yaml' in readme
    for path in LAUNCH_FILES:
        assert f'ros2 launch {path.name}' not in readme
