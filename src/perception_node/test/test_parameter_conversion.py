"""ParameterSpec -> ParameterDescriptor, and declare_parameters on a bare rclpy node (the
rclpy 7.1 range and read-only semantics the module's docstring relies on included)."""
import math
import os

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')

from perception_node.parameter_conversion import (DOUBLE_MAX, INT64_MAX,  # noqa: E402
                                                  ParameterSpec, declare_parameters)


@pytest.mark.parametrize('spec, words', [
    (ParameterSpec(5, 'd', low=1), '>= 1'),
    (ParameterSpec(40, 'd', low=2, high=10_000), '2 to 10000'),
    (ParameterSpec(5, 'd', low=3, step=2), '3, 5, 7, ...'),
    (ParameterSpec(5, 'd', low=3, high=9, step=2), '3, 5, 7, ... to 9'),
    (ParameterSpec(0.1, 'd', low=0.01), 'finite >= 0.01'),
    (ParameterSpec(3.0, 'd', low=1.0, high=100.0), '[1, 100]'),
])
def test_the_range_in_words(spec, words):
    assert spec.expected() == words


def test_the_descriptor_carries_range_read_only_and_constraints():
    ints = ParameterSpec(5, 'Some count (>= 1).', low=1, read_only=True, constraints='odd')
    d = ints.descriptor()
    assert (d.description, d.read_only, d.additional_constraints) == ('Some count (>= 1).', True,
                                                                      'odd')
    assert [(r.from_value, r.to_value, r.step) for r in d.integer_range] == [(1, INT64_MAX, 1)]
    assert not d.floating_point_range
    floats = ParameterSpec(0.1, 'A fraction [0, 1/3].', low=0.0, high=1 / 3).descriptor()
    assert [(r.from_value, r.to_value, r.step) for r in floats.floating_point_range] == [
        (0.0, 1 / 3, 0.0)]
    assert ParameterSpec(0.1, 'd', low=0.01).descriptor().floating_point_range[0].to_value \
        == DOUBLE_MAX
    plain = ParameterSpec('hull', 'A choice.', constraints="one of ('hull', 'parts')").descriptor()
    assert not plain.integer_range and not plain.floating_point_range and not plain.read_only


@pytest.mark.parametrize('kwargs, error, words', [
    (dict(default='x', low=0), TypeError, 'int or float default'),
    (dict(default=True, low=0), TypeError, 'int or float default'),
    (dict(default=3, high=5), ValueError, 'needs low'),
    (dict(default=3, low=0.5), TypeError, 'int bounds'),
    (dict(default=3, low=1, step=0), TypeError, 'step >= 1'),
    (dict(default=0.5, low=0.0, step=2), ValueError, 'no step'),
    (dict(default=3, step=2), ValueError, 'a step needs a range'),
    (dict(default=0, low=1), ValueError, 'default 0 is outside'),
    (dict(default=4, low=3, step=2), ValueError, 'default 4 is outside'),
    (dict(default=11.0, low=1.0, high=10.0), ValueError, 'default 11.0 is outside'),
])
def test_a_spec_that_contradicts_itself_is_refused(kwargs, error, words):
    with pytest.raises(error, match=words):
        ParameterSpec(description='d', **kwargs)


@pytest.fixture
def bare_node():
    """``make(**overrides)``: an rclpy node with those start-up parameter overrides."""
    from rclpy.parameter import Parameter
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init()
    nodes = []

    def make(**overrides):
        node = rclpy.create_node(f'bare_{len(nodes)}', parameter_overrides=[
            Parameter(n, value=v) for n, v in overrides.items()])
        nodes.append(node)
        return node
    yield make
    for node in nodes:
        node.destroy_node()
    rclpy.shutdown()


SPECS = {'count': ParameterSpec(5, 'A count (>= 1).', low=1),
         'size': ParameterSpec(0.1, 'A size, metres (finite, >= 0.01).', low=0.01),
         'fixed': ParameterSpec(3.0, 'Read at start-up [1, 100].', low=1.0, high=100.0,
                                read_only=True),
         'name': ParameterSpec('a', 'A name.')}


def test_declare_returns_the_start_up_values_and_stores_the_descriptors(bare_node):
    node = bare_node(count=INT64_MAX, fixed=100.0)
    assert declare_parameters(node, SPECS) == {'count': INT64_MAX, 'size': 0.1, 'fixed': 100.0,
                                               'name': 'a'}
    for name, spec in SPECS.items():
        described = node.describe_parameter(name)
        assert described.read_only == spec.read_only
        assert list(described.integer_range) == list(spec.descriptor().integer_range)
        assert list(described.floating_point_range) == list(
            spec.descriptor().floating_point_range)


@pytest.mark.parametrize('name, value, message', [
    ('count', 0, 'count: expected >= 1, got 0'),
    ('size', 0.0099, 'size: expected finite >= 0.01, got 0.0099'),
    ('size', math.inf, 'size: expected finite >= 0.01, got inf'),
    ('size', math.nan, 'size: expected finite >= 0.01, got nan'),
    ('fixed', 100.01, 'fixed: expected [1, 100], got 100.01'),   # read-only: range still applies
])
def test_a_start_up_value_outside_its_range_is_refused_in_the_nodes_words(bare_node, name,
                                                                          value, message):
    with pytest.raises(ValueError) as refused:
        declare_parameters(bare_node(**{name: value}), SPECS)
    assert str(refused.value) == message


def test_a_start_up_value_of_another_type_is_left_to_rclpy(bare_node):
    from rclpy.exceptions import InvalidParameterTypeException
    with pytest.raises(InvalidParameterTypeException):
        declare_parameters(bare_node(count='five'), SPECS)


def test_a_refusal_of_a_callback_is_not_taken_for_the_range(bare_node):
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.exceptions import InvalidParameterValueException
    node = bare_node()
    node.add_on_set_parameters_callback(
        lambda params: SetParametersResult(successful=False, reason='no, thanks'))
    with pytest.raises(InvalidParameterValueException, match='no, thanks'):
        declare_parameters(node, SPECS)


def test_rclpy_range_and_read_only_semantics(bare_node):
    """What the module's docstring says of rclpy 7.1, checked: inclusive bounds, a float
    tolerance of 1e-6 relative at a bound (the node's own check is needed there), NaN and inf
    refused, read-only refused with rclpy's reason after a start-up override was taken."""
    from rclpy.parameter import Parameter
    node = bare_node(fixed=5.0)
    declare_parameters(node, SPECS)
    assert node.get_parameter('fixed').value == 5.0

    def set_(name, value):
        return node.set_parameters([Parameter(name, value=value)])[0]
    assert set_('count', 1).successful and set_('count', INT64_MAX).successful
    assert set_('size', 0.01).successful and set_('size', DOUBLE_MAX).successful
    assert set_('size', 0.01 * (1 - 5e-7)).successful           # within the tolerance
    refused = set_('size', 0.01 * (1 - 5e-6))
    assert not refused.successful and refused.reason.startswith('Parameter size out of range')
    assert not set_('size', math.nan).successful and not set_('size', math.inf).successful
    refused = set_('count', 0)
    assert refused.reason == ('Parameter count out of range. Min: 1, Max: 9223372036854775807, '
                              'value: 0')
    refused = set_('fixed', 6.0)
    assert not refused.successful
    assert refused.reason == 'Trying to set a read-only parameter: fixed.'
    assert node.get_parameter('fixed').value == 5.0
