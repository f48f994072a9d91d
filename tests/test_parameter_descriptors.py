"""Every node's parameter descriptors say what the node enforces (perception_node's
parameter_conversion.py): each range's bounds are accepted and the values just outside
refused, by the node's own check, by ``set_parameters`` and at start-up; read-only
parameters refuse a change with rclpy's reason and still take a start-up override; and the
``describe_parameters`` service shows the declared descriptors.

The nodes run in this process (one rclpy context at a time); the start-up refusals also as
their executables run them (exit code 2, one line).
"""
from __future__ import annotations

import importlib
import math
import os
import subprocess
import sys

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
pytest.importorskip('scene_interfaces', reason='scene_interfaces not importable: source '
                                               'ros2_ws/env.sh')
from perception_node.parameter_conversion import DOUBLE_MAX, INT64_MAX  # noqa: E402
from service_testing import serve  # noqa: E402

#: package -> node class
NODES = {'perception_node': 'PerceptionNode', 'ilcrf_node': 'IlcrfNode',
         'anticipation_node': 'AnticipationNode', 'placing_node': 'PlacingNode',
         'sim_bridge': 'SimBridgeNode'}
#: Start-up parameters that make a node quicker to build, and not under test.
QUICK = {'sim_bridge': {'publish_images': False, 'textures': False}}


def _module(package):
    return importlib.import_module(f'{package}.node')


def _specs(package):
    module = _module(package)
    return module._all_parameters() if package == 'perception_node' else module._PARAMETERS


def _node_check(package):
    """``check(values)``: the node's own check of a full set of values (raises ValueError)."""
    module = _module(package)
    if package == 'ilcrf_node':
        def check(values):
            for name, value in values.items():
                reason = module._check(name, value)
                if reason:
                    raise ValueError(reason)
        return check
    if package == 'sim_bridge':
        def check(values):
            values = dict(values, camera_eye=tuple(values['camera_eye']),
                          camera_target=tuple(values['camera_target']))
            module.SimBridgeConfig(**values)
        return check
    return module._config_from


#: The range of one parameter whose check also names another: the other parameter's value
#: that lets ``value`` through (min_segment_size <= max_segment_size).
PARTNERS = {
    'region_growing.min_segment_size':
        lambda v: {'region_growing.max_segment_size': max(v, 10_000_000)},
    'region_growing.max_segment_size':
        lambda v: {'region_growing.min_segment_size': min(v, 200)},
}
#: Ranges whose top no value of the other parameters reaches: min_history_s < history_s
#: (at most 100 s); its top in use is checked in test_min_history_s_ends_below_history_s.
UNREACHED_TOP = {('anticipation_node', 'min_history_s')}


def _ranged():
    return [(package, name) for package in NODES for name, spec in _specs(package).items()
            if spec.bounds is not None]


def _just_outside(spec):
    """[(value, side)]: the nearest values outside the range (none beyond the type's limit)."""
    low, high = spec.bounds
    if isinstance(spec.default, int):
        out = [(low - 1, 'low')]
        return out + ([(high + 1, 'high')] if high < INT64_MAX else [])
    return [(math.nextafter(low, -math.inf), 'low'),
            (math.inf if high == DOUBLE_MAX else math.nextafter(high, math.inf), 'high')]


def _beyond_tolerance(value, side):
    """A float outside its bound by more than rclpy's PARAM_REL_TOL (1e-6 relative): one the
    range itself refuses, not only the node's check."""
    if not isinstance(value, float) or math.isinf(value):
        return value
    step = max(abs(value) * 1e-5, 1e-9)
    return value - step if side == 'low' else value + step


def _values(package, **changes):
    values = {name: spec.default for name, spec in _specs(package).items()}
    values.update(changes)
    return values


def _yaml(value):
    """A value as ``--ros-args -p name:=<value>`` gives it (YAML)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and math.isinf(value):
        return '.inf' if value > 0 else '-.inf'
    if isinstance(value, str):
        return f"'{value}'"
    return repr(value)


def _start(package, **parameters):
    """rclpy initialised with ``parameters`` as start-up overrides (shut down by the caller)."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    parameters = {**QUICK.get(package, {}), **parameters}
    rclpy.init(args=['--ros-args', *[a for name, value in parameters.items()
                                     for a in ('-p', f'{name}:={_yaml(value)}')]])


def test_every_node_has_ranges_and_the_read_only_ones_described():
    ranged = {package: sorted(n for p, n in _ranged() if p == package) for package in NODES}
    assert all(ranged.values()), ranged
    read_only = {package: sorted(n for n, s in _specs(package).items() if s.read_only)
                 for package in NODES}
    assert read_only['anticipation_node'] == ['data_dir', 'history_s', 'model_path']
    assert sorted(set(_specs('sim_bridge')) - set(read_only['sim_bridge'])) == [
        'camera_eye', 'camera_target']
    assert not any(read_only[p] for p in ('perception_node', 'ilcrf_node', 'placing_node'))


@pytest.mark.parametrize('package, name', _ranged())
def test_the_range_is_what_the_nodes_check_accepts(package, name):
    spec = _specs(package)[name]
    check = _node_check(package)
    low, high = spec.bounds
    for bound in (low, high):
        if bound == high and (package, name) in UNREACHED_TOP:
            continue
        check(_values(package, **{name: bound}, **PARTNERS.get(name, lambda v: {})(bound)))
    for value, side in _just_outside(spec):
        bound = low if side == 'low' else high
        with pytest.raises(ValueError, match=name.removeprefix('region_growing.')):
            check(_values(package, **{name: value}, **PARTNERS.get(name, lambda v: {})(bound)))
    if isinstance(spec.default, float):
        with pytest.raises(ValueError):
            check(_values(package, **{name: math.nan}))


def test_min_history_s_ends_below_history_s():
    check = _node_check('anticipation_node')
    history = _module('anticipation_node').MAX_HISTORY_S
    check(_values('anticipation_node', history_s=history,
                  min_history_s=math.nextafter(history, 0.0)))
    with pytest.raises(ValueError, match='below history_s'):
        check(_values('anticipation_node', history_s=history, min_history_s=history))


@pytest.fixture
def started():
    """``start(package, **parameters)``: the node built with those start-up values."""
    nodes = []

    def start(package, **parameters):
        _start(package, **parameters)
        node = getattr(_module(package), NODES[package])()
        nodes.append(node)
        return node
    yield start
    for node in nodes:
        node.destroy_node()
    rclpy.try_shutdown()


@pytest.mark.parametrize('package', NODES)
def test_set_parameters_takes_each_bound_and_refuses_just_outside(started, package):
    from rclpy.parameter import Parameter
    node = started(package)
    specs = _specs(package)
    changeable = [(n, s) for n, s in specs.items() if s.bounds is not None and not s.read_only]
    for name, spec in changeable:
        for bound in spec.bounds:
            if bound == spec.bounds[1] and (package, name) in UNREACHED_TOP:
                continue
            change = {**PARTNERS.get(name, lambda v: {})(bound), name: bound}
            result = node.set_parameters_atomically(
                [Parameter(n, value=v) for n, v in change.items()])
            assert result.successful, (name, bound, result.reason)
            assert node.get_parameter(name).value == bound
            back = node.set_parameters_atomically(
                [Parameter(n, value=specs[n].default) for n in change])
            assert back.successful, back.reason
        for value, side in _just_outside(spec):
            for outside in (value, _beyond_tolerance(value, side)):
                result = node.set_parameters([Parameter(name, value=outside)])[0]
                assert not result.successful, (name, outside)
                assert name.removeprefix('region_growing.') in result.reason, result.reason
                assert node.get_parameter(name).value == spec.default
    # what the range refuses is refused by rclpy, before the node's own check
    if changeable:
        name, spec = changeable[0]
        low = spec.bounds[0]
        refused = node.set_parameters([Parameter(name, value=_beyond_tolerance(
            _just_outside(spec)[0][0], 'low'))])[0]
        assert refused.reason.startswith(f'Parameter {name} out of range'), refused.reason
        assert f'Min: {low}' in refused.reason


@pytest.mark.parametrize('package', NODES)
def test_read_only_parameters_refuse_a_change_with_the_reason(started, package):
    from rclpy.parameter import Parameter
    node = started(package)
    for name, spec in _specs(package).items():
        if not spec.read_only:
            continue
        before = node.get_parameter(name).value
        other = (not before if isinstance(before, bool) else before + 1
                 if isinstance(before, (int, float)) else before + 'x')
        result = node.set_parameters([Parameter(name, value=other)])[0]
        assert not result.successful
        assert result.reason == f'Trying to set a read-only parameter: {name}.'
        assert node.get_parameter(name).value == before
    if package == 'sim_bridge':   # also when set together with the camera, which then stays
        eye = list(node.get_parameter('camera_eye').value)
        both = node.set_parameters_atomically([
            Parameter('camera_eye', value=[eye[0] + 0.1, eye[1], eye[2]]),
            Parameter('rate_hz', value=1.0)])
        assert not both.successful and 'rate_hz' in both.reason
        assert list(node.get_parameter('camera_eye').value) == eye


def _bounds_at_once(package, side):
    """Every ranged parameter of the node at its low (or high) bound, as far as they go
    together; with ``'low'`` also a start-up value for every read-only parameter."""
    specs = _specs(package)
    values = {}
    for name, spec in specs.items():
        if spec.bounds is None or (side == 'high' and (package, name) in UNREACHED_TOP):
            continue
        values[name] = spec.bounds[0 if side == 'low' else 1]
    if side == 'low':
        overrides = {'rate_hz': 2.0, 'frame_id': 'map', 'noise': False,
                     'publish_ground_truth': False, 'data_dir': '/nonexistent'}
        values.update({n: v for n, v in overrides.items() if n in specs and specs[n].read_only})
    return values


@pytest.mark.parametrize('side', ['low', 'high'])
@pytest.mark.parametrize('package', NODES)
def test_the_bounds_and_read_only_overrides_are_taken_at_start_up(started, package, side):
    values = _bounds_at_once(package, side)
    node = started(package, **values)
    for name, value in values.items():
        assert node.get_parameter(name).value == value, name
    for name, spec in _specs(package).items():
        declared, wanted = node.describe_parameter(name), spec.descriptor()
        assert (declared.read_only, declared.description, declared.additional_constraints,
                list(declared.integer_range), list(declared.floating_point_range)) == (
                wanted.read_only, wanted.description, wanted.additional_constraints,
                list(wanted.integer_range), list(wanted.floating_point_range)), name


def _start_up_refusals():
    cases = []
    for package, name in _ranged():
        spec = _specs(package)[name]
        cases += [(package, name, _beyond_tolerance(v, side)) for v, side in _just_outside(spec)]
    return cases


@pytest.mark.parametrize('package, name, value', _start_up_refusals())
def test_a_start_up_value_just_outside_is_refused_in_the_nodes_words(package, name, value):
    spec = _specs(package)[name]
    _start(package, **{name: value})
    try:
        with pytest.raises(ValueError) as refused:
            getattr(_module(package), NODES[package])()
        assert str(refused.value) == f'{name}: expected {spec.expected()}, got {value}'
    finally:
        rclpy.try_shutdown()


def test_refused_start_up_values_end_each_executable_with_one_line_and_exit_code_2():
    refusals = {'perception_node': ('region_growing.window', 1, 'expected 3, 5, 7, ...'),
                'ilcrf_node': ('gibbs_sweeps', 10_001, 'expected 2 to 10000'),
                'anticipation_node': ('history_s', 0.5, 'expected [1, 100]'),
                'placing_node': ('top_k', 0, 'expected >= 1'),
                'sim_bridge': ('seed', -1, 'expected >= 0')}
    runs = {package: subprocess.Popen(
        [sys.executable, '-c', f'from {package}.node import main; main()', '--ros-args',
         '-p', f'{name}:={_yaml(value)}'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True) for package, (name, value, _) in refusals.items()}
    for package, run in runs.items():
        out, err = run.communicate(timeout=120)
        name, value, words = refusals[package]
        lines = [line for line in (out + err).splitlines()
                 if line.strip() and not line.startswith('pybullet build time')]
        assert run.returncode == 2, (package, out, err)
        assert len(lines) == 1 and lines[0].startswith('[FATAL]'), lines
        assert lines[0].endswith(f'[{package}]: cannot start: {name}: {words}, got {value}'), lines


def test_a_value_off_the_step_is_refused_at_start_up_and_at_run_time(started):
    from rclpy.parameter import Parameter
    _start('perception_node', **{'region_growing.window': 4})
    try:
        with pytest.raises(ValueError, match=r'^region_growing.window: expected 3, 5, 7, '
                                             r'\.\.\., got 4$'):
            _module('perception_node').PerceptionNode()
    finally:
        rclpy.try_shutdown()
    node = started('perception_node')
    refused = node.set_parameters([Parameter('region_growing.window', value=6)])[0]
    assert not refused.successful and 'not a valid step' in refused.reason, refused.reason
    assert node.set_parameters([Parameter('region_growing.window', value=7)])[0].successful


@pytest.mark.parametrize('package', NODES)
def test_the_describe_parameters_service_shows_the_declared_descriptors(package):
    from rcl_interfaces.srv import DescribeParameters
    specs = _specs(package)
    node_class = getattr(_module(package), NODES[package])
    quick = [f'{n}:={_yaml(v)}' for n, v in QUICK.get(package, {}).items()]
    with serve(node_class, *quick) as served:
        answer = served.call(DescribeParameters, f'/{served.node.get_name()}/describe_parameters',
                             DescribeParameters.Request(names=list(specs)))
    assert [d.name for d in answer.descriptors] == list(specs)
    for described, (name, spec) in zip(answer.descriptors, specs.items()):
        wanted = spec.descriptor()
        assert described.read_only == wanted.read_only, name
        assert described.additional_constraints == wanted.additional_constraints, name
        assert list(described.integer_range) == list(wanted.integer_range), name
        assert list(described.floating_point_range) == list(wanted.floating_point_range), name
