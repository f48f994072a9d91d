"""A client node of anticipation_node's ``anticipate`` service, for tests and benchmarks.

The node gets its own ``SingleThreadedExecutor``, which the caller spins (``spin_until``) while
it waits for the service or an answer, so no thread is needed.
"""
from __future__ import annotations

import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from scene_interfaces.srv import Anticipate

__all__ = ["anticipate_client", "spin_until"]


def anticipate_client(name, service="anticipate"):
    """Create a node named ``name`` with an ``Anticipate`` client (rclpy must be initialised).

    Returns
    -------
    node : rclpy.node.Node
    executor : SingleThreadedExecutor
        Spins only ``node``.
    client : rclpy.client.Client
        Of ``service``.
    """
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    return node, executor, node.create_client(Anticipate, service)


def spin_until(predicate, executor, timeout_s, step_s=0.1) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout_s`` seconds have passed.

    Returns the last value of ``predicate()``.
    """
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=step_s)
    return predicate()
