#!/usr/bin/env python3
"""Start the nodes of a ROS 2 YAML launch file, where ``ros2 launch`` is absent.

Supports the subset of the YAML launch format this project uses:
``arg`` (name, default, description, choices), ``node`` (pkg, exec, name,
namespace, param with ``from`` files and ``name``/``value`` pairs, remap,
args, ros_args, env, output) and the substitutions ``$(var NAME)``,
``$(env NAME)``, ``$(env NAME DEFAULT)``, ``$(find-pkg-share PKG)`` and
``$(find-pkg-prefix PKG)``, read as launch_ros reads them, so that one file
means the same to both: a quoted literal parameter value stays a string
(``value: "2.0"``), a value made by a substitution is read as YAML
(``value: $(var rate)`` gives 2.0), ``args`` and ``ros_args`` split at
whitespace (no shell quoting), a node without ``name`` keeps its own name.
Anything else is refused by name, never ignored: an attribute ``ros2 launch``
refuses too ("Unexpected attribute(s)"), and one it accepts that this runner
does not implement (``if``, ``unless``, ``respawn``, ``launch-prefix``, ...;
entries other than ``arg`` and ``node``). Executables are looked up where
``ros2 run`` looks: ``<prefix>/lib/<pkg>/<exec>`` of the package's prefix in
the ament index (``AMENT_PREFIX_PATH``).

Names and arguments are checked as ``ros2 launch`` (Jazzy) checks them, before any node
starts. A ``namespace`` is made absolute and loses its trailing ``/`` (``a/`` and ``/a/`` give
``/a``), then it and a ``name`` are validated with rclpy's ``validate_namespace`` and
``validate_node_name``, as launch_ros' ``Node`` does: ``//a``, ``/a//b`` or a name ``a/b`` are
refused with rclpy's message. A ``name:=value`` argument is malformed where ros2launch's
``parse_launch_arguments`` says so (no ``:=``, an empty name, ``name:=`` with nothing after it);
the last of two wins. A declared argument without a default that is not given is refused in
launch's words ("Included launch description missing required argument ...").

One difference is kept on purpose: an argument the file does not declare is refused here.
``ros2 launch`` accepts it without a word (``IncludeLaunchDescription`` just sets it as a launch
configuration), so a misspelt ``rate:=1.0`` runs the graph at the default ``rate_hz``. The
runner says so, names the declared arguments with their defaults and the closest one.

Each node runs in its own process group; each line it prints is prefixed
with ``[name]``. Ctrl-C or SIGTERM (or ``--duration``) sends SIGINT to
every node, then SIGTERM, then SIGKILL after grace periods, and waits for
all of them: no orphans are left behind. If the runner itself dies without
that stop (SIGKILL, a CI job's timeout, a crash), Linux sends each node SIGTERM
(``prctl(PR_SET_PDEATHSIG)``, set in the child before it executes the node), which
rclpy's handler, and the project's ``run_node``, take as a clean stop, so the nodes do not
outlive it. Only the node's own process gets that signal, not processes it starts itself.

Usage::

    launch_runner.py FILE [name:=value ...] [--duration SECONDS]
"""
from __future__ import annotations

import argparse
import ctypes
import difflib
import json
import math
import os
import re
import selectors
import shlex
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from arguments import seconds
from discovery import keep_discovery_local


class LaunchError(RuntimeError):
    """The launch file cannot be run."""


#: Attributes of each entry the runner implements (launch_ros' Node.parse and ExecuteProcess.parse,
#: launch's DeclareLaunchArgument.parse name them so in the YAML frontend).
ATTRIBUTES = {
    'arg': {'name', 'default', 'description', 'choices'},
    'node': {'pkg', 'exec', 'name', 'namespace', 'param', 'remap', 'args', 'ros_args', 'env',
             'output'},
    'remap': {'from', 'to'},
    'env': {'name', 'value'},
}
#: Attributes ros2 launch accepts on a node that this runner does not implement: refused, since
#: ignoring them changes what runs (an ``if: false`` node would start here).
NOT_IMPLEMENTED = {'if', 'unless', 'cwd', 'launch-prefix', 'on_exit', 'respawn', 'respawn_delay',
                   'respawn_max_retries', 'sigterm_timeout', 'sigkill_timeout', 'shell',
                   'emulate_tty', 'exec_name', 'node-name'}


def _only(body: dict, allowed: set, where: str):
    """Refuse attributes the runner would otherwise ignore."""
    extra = set(body) - allowed
    unimplemented = sorted(extra & NOT_IMPLEMENTED)
    if unimplemented:
        raise LaunchError(f'{where}: {unimplemented} not implemented by this runner '
                          '(ros2 launch accepts them; this runner would ignore them)')
    if extra:
        raise LaunchError(f'{where}: unknown attributes {sorted(extra)} (ros2 launch refuses them '
                          f'too: "Unexpected attribute(s)"); known: {sorted(allowed)}')


def package_prefix(pkg: str) -> Path:
    """Install prefix of a package, from the ament index on AMENT_PREFIX_PATH."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix and (Path(prefix) / 'share/ament_index/resource_index/packages' / pkg).is_file():
            return Path(prefix)
    raise LaunchError(f'package {pkg!r} is not in the ament index (AMENT_PREFIX_PATH); '
                      'did you source ros2_ws/env.sh?')


_SUBSTITUTION = re.compile(r'\$\(([a-z-]+)((?:\s+[^)\s]+)*)\)')


def substitute(text, args: dict) -> str:
    """Resolve the launch substitutions in a string."""
    if '$(' in _SUBSTITUTION.sub('', str(text)):
        raise LaunchError(f'unsupported or malformed substitution in {text!r} (supported: '
                          '$(var N), $(env N [DEFAULT]), $(find-pkg-share P), $(find-pkg-prefix P))')

    def one(match):
        kind, rest = match.group(1), match.group(2).split()
        if not rest:
            raise LaunchError(f'$({kind}) needs an argument')
        if kind == 'var':
            if rest[0] not in args:
                raise LaunchError(f'undefined launch argument {rest[0]!r}')
            return args[rest[0]]
        if kind == 'env':
            if rest[0] in os.environ:
                return os.environ[rest[0]]
            if len(rest) > 1:
                return rest[1]
            raise LaunchError(f'environment variable {rest[0]!r} is not set')
        if kind == 'find-pkg-share':
            return str(package_prefix(rest[0]) / 'share' / rest[0])
        if kind == 'find-pkg-prefix':
            return str(package_prefix(rest[0]))
        raise LaunchError(f'unsupported substitution $({kind} ...)')
    return _SUBSTITUTION.sub(one, str(text))


def command_line(text, args: dict) -> list:
    """Split ``args``/``ros_args`` as launch does: at whitespace of the text, not of the values.

    launch's ``_parse_cmdline`` splits its text parts at whitespace, without shell quoting,
    and keeps what a substitution gives in one argument (with the text that touches it).
    """
    words, word, end = [], '', 0
    text = str(text)
    substitute(text, args)  # refuse what is unsupported before splitting
    for match in list(_SUBSTITUTION.finditer(text)) + [None]:
        literal = text[end:match.start() if match else len(text)]
        for i, piece in enumerate(re.split(r'(\s+)', literal)):
            if i % 2 == 0:
                word += piece
            elif word:  # whitespace ends the word
                words.append(word)
                word = ''
        if match:
            word += substitute(match.group(0), args)
            end = match.end()
    if word:
        words.append(word)
    return words


def parameter_value(value, args: dict, where: str) -> str:
    """The ``-p name:=TEXT`` text that gives a node what launch_ros gives it for ``value``.

    launch_ros keeps a literal string a string (``"2.0"`` is the string 2.0) and reads what
    substitutions make as YAML (``$(var rate)`` with rate 2.0 is the double 2.0); a YAML
    number or boolean stays one (``.inf`` and ``.nan`` too). rcl reads the ``-p`` text as YAML.
    """
    if isinstance(value, list):
        return '[' + ', '.join(parameter_value(v, args, where) for v in value) + ']'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isfinite(value):
            return repr(value)
        # YAML's .inf/.nan, as launch_ros writes them (yaml.dump): the node's own check then
        # answers, naming the parameter, instead of the runner refusing a number
        return '.nan' if math.isnan(value) else ('.inf' if value > 0 else '-.inf')
    if isinstance(value, str):
        if _SUBSTITUTION.search(value):
            return substitute(value, args)
        substitute(value, args)  # a malformed '$(' is refused, not passed on as text
        return json.dumps(value)  # a double-quoted YAML string: rcl keeps it a string
    raise LaunchError(f'{where}: value must be a string, number, boolean or list of them, '
                      f'got {value!r}')


@dataclass
class NodeSpec:
    """One node of the launch file, resolved to a command line."""

    name: str
    command: list
    env: dict = field(default_factory=dict)


def parse_launch(path: Path, overrides: dict) -> list:
    """Read a YAML launch file into NodeSpecs.

    Parameters
    ----------
    path : Path
        The ``*.launch.yaml`` file.
    overrides : dict of str to str
        Launch argument values given as ``name:=value``.
    """
    doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    if not isinstance(doc, dict) or not isinstance(doc.get('launch'), list):
        raise LaunchError(f'{path}: expected a top-level "launch:" list')
    args = {}
    declared = {}  # name -> default text (None: required), for the messages
    nodes = []
    checks = []  # node names and namespaces for rclpy to check
    for entry in doc['launch']:
        if not isinstance(entry, dict) or len(entry) != 1:
            raise LaunchError(f'{path}: each launch entry must be a one-key mapping, got {entry!r}')
        (kind, body), = entry.items()
        if kind in ('arg', 'node'):
            _fields(body, f'{path}: {kind}', ('name',) if kind == 'arg' else ('pkg', 'exec'))
            _only(body, ATTRIBUTES[kind], f'{path}: {kind} {body.get("name", body.get("exec"))}')
        if kind == 'arg':
            name = body['name']
            declared[name] = str(body['default']) if 'default' in body else None
            if name in overrides:
                args[name] = overrides[name]
            elif 'default' in body:
                args[name] = substitute(body['default'], args)
            else:
                # launch's IncludeLaunchDescription words, then how to give it
                raise LaunchError(
                    f"Included launch description missing required argument '{name}' "
                    f"(description: '{body.get('description', 'no description given')}'), "
                    f"given: [{', '.join(overrides)}]; pass {name}:=VALUE")
            choices = body.get('choices')
            if choices is not None and args[name] not in [str(c) for c in choices]:
                raise LaunchError(f'launch argument {name!r}: {args[name]!r} is not one of '
                                  f'{choices}')
        elif kind == 'node':
            nodes.append(_node_spec(body, args, checks))
        else:
            raise LaunchError(f'{path}: unsupported launch entry {kind!r}')
    check_names(checks)
    names = [spec.name for spec in nodes]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise LaunchError(f'{path}: more than one node named {twice}; give each a name or namespace')
    unknown = sorted(set(overrides) - set(args))
    if unknown:
        raise LaunchError(_undeclared_message(unknown, declared))
    return nodes


def _undeclared_message(unknown: list, declared: dict) -> str:
    """Why the runner refuses arguments the file does not declare, and which ones it does."""
    close = {name: difflib.get_close_matches(name, declared, n=1) for name in unknown}
    hints = [f'{name!r} (did you mean {close[name][0]!r}?)' if close[name] else repr(name)
             for name in unknown]
    listed = ', '.join(name if default is None else f'{name} (default {default!r})'
                       for name, default in declared.items()) or 'none'
    return (f'unknown launch arguments: {", ".join(hints)}; the file declares: {listed}. '
            'ros2 launch would accept them without a word and run with the defaults; '
            'this runner refuses them so that a misspelt name is not silently ignored')


def node_namespace(text: str) -> str:
    """The namespace launch_ros gives a node for its ``namespace`` attribute.

    launch_ros' ``Node._perform_substitutions`` (Jazzy) passes it through
    ``make_namespace_absolute(prefix_namespace(None, text))`` (``utilities/namespace_utils.py``,
    launch_ros PR #162): trailing ``/`` are stripped unless it is the root, and a relative one
    is put under the root. ``'a/'`` and ``'/a/'`` give ``'/a'``, ``''`` and ``'/'`` give ``'/'``;
    ``'//a'`` stays so, and validation refuses it.

    Parameters
    ----------
    text : str
        The attribute after substitution.

    Returns
    -------
    str
        The absolute namespace passed as ``__ns``, not yet validated (``check_names``).
    """
    if text != '/':
        text = text.rstrip('/')
    return text if text.startswith('/') else '/' + text


#: Run by a child Python: importing rclpy starts two threads, and each thread of the runner
#: alive when it is killed sends every node one more parent-death SIGTERM (run_node takes a
#: second one as "die now"), so the runner itself never imports rclpy.
_CHECK_NAMES = """
import json, sys
from rclpy.validate_namespace import validate_namespace
from rclpy.validate_node_name import validate_node_name
check = {'namespace': validate_namespace, 'node_name': validate_node_name}
errors = []
for kind, value in json.load(sys.stdin):
    try:
        check[kind](value)
        errors.append(None)
    except Exception as exc:  # InvalidNamespaceException, InvalidNodeNameException
        errors.append(str(exc))
print(json.dumps(errors))
"""


def check_names(checks):
    """Refuse node names and namespaces rcl would refuse, with rclpy's message, as launch_ros does.

    launch_ros' ``Node`` validates both (``validate_node_name``, ``validate_namespace``) before
    it starts anything; without this a bad one reached rcl and its node died at start-up,
    after the others had started.

    Parameters
    ----------
    checks : list of (str, str, str)
        ``(kind, value, where)``: kind ``'namespace'`` or ``'node_name'``, the value, and the
        node and attribute to name in the message.

    Raises
    ------
    LaunchError
        For the first refused value, or when rclpy cannot be run.
    """
    if not checks:
        return
    try:
        result = subprocess.run([sys.executable, '-c', _CHECK_NAMES], capture_output=True,
                                text=True, timeout=60,
                                input=json.dumps([[kind, value] for kind, value, _ in checks]))
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise LaunchError(f'cannot check node names and namespaces with rclpy: {exc}') from None
    if result.returncode != 0:
        raise LaunchError('cannot check node names and namespaces with rclpy '
                          f'({result.stderr.strip().splitlines()[-1:]}); '
                          'did you source ros2_ws/env.sh?')
    for (_, _, where), error in zip(checks, json.loads(result.stdout)):
        if error is not None:
            raise LaunchError(f'{where} is refused, as ros2 launch refuses it: {error}')


def parse_launch_arguments(items) -> dict:
    """``name:=value`` words into a dict, refused where ros2launch's ``parse_launch_arguments`` is.

    Malformed there: no ``:=``, a leading ``:=`` (no name) and ``name:=`` with one ``:=`` and
    nothing after it. The last of two values of one name wins, as there.

    Parameters
    ----------
    items : list of str
        The command line's ``name:=value`` words.

    Returns
    -------
    dict of str to str
        Argument name to value.

    Raises
    ------
    ValueError
        With ros2launch's message for the first malformed word.
    """
    parsed = {}
    for item in items:
        count = item.count(':=')
        if count == 0 or item.startswith(':=') or (count == 1 and item.endswith(':=')):
            raise ValueError(f"malformed launch argument '{item}', expected format "
                             "'<name>:=<value>'")
        name, value = item.split(':=', 1)
        parsed[name] = value
    return parsed


def _fields(body, where: str, required=()):
    """Refuse a launch entry that is no mapping or lacks a required key."""
    if not isinstance(body, dict):
        raise LaunchError(f'{where}: expected a mapping, got {body!r}')
    missing = [key for key in required if key not in body]
    if missing:
        raise LaunchError(f'{where}: missing {", ".join(missing)} in {body!r}')


def _node_spec(body: dict, args: dict, checks: list) -> NodeSpec:
    pkg, exe = substitute(body['pkg'], args), substitute(body['exec'], args)
    executable = package_prefix(pkg) / 'lib' / pkg / exe
    if not os.access(executable, os.X_OK):
        raise LaunchError(f'executable {exe!r} of package {pkg!r} not found at {executable}')
    # without a name the node keeps the one its code gives it, as under ros2 launch
    name = substitute(body['name'], args) if 'name' in body else exe
    if 'name' in body:
        checks.append(('node_name', name, f'node {exe}: name {name!r}'))
    command = [str(executable)] + command_line(body.get('args', ''), args)
    ros = ['-r', f'__node:={name}'] if 'name' in body else []
    label = name
    if 'namespace' in body:
        text = substitute(body['namespace'], args)
        namespace = node_namespace(text)
        checks.append(('namespace', namespace,
                       f'node {name}: namespace {text!r} (as {namespace!r})'))
        ros += ['-r', f'__ns:={namespace}']
        label = f"{namespace.rstrip('/')}/{name}"
    for key in ('param', 'remap', 'env'):
        if not isinstance(body.get(key, []), list):
            raise LaunchError(f'node {label}: {key} must be a list, got {body[key]!r}')
    for param in body.get('param', []):
        where = f'node {label}: param'
        _fields(param, where, () if 'from' in param else ('name', 'value'))
        _only(param, {'from'} if 'from' in param else {'name', 'value'},
              where + (' (from and name are mutually exclusive)' if 'from' in param else ''))
        if 'from' in param:
            params_file = substitute(param['from'], args)
            if not Path(params_file).is_file():
                raise LaunchError(f'node {name}: parameter file {params_file} does not exist')
            ros += ['--params-file', params_file]
        else:
            value = parameter_value(param['value'], args, f"{where} {param['name']}")
            ros += ['-p', f"{substitute(param['name'], args)}:={value}"]
    for remap in body.get('remap', []):
        _fields(remap, f'node {label}: remap', ('from', 'to'))
        _only(remap, ATTRIBUTES['remap'], f'node {label}: remap')
        ros += ['-r', f"{substitute(remap['from'], args)}:={substitute(remap['to'], args)}"]
    ros += command_line(body.get('ros_args', ''), args)
    env = {}
    for e in body.get('env', []):
        _fields(e, f'node {label}: env', ('name', 'value'))
        _only(e, ATTRIBUTES['env'], f'node {label}: env')
        env[substitute(e['name'], args)] = substitute(e['value'], args)
    return NodeSpec(label, command + ['--ros-args'] + ros, env)


#: prctl option of <linux/prctl.h>: the signal the kernel sends a process when its parent dies
PR_SET_PDEATHSIG = 1
#: What a node gets when the runner dies without stopping it. SIGTERM, not SIGINT: both are a
#: clean stop for rclpy (SIGINT raises KeyboardInterrupt, SIGTERM shuts the context down and
#: spin raises ExternalShutdownException) and for run_node, but only SIGTERM also ends a process
#: that ignores SIGINT (one started in the background of a non-interactive shell inherits
#: SIG_IGN for it) or handles no signal at all; there is no second signal after this one.
PARENT_DEATH_SIGNAL = signal.SIGTERM


def _parent_death_signal():
    """A ``preexec_fn`` that asks Linux to send ``PARENT_DEATH_SIGNAL`` when the runner dies.

    The signal is kept across ``execve`` (the node's own re-exec by the venv's bootstrapper
    too). It fires when the *thread* that forked the child ends, and again each time the child
    is handed on to another live thread of the same process that then ends; so the nodes are
    started from the main thread, which lives as long as the process (``Runner.start`` checks
    it), and the runner has no other thread. A child whose parent died between fork and
    ``prctl`` would miss the signal: it exits instead. Returns None off Linux (no such signal
    there; the stop on SIGINT/SIGTERM is unchanged).
    """
    if not sys.platform.startswith('linux'):
        return None
    prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up here, not in the forked child
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                      ctypes.c_ulong]
    prctl.restype = ctypes.c_int
    runner = os.getpid()

    def preexec():
        if prctl(PR_SET_PDEATHSIG, int(PARENT_DEATH_SIGNAL), 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), 'prctl(PR_SET_PDEATHSIG) failed')
        if os.getppid() != runner:  # the runner died before prctl: nobody will stop this one
            os._exit(1)
    return preexec


class Runner:
    """Run NodeSpecs as child processes and stop them together.

    The runner has one thread: it forks the nodes and prints their output from the main
    thread. Linux sends the parent-death signal each time a node is handed from a dying
    thread of its parent to another one, so with output threads a killed runner sent each
    node one SIGTERM per thread, and run_node takes a second one as "die now".
    """

    def __init__(self, specs, sigint_grace_s=5.0, sigterm_grace_s=3.0):
        self.specs = specs
        self.sigint_grace_s = sigint_grace_s
        self.sigterm_grace_s = sigterm_grace_s
        self.processes = {}
        self._output = selectors.DefaultSelector()  # each node's stdout -> (name, partial line)
        self._stop = False

    def start(self):
        """Start every node in its own process group, each stopped by Linux if the runner dies.

        Raises
        ------
        RuntimeError
            When called from another thread than the main one: the nodes' parent-death
            signal would fire when that thread ends, stopping them while the runner runs.
        """
        if threading.current_thread() is not threading.main_thread():
            raise RuntimeError('Runner.start must run in the main thread (PR_SET_PDEATHSIG '
                               'fires when the thread that started the nodes ends)')
        preexec = _parent_death_signal()
        for spec in self.specs:
            # a launch file's own PYTHONUNBUFFERED or RCUTILS_COLORIZED_OUTPUT wins (as
            # keyword arguments of dict() they were a TypeError: 'multiple values')
            env = {**os.environ, 'PYTHONUNBUFFERED': '1', 'RCUTILS_COLORIZED_OUTPUT': '0',
                   **spec.env}
            proc = subprocess.Popen(spec.command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, start_new_session=True,
                                    preexec_fn=preexec)
            self.processes[spec.name] = proc
            os.set_blocking(proc.stdout.fileno(), False)
            self._output.register(proc.stdout, selectors.EVENT_READ, (spec.name, bytearray()))
            self._emit('launch', f'started {spec.name} (pid {proc.pid}): {shlex.join(spec.command)}')

    def _emit(self, name, line):
        sys.stdout.write(f'[{name}] {line}\n')
        sys.stdout.flush()

    def _pump(self, timeout):
        """Print the lines the nodes wrote, waiting at most ``timeout`` seconds for some."""
        if not self._output.get_map():
            time.sleep(timeout)
            return
        for key, _ in self._output.select(timeout):
            name, partial = key.data
            try:
                chunk = os.read(key.fd, 65536)
            except BlockingIOError:
                continue
            if not chunk:  # the node closed its output (it exited)
                self._close_output(key)
                continue
            partial += chunk
            *lines, rest = partial.split(b'\n')
            for line in lines:
                self._emit(name, line.decode(errors='replace'))
            partial[:] = rest

    def _close_output(self, key):
        """Print a node's unfinished last line and stop reading its output."""
        name, partial = key.data
        if partial:
            self._emit(name, partial.decode(errors='replace'))
        self._output.unregister(key.fileobj)
        key.fileobj.close()

    def _pump_until(self, done, seconds):
        """Print output until ``done()`` is true or ``seconds`` pass."""
        deadline = time.monotonic() + seconds
        while not done() and time.monotonic() < deadline:
            self._pump(min(0.05, max(0.0, deadline - time.monotonic())))

    def wait(self, duration=None):
        """Print output until every node has exited, a stop is requested, or duration passes."""
        deadline = None if duration is None else time.monotonic() + duration
        while not self._stop:
            if all(p.poll() is not None for p in self.processes.values()):
                return
            if deadline is not None and time.monotonic() >= deadline:
                self._emit('launch', f'duration of {duration:g} s reached')
                return
            self._pump(0.2)

    def request_stop(self, *_):
        """Signal handler: ask wait() to return."""
        self._stop = True

    def shutdown(self) -> int:
        """Stop every node: SIGINT, then SIGTERM, then SIGKILL; return the runner's exit code.

        A node that exits after the stop was requested exited cleanly
        whatever its code (the Jazzy node pattern exits 1 on an external
        shutdown, Python exits non-zero when interrupted while importing),
        unless the SIGTERM or SIGKILL sent after a grace period ended it (it
        died of that signal). The run failed (exit 1) if a node died by itself
        before the stop, or had to be killed so. run_node takes the SIGTERM that
        follows a SIGINT as a second signal, "die now": a node still busy
        ``sigint_grace_s`` after the SIGINT (a long request) is killed by it.
        """
        died_early = {n: p.returncode for n, p in self.processes.items()
                      if p.poll() is not None and p.returncode != 0}
        killed = {}  # name -> the signal of the grace period's end that it died of
        for sig, grace in ((signal.SIGINT, self.sigint_grace_s),
                           (signal.SIGTERM, self.sigterm_grace_s), (signal.SIGKILL, 5.0)):
            alive = {n: p for n, p in self.processes.items() if p.poll() is None}
            if not alive:
                break
            if sig != signal.SIGINT:
                killed.update((name, sig) for name in alive)
            for proc in alive.values():
                try:
                    os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    pass
            self._pump_until(lambda: all(p.poll() is not None for p in alive.values()), grace)
        # what they wrote last; a process a node started may hold its output open
        self._pump_until(lambda: not self._output.get_map(), 2.0)
        for key in list(self._output.get_map().values()):
            self._close_output(key)
        failed = False
        for name, proc in self.processes.items():
            code = proc.wait()
            if name in died_early:
                how = 'died before the stop'
            elif name in killed and code == -killed[name]:
                grace = (self.sigint_grace_s if killed[name] == signal.SIGTERM else
                         self.sigint_grace_s + self.sigterm_grace_s)
                how = (f'killed with {killed[name].name}: still running {grace:g} s after the '
                       'SIGINT; work in progress was lost')
            else:
                how = 'stopped'
            failed = failed or how != 'stopped'
            self._emit('launch', f'{name} exited with code {code} ({how})')
        return 1 if failed else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('launch_file', type=Path, metavar='FILE', help='a YAML launch file')
    # default=[]: a '*' positional without a default is required to argparse ('the following
    # arguments are required: launch_file, arguments' when the file was missing)
    parser.add_argument('arguments', nargs='*', default=[], metavar='name:=value',
                        help='launch arguments (optional; the file declares them)')
    parser.add_argument('--duration', type=seconds, default=None, metavar='SECONDS',
                        help='stop every node after this many seconds (default: run until Ctrl-C)')
    opts = parser.parse_args(argv)
    try:
        overrides = parse_launch_arguments(opts.arguments)
    except ValueError as exc:
        parser.error(str(exc))
    keep_discovery_local()  # LOCALHOST whatever the shell had, unless env.sh's HH_NETWORK opt-in
    try:
        specs = parse_launch(opts.launch_file, overrides)
    except (LaunchError, OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        print(f'launch_runner: {exc}', file=sys.stderr)
        return 2
    runner = Runner(specs)
    signal.signal(signal.SIGINT, runner.request_stop)
    signal.signal(signal.SIGTERM, runner.request_stop)
    try:
        runner.start()
    except (OSError, subprocess.SubprocessError) as exc:
        # the nodes already started are stopped as on Ctrl-C, not left to the parent-death signal
        print(f'launch_runner: cannot start a node: {exc}', file=sys.stderr)
        runner.shutdown()
        return 2
    runner.wait(opts.duration)
    return runner.shutdown()


if __name__ == '__main__':
    sys.exit(main())
