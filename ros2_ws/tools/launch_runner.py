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

Each node runs in its own process group; each line it prints is prefixed
with ``[name]``. Ctrl-C or SIGTERM (or ``--duration``) sends SIGINT to
every node, then SIGTERM, then SIGKILL after grace periods, and waits for
all of them: no orphans are left behind.

Usage::

    launch_runner.py FILE [name:=value ...] [--duration SECONDS]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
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
    nodes = []
    for entry in doc['launch']:
        if not isinstance(entry, dict) or len(entry) != 1:
            raise LaunchError(f'{path}: each launch entry must be a one-key mapping, got {entry!r}')
        (kind, body), = entry.items()
        if kind in ('arg', 'node'):
            _fields(body, f'{path}: {kind}', ('name',) if kind == 'arg' else ('pkg', 'exec'))
            _only(body, ATTRIBUTES[kind], f'{path}: {kind} {body.get("name", body.get("exec"))}')
        if kind == 'arg':
            name = body['name']
            if name in overrides:
                args[name] = overrides[name]
            elif 'default' in body:
                args[name] = substitute(body['default'], args)
            else:
                raise LaunchError(f'launch argument {name!r} has no default; pass {name}:=VALUE')
            choices = body.get('choices')
            if choices is not None and args[name] not in [str(c) for c in choices]:
                raise LaunchError(f'launch argument {name!r}: {args[name]!r} is not one of '
                                  f'{choices}')
        elif kind == 'node':
            nodes.append(_node_spec(body, args))
        else:
            raise LaunchError(f'{path}: unsupported launch entry {kind!r}')
    names = [spec.name for spec in nodes]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise LaunchError(f'{path}: more than one node named {twice}; give each a name or namespace')
    unknown = set(overrides) - set(args)
    if unknown:
        raise LaunchError(f'unknown launch arguments {sorted(unknown)}; declared: {sorted(args)}')
    return nodes


def _fields(body, where: str, required=()):
    """Refuse a launch entry that is no mapping or lacks a required key."""
    if not isinstance(body, dict):
        raise LaunchError(f'{where}: expected a mapping, got {body!r}')
    missing = [key for key in required if key not in body]
    if missing:
        raise LaunchError(f'{where}: missing {", ".join(missing)} in {body!r}')


def _node_spec(body: dict, args: dict) -> NodeSpec:
    pkg, exe = substitute(body['pkg'], args), substitute(body['exec'], args)
    executable = package_prefix(pkg) / 'lib' / pkg / exe
    if not os.access(executable, os.X_OK):
        raise LaunchError(f'executable {exe!r} of package {pkg!r} not found at {executable}')
    # without a name the node keeps the one its code gives it, as under ros2 launch
    name = substitute(body['name'], args) if 'name' in body else exe
    command = [str(executable)] + command_line(body.get('args', ''), args)
    ros = ['-r', f'__node:={name}'] if 'name' in body else []
    label = name
    if 'namespace' in body:
        # ros2 launch takes a relative namespace from the root; rcl wants it absolute
        namespace = '/' + substitute(body['namespace'], args).strip('/')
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


class Runner:
    """Run NodeSpecs as child processes and stop them together."""

    def __init__(self, specs, sigint_grace_s=5.0, sigterm_grace_s=3.0):
        self.specs = specs
        self.sigint_grace_s = sigint_grace_s
        self.sigterm_grace_s = sigterm_grace_s
        self.processes = {}
        self._threads = []
        self._print_lock = threading.Lock()
        self._stop = threading.Event()

    def start(self):
        """Start every node in its own process group."""
        for spec in self.specs:
            # a launch file's own PYTHONUNBUFFERED or RCUTILS_COLORIZED_OUTPUT wins (as
            # keyword arguments of dict() they were a TypeError: 'multiple values')
            env = {**os.environ, 'PYTHONUNBUFFERED': '1', 'RCUTILS_COLORIZED_OUTPUT': '0',
                   **spec.env}
            proc = subprocess.Popen(spec.command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, start_new_session=True)
            self.processes[spec.name] = proc
            self._emit('launch', f'started {spec.name} (pid {proc.pid}): {shlex.join(spec.command)}')
            thread = threading.Thread(target=self._pump, args=(spec.name, proc), daemon=True)
            thread.start()
            self._threads.append(thread)

    def _emit(self, name, line):
        with self._print_lock:
            sys.stdout.write(f'[{name}] {line}\n')
            sys.stdout.flush()

    def _pump(self, name, proc):
        for raw in iter(proc.stdout.readline, b''):
            self._emit(name, raw.decode(errors='replace').rstrip('\n'))
        proc.stdout.close()

    def wait(self, duration=None):
        """Block until every node has exited, a stop is requested, or duration passes."""
        deadline = None if duration is None else time.monotonic() + duration
        while not self._stop.is_set():
            if all(p.poll() is not None for p in self.processes.values()):
                return
            if deadline is not None and time.monotonic() >= deadline:
                self._emit('launch', f'duration of {duration:g} s reached')
                return
            self._stop.wait(0.2)

    def request_stop(self, *_):
        """Signal handler: ask wait() to return."""
        self._stop.set()

    def shutdown(self) -> int:
        """Stop every node: SIGINT, then SIGTERM, then SIGKILL; return the runner's exit code.

        A node that exits after the stop was requested exited cleanly
        whatever its code (the Jazzy node pattern exits 1 on an external
        shutdown, Python exits non-zero when interrupted while importing).
        The run failed (exit 1) if a node died by itself before the stop,
        or had to be killed with SIGKILL.
        """
        died_early = {n: p.returncode for n, p in self.processes.items()
                      if p.poll() is not None and p.returncode != 0}
        killed = set()
        for sig, grace in ((signal.SIGINT, self.sigint_grace_s),
                           (signal.SIGTERM, self.sigterm_grace_s), (signal.SIGKILL, 5.0)):
            alive = {n: p for n, p in self.processes.items() if p.poll() is None}
            if not alive:
                break
            if sig == signal.SIGKILL:
                killed |= set(alive)
            for proc in alive.values():
                try:
                    os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + grace
            for proc in alive.values():
                try:
                    proc.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for thread in self._threads:
            thread.join(timeout=2.0)
        for name, proc in self.processes.items():
            code = proc.wait()
            how = ('died before the stop' if name in died_early else
                   'killed with SIGKILL' if name in killed else 'stopped')
            self._emit('launch', f'{name} exited with code {code} ({how})')
        return 1 if died_early or killed else 0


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
    overrides = {}
    for item in opts.arguments:
        if ':=' not in item:
            parser.error(f'launch arguments are name:=value, got {item!r}')
        key, value = item.split(':=', 1)
        overrides[key] = value
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # whatever the shell had
    try:
        specs = parse_launch(opts.launch_file, overrides)
    except (LaunchError, OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        print(f'launch_runner: {exc}', file=sys.stderr)
        return 2
    runner = Runner(specs)
    signal.signal(signal.SIGINT, runner.request_stop)
    signal.signal(signal.SIGTERM, runner.request_stop)
    runner.start()
    runner.wait(opts.duration)
    return runner.shutdown()


if __name__ == '__main__':
    sys.exit(main())
