"""A node's parameter table, declared with descriptors that say what the node enforces.

Every node of the graph lists its parameters in one table, ``{name: ParameterSpec}``, and
declares them with :func:`declare_parameters`, so that ``ros2 param describe``,
rqt_reconfigure and the ``describe_parameters`` service show the range and the read-only flag
the node holds to, besides the description:

* ``integer_range`` / ``floating_point_range`` where the node's check is a closed interval.
  A side the check leaves unbounded ("an int >= 1", "finite metres >= 0.01") ends at the
  largest value of the type (``INT64_MAX``, ``DOUBLE_MAX``): a range that refuses exactly
  what the check refuses, ``inf`` and NaN included.  Where the check is open (``> 0``,
  ``(0, 90)``) there is no range and the description says it; the part of a check that names
  another parameter (``min_history_s < history_s``) is in ``additional_constraints``.
* ``read_only`` for the parameters a node reads at start-up only.
* ``additional_constraints`` for what a range cannot say (the allowed strings of a choice).

The nodes' own checks stay: they are what builds the node's configuration, and they refuse
the values no range can express.  The range comes first, though: rclpy 7.1 applies a
descriptor before any ``add_on_set_parameters_callback`` (``Node._apply_descriptor``), so a
value outside it is refused with rclpy's reason (``Parameter top_k out of range. Min: 1,
Max: 9223372036854775807, value: 0``), a read-only one with ``Trying to set a read-only
parameter: history_s.``.  rclpy's range semantics, read in its ``node.py``
(``_apply_integer_range``, ``_apply_floating_point_range``): both bounds are inclusive;
a float within a relative ``Node.PARAM_REL_TOL`` (1e-6) of a bound passes as that bound
(the node's own check then refuses one just outside); NaN is outside every range; step 0
allows every value, an integer step ``s`` the values ``from_value + k s`` and ``to_value``.
A read-only parameter still takes its start-up value (``--ros-args -p``, ``--params-file``):
``declare_parameter`` applies the descriptor without the read-only test.

At start-up rclpy refuses a value outside the range itself, raising
``InvalidParameterValueException`` from ``declare_parameter``; :func:`declare_parameters`
answers it with a ``ValueError`` in the words of the nodes' checks (``top_k: expected >= 1,
got 0``), which ``run_node`` reports in one line with exit code 2.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Optional, Union

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException

#: Largest value of an integer parameter (int64) and of a double parameter.
INT64_MAX = 2 ** 63 - 1
DOUBLE_MAX = sys.float_info.max

Number = Union[int, float]


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a node: its default, its description and what the node enforces.

    Parameters
    ----------
    default : bool, int, float, str or list
        The default value; its type is the parameter's type.
    description : str
        What the parameter does, with its unit and its allowed values in words.
    low, high : int or float, optional
        Inclusive bounds of the range (ints for an int parameter).  Give ``low`` alone for
        "``>= low``": ``high`` is then the type's largest value (``INT64_MAX``; for a float,
        ``DOUBLE_MAX``, so that ``inf`` is refused as a finite check refuses it).  Neither:
        no range.
    step : int, optional
        For an int range, the spacing of the allowed values from ``low`` (``window``: 3, 5,
        7, ... is ``low=3, step=2``); 1 (every integer) by default.  Float ranges take none:
        their descriptor's step is 0 (any value).
    read_only : bool
        Read at start-up only: a change at run time is refused.
    constraints : str
        ``additional_constraints`` of the descriptor (the choices of a string, a bound that
        names another parameter).
    """

    default: object
    description: str
    low: Optional[Number] = None
    high: Optional[Number] = None
    step: Optional[int] = None
    read_only: bool = False
    constraints: str = ''

    def __post_init__(self):
        if self.low is None and self.high is None:
            if self.step is not None:
                raise ValueError(f'{self.description!r}: a step needs a range, got {self.step}')
            return
        kind = type(self.default)
        if kind not in (int, float):
            raise TypeError(f'{self.description!r}: a range needs an int or float default, '
                            f'got {self.default!r}')
        if self.low is None:
            raise ValueError(f'{self.description!r}: a range needs low (high alone: {self.high})')
        ints = (self.low, self.int_step) + (() if self.high is None else (self.high,))
        if kind is int and not (all(isinstance(v, int) for v in ints) and self.int_step >= 1):
            raise TypeError(f'{self.description!r}: an int range needs int bounds and a step '
                            f'>= 1, got {self.low}, {self.high}, {self.step}')
        if kind is float and self.step is not None:
            raise ValueError(f'{self.description!r}: float ranges take no step, got {self.step}')
        low, high = self.bounds
        off_step = kind is int and (self.default - low) % self.int_step and self.default != high
        if not low <= self.default <= high or off_step:
            raise ValueError(f'{self.description!r}: the default {self.default} is outside '
                             f'its range ({self.expected()})')

    @property
    def bounds(self):
        """``(low, high)``, inclusive, or None without a range."""
        if self.low is None:
            return None
        top = INT64_MAX if isinstance(self.default, int) else DOUBLE_MAX
        return self.low, top if self.high is None else self.high

    @property
    def int_step(self) -> int:
        """The spacing of an int range's values (1: every integer)."""
        return 1 if self.step is None else self.step

    def expected(self) -> str:
        """The range in words, as the nodes' checks say it: ``>= 1``, ``2 to 10000``,
        ``3, 5, 7, ...``, ``finite >= 0.01``, ``[1, 100]``."""
        low, high = self.bounds
        if isinstance(self.default, int):
            if self.int_step > 1:
                first = ', '.join(str(low + k * self.int_step) for k in range(3))
                return f'{first}, ...' if high == INT64_MAX else f'{first}, ... to {high}'
            return f'>= {low}' if high == INT64_MAX else f'{low} to {high}'
        return f'finite >= {low:g}' if high == DOUBLE_MAX else f'[{low:g}, {high:g}]'

    def descriptor(self) -> ParameterDescriptor:
        """The ``rcl_interfaces/ParameterDescriptor`` of this parameter (name and type are
        set by ``declare_parameter``)."""
        out = ParameterDescriptor(description=self.description, read_only=self.read_only,
                                  additional_constraints=self.constraints)
        if self.bounds is not None:
            low, high = self.bounds
            if isinstance(self.default, int):
                out.integer_range = [IntegerRange(from_value=low, to_value=high,
                                               step=self.int_step)]
            else:
                out.floating_point_range = [FloatingPointRange(
                    from_value=float(low), to_value=float(high), step=0.0)]
        return out


def declare_parameters(node, specs: dict) -> dict:
    """Declare every parameter of ``specs`` on ``node`` with its descriptor.

    Parameters
    ----------
    node : rclpy.node.Node
        Before it registers its ``add_on_set_parameters_callback`` (the start-up values are
        checked by the ranges here, then by the node's own check).
    specs : dict of str to ParameterSpec
        The node's parameter table.

    Returns
    -------
    values : dict of str to object
        Each parameter's start-up value (its override, else its default).

    Raises
    ------
    ValueError
        A start-up value outside its range: ``'<name>: expected <range>, got <value>'``.
    rclpy.exceptions.InvalidParameterTypeException
        A start-up value of another type than the default's.
    """
    for name, spec in specs.items():
        try:
            node.declare_parameter(name, spec.default, spec.descriptor())
        except InvalidParameterValueException:
            # rclpy's message ('Invalid parameter value (0) for parameter. Reason: Parameter
            # top_k out of range. Min: 1, Max: 9223372036854775807, value: 0: top_k') in the
            # nodes' words: the refused declaration stored nothing, so declare it without the
            # range to read the value given
            plain = ParameterDescriptor(description=spec.description)
            value = node.declare_parameter(name, spec.default, plain).value
            raise ValueError(f'{name}: expected {spec.expected()}, got {value}') from None
    return {name: node.get_parameter(name).value for name in specs}
