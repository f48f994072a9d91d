"""The launch runner reads the YAML launch format, and its nodes do not outlive it."""
from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import threading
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
    # ros2 launch takes an undeclared argument without a word; the runner refuses it on purpose
    # and says what ros2 launch would do, what the file declares and the closest name.
    with pytest.raises(launch_runner.LaunchError) as error:
        launch_runner.parse_launch(LAUNCH / 'scene_graph.launch.yaml', {'rate': '1', 'nope': '1'})
    message = str(error.value)
    assert message.startswith("unknown launch arguments: 'nope', 'rate' (did you mean 'rate_hz'?)")
    assert "declares: rate_hz (default '2.0'), log_level (default 'info')" in message
    assert 'ros2 launch would accept them without a word' in message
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
    # rcl refused '__ns:=a' (not fully qualified) and the node died at start-up. A trailing
    # '/' is stripped, as launch_ros' prefix_namespace strips it (Jazzy accepts '/b/c/').
    assert '__ns:=/a' in a.command and '__ns:=/b/c' in bc.command
    assert (a.name, bc.name) == ('/a/perception_node', '/b/c/perception_node')
    # Two nodes of one name shared one entry of the runner: the first was never stopped.
    path.write_text('launch:\n' + node % '' + node % '')
    with pytest.raises(launch_runner.LaunchError, match='more than one node named'):
        launch_runner.parse_launch(path, {})


@pytest.mark.parametrize('text, expected', [
    ('a/', '/a'), ('/b/c/', '/b/c'), ('', '/'), ('/', '/'), ('//', '/'), ('//a', '//a')])
def test_a_namespace_is_made_what_launch_ros_makes_it(text, expected):
    assert launch_runner.node_namespace(text) == expected


@pytest.mark.parametrize('attribute, message', [
    ('namespace: //a', r"namespace '//a' \(as '//a'\) is refused, as ros2 launch refuses it: "
                       r"Invalid namespace: namespace must not contain repeated '/'"),
    ('namespace: /a//b/', "namespace must not contain repeated '/'"),
    ('namespace: 1a', 'must not have a token that starts with a number'),
    ('name: a/b', r"name 'a/b' is refused.*Invalid node name: node name must not contain"),
])
def test_names_launch_ros_refuses_are_refused_before_any_node_starts(
        installed_workspace, tmp_path, attribute, message):
    # '//a' became '/a' here, and '/a//b' reached rcl: the node died after the others started.
    path = tmp_path / 'bad.launch.yaml'
    path.write_text(f'launch:\n  - node: {{pkg: perception_node, exec: perception_node, '
                    f'{attribute}}}\n')
    with pytest.raises(launch_runner.LaunchError, match=message):
        launch_runner.parse_launch(path, {})


def test_arguments_are_parsed_and_required_ones_asked_for_as_ros2_launch_does(tmp_path, capsys):
    assert launch_runner.parse_launch_arguments(['a:=1', 'b:=x:=', 'a:=2']) == {'a': '2',
                                                                               'b': 'x:='}
    for word in ('a', ':=1', 'a:='):   # ros2launch's parse_launch_arguments refuses these
        with pytest.raises(SystemExit) as stop:
            launch_runner.main([str(LAUNCH / 'perception.launch.yaml'), word])
        assert stop.value.code == 2
        assert f"malformed launch argument '{word}', expected format '<name>:=<value>'" in \
            capsys.readouterr().err
    path = tmp_path / 'required.launch.yaml'
    path.write_text('launch:\n  - arg: {name: robot, description: which robot}\n')
    with pytest.raises(launch_runner.LaunchError, match=(
            r"^Included launch description missing required argument 'robot' \(description: "
            r"'which robot'\), given: \[other\]; pass robot:=VALUE$")):
        launch_runner.parse_launch(path, {'other': '1'})


def test_a_non_utf8_launch_file_is_answered(tmp_path, capsys):
    bad = tmp_path / 'binary.launch.yaml'
    bad.write_bytes(b'\xa2\x00\xff')
    assert launch_runner.main([str(bad)]) == 2
    assert "can't decode" in capsys.readouterr().err


def _tool_discovery_range(tmp_path, tool, argv, peers=False, **environ):
    """ROS_AUTOMATIC_DISCOVERY_RANGE as ``tool`` leaves it, run with ``environ`` added
    (``peers``: ROS_STATIC_PEERS, or '-' if unset, before it)."""
    argv = [tool, *argv, str(tmp_path / 'none')]
    probe = ('import os, runpy, sys\n'
             f'sys.argv = {argv!r}\n'
             f'sys.path.insert(0, {str(RUNNER.parent)!r})\n'   # as running the script does
             'try:\n'
             f'    runpy.run_path({str(RUNNER.parent / tool)!r}, run_name="__main__")\n'
             'except SystemExit:\n'
             '    pass\n'
             'print(os.environ.get("ROS_STATIC_PEERS", "-"))\n'
             'print(os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"])\n')
    result = subprocess.run([sys.executable, '-c', probe], env=dict(os.environ, **environ),
                            capture_output=True, text=True, timeout=60)
    return result.stdout.split()[-2 if peers else -1:], result.stdout + result.stderr


TOOLS = [('launch_runner.py', []), ('bag.py', ['info'])]
NETWORK_PROFILE = str(RUNNER.parents[1] / 'config' / 'fastdds_network.xml')
LOOPBACK_PROFILE = str(RUNNER.parents[1] / 'config' / 'fastdds_loopback.xml')


@pytest.mark.parametrize('tool, argv', TOOLS)
@pytest.mark.parametrize('profile', ['', LOOPBACK_PROFILE])
def test_tools_keep_discovery_on_loopback_whatever_the_shell_says(tmp_path, tool, argv, profile):
    # Both only set it when unset: SUBNET from the shell reached every node.
    seen, output = _tool_discovery_range(tmp_path, tool, argv,
                                         ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
                                         FASTRTPS_DEFAULT_PROFILES_FILE=profile)
    assert seen == ['LOCALHOST'], output


@pytest.mark.parametrize('tool, argv', TOOLS)
def test_tools_follow_the_network_opt_in_of_env_sh(tmp_path, tool, argv):
    # after HH_NETWORK=subnet source ros2_ws/env.sh both forced LOCALHOST: a graph started
    # with the runner was unreachable from the second machine (measured between two network
    # namespaces: nothing seen in 20 s)
    seen, output = _tool_discovery_range(tmp_path, tool, argv,
                                         ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
                                         FASTRTPS_DEFAULT_PROFILES_FILE=NETWORK_PROFILE)
    assert seen == ['SUBNET'], output
    # the network profile alone, with another range, is no opt-in
    seen, output = _tool_discovery_range(tmp_path, tool, argv,
                                         ROS_AUTOMATIC_DISCOVERY_RANGE='SYSTEM_DEFAULT',
                                         FASTRTPS_DEFAULT_PROFILES_FILE=NETWORK_PROFILE)
    assert seen == ['LOCALHOST'], output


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



# Starts a runner (argv[3:]), waits for argv[1] of its lines holding argv[2], SIGKILLs the
# runner and reaps the nodes it orphaned (PR_SET_CHILD_SUBREAPER makes them this process's):
# prints the runner's thread count and, for each node, its exit code (negative: killed by that
# signal) or None when still running after 10 s.
ORPHAN_REAPER = """
import ctypes, json, os, signal, subprocess, sys, time
libc = ctypes.CDLL(None, use_errno=True)
assert libc.prctl(36, 1, 0, 0, 0) == 0                     # PR_SET_CHILD_SUBREAPER
signal.alarm(90)  # if this hangs it dies, and the runner gets SIGTERM: its normal stop
runner = subprocess.Popen(sys.argv[3:], stdout=subprocess.PIPE, text=True,
                          preexec_fn=lambda: libc.prctl(1, signal.SIGTERM, 0, 0, 0))
pids, ready = [], 0
for line in runner.stdout:
    if line.startswith('[launch] started '):
        pids.append(int(line.split('(pid ')[1].split(')')[0]))
    ready += sys.argv[2] in line
    if ready >= int(sys.argv[1]):
        break
threads = len(os.listdir(f'/proc/{runner.pid}/task'))
runner.kill()
runner.wait()
codes, deadline = {}, time.monotonic() + 10
while len(codes) < len(pids) and time.monotonic() < deadline:
    for pid in set(pids) - set(codes):
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            codes[pid] = os.waitstatus_to_exitcode(status)
    time.sleep(0.05)
for pid in set(pids) - set(codes):
    os.killpg(pid, signal.SIGKILL)
print(json.dumps([threads, [codes.get(pid) for pid in pids]]))
"""


def _kill_runner(count, marker, *runner):
    """SIGKILL a runner once ``count`` lines hold ``marker``; its threads, its nodes' codes."""
    result = subprocess.run([sys.executable, '-c', ORPHAN_REAPER, str(count), marker, *runner],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.splitlines()[-1])


def test_a_killed_runner_s_node_gets_sigterm_from_linux(tmp_path):
    # SIGKILLed (a CI job's timeout), the runner left every node running, for ever.
    probe = ('import signal, sys, time\n'
             'signal.signal(signal.SIGTERM, lambda *_: sys.exit(43))\n'
             'print("ready", flush=True)\n'
             'time.sleep(60)\n'
             'sys.exit(44)\n')
    runner = ('import sys\n'
              f'sys.path.insert(0, {str(RUNNER.parent)!r})\n'
              'import launch_runner as lr\n'
              f'r = lr.Runner([lr.NodeSpec("probe", [sys.executable, "-c", {probe!r}])])\n'
              'r.start()\n'
              'r.wait()\n')
    assert _kill_runner(1, '[probe] ready', sys.executable, '-c', runner) == [1, [43]]


@pytest.mark.integration
def test_a_killed_runner_s_nodes_stop_cleanly(installed_workspace, tmp_path):
    path = tmp_path / 'two.launch.yaml'
    path.write_text('launch:\n' + ''.join(
        f'  - node: {{pkg: perception_node, exec: perception_node, name: seg_{n}}}\n'
        for n in 'ab'))
    # each is up once it has logged from inside rclpy; then SIGKILL the runner
    threads, codes = _kill_runner(2, '] [INFO] [', sys.executable, str(RUNNER), str(path))
    # Each thread of the runner alive at its death sent every node one more SIGTERM, and
    # run_node takes a second one as "die now" (exit by the signal): importing rclpy for the
    # name checks had started two.
    assert threads == 1
    # exited by itself, cleanly (run_node stops on SIGTERM as on SIGINT), not killed
    assert codes == [0, 0], codes


def test_nodes_are_started_from_the_main_thread_only():
    # PR_SET_PDEATHSIG fires when the forking thread ends: nodes started from a worker
    # thread would be stopped when it returns, with the runner still running.
    errors = []
    runner = launch_runner.Runner([launch_runner.NodeSpec('x', [sys.executable, '-c', ''])])
    thread = threading.Thread(target=lambda: errors.append(pytest.raises(RuntimeError,
                                                                        runner.start)))
    thread.start()
    thread.join()
    assert 'main thread' in str(errors[0].value) and not runner.processes


BUSY_NODE = """
import time

from rclpy.node import Node
from perception_node.run_node import run_node


class Busy(Node):
    def __init__(self):
        super().__init__('busy_node')
        self._timer = self.create_timer(0.01, self.work)

    def work(self):
        self._timer.cancel()
        print('busy', flush=True)
        time.sleep(30)


run_node(Busy, 'busy_node')
"""


@pytest.mark.integration
def test_a_node_still_busy_after_the_sigint_grace_is_reported_killed(installed_workspace,
                                                                      capsys):
    # run_node waits for a running callback, and takes the runner's SIGTERM after the grace
    # period as its second signal (die now): the node died of it, with its answer lost,
    # and the runner called that 'stopped' and exited with 0
    quick = ('import signal, sys, time\n'
             'signal.signal(signal.SIGINT, lambda *_: sys.exit(0))\n'
             'print("ready", flush=True)\n'
             'time.sleep(60)\n')
    runner = launch_runner.Runner([
        launch_runner.NodeSpec('busy', [sys.executable, '-c', BUSY_NODE]),
        launch_runner.NodeSpec('quick', [sys.executable, '-c', quick])],
        sigint_grace_s=1.0, sigterm_grace_s=1.0)
    runner.start()
    out = ''
    try:
        for _ in range(300):   # 60 s at most
            runner.wait(duration=0.2)
            out += capsys.readouterr().out
            if '[busy] busy\n' in out and '[quick] ready\n' in out:
                break
    finally:
        code = runner.shutdown()
    out += capsys.readouterr().out
    assert '[busy] busy\n' in out, out
    assert code == 1, out
    assert (f'[launch] busy exited with code {-signal.SIGTERM} (killed with SIGTERM: still '
            'running 1 s after the SIGINT; work in progress was lost)') in out, out
    assert '[launch] quick exited with code 0 (stopped)' in out, out


@pytest.mark.parametrize('tool, argv', TOOLS)
def test_tools_drop_static_peers_without_the_opt_in(tmp_path, tool, argv):
    # the rmw sends unicast discovery to ROS_STATIC_PEERS whatever the range: a peer left in
    # the shell sent RTPS packets out of the interface under LOCALHOST (measured between
    # network namespaces); under the opt-in they are the user's, and kept
    peers = {'ROS_STATIC_PEERS': '10.0.0.9;10.0.0.8'}
    seen, output = _tool_discovery_range(
        tmp_path, tool, argv, peers=True, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
        FASTRTPS_DEFAULT_PROFILES_FILE=LOOPBACK_PROFILE, **peers)
    assert seen == ['-', 'LOCALHOST'], output
    seen, output = _tool_discovery_range(
        tmp_path, tool, argv, peers=True, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
        FASTRTPS_DEFAULT_PROFILES_FILE=NETWORK_PROFILE, **peers)
    assert seen == ['10.0.0.9;10.0.0.8', 'SUBNET'], output
