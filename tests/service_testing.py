"""Helpers of the packages' service-guard tests (src/*/test/test_service_guard.py).

A node is served in the test's process, as its ``main`` serves it (a MultiThreadedExecutor,
here on a thread), and called by a client node in a context of its own, so that requests
and answers travel over DDS (loopback, the ``ROS_DOMAIN_ID`` of the run).  A package test
imports this module by path: ament_python packages share no Python package.
"""
from __future__ import annotations

import os
import threading
import time
from contextlib import contextmanager


def raise_once(function):
    """``function`` that raises ``RuntimeError('injected bug')`` at its first call only."""
    calls = []

    def patched(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError('injected bug')
        return function(*args, **kwargs)
    return patched


class Served:
    """The served ``node`` and a client node (``caller``) with its executor (``executor``)."""

    def __init__(self, node, caller, executor):
        self.node, self.caller, self.executor = node, caller, executor
        self._clients = {}

    def call(self, srv_type, name, request, timeout_s=30.0, resend_s=10.0):
        """Call service ``name`` over DDS and return its answer (fails after ``timeout_s``).

        A request unanswered after ``resend_s`` is sent again: the first reply can be lost
        to the discovery race (the service sees the client before the client's reader is
        matched).
        """
        if name not in self._clients:
            client = self.caller.create_client(srv_type, name)
            assert client.wait_for_service(timeout_sec=20.0), f'{name} never appeared'
            self._clients[name] = client
        deadline = time.monotonic() + timeout_s
        while True:
            future = self._clients[name].call_async(request)
            self.executor.spin_until_future_complete(
                future, timeout_sec=max(0.0, min(resend_s, deadline - time.monotonic())))
            if future.done() or time.monotonic() >= deadline:
                break
        assert future.done(), f'{name}: no answer within {timeout_s} s'
        return future.result()


@contextmanager
def serve(make_node, *parameters):
    """Serve ``make_node()`` with the node parameters ``parameters`` (``'name:=value'``).

    Yields
    ------
    Served
    """
    import rclpy
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', *[a for p in parameters for a in ('-p', p)]])
    context = executor = spinning = node = caller = None
    try:
        node = make_node()
        executor = MultiThreadedExecutor(num_threads=2)
        executor.add_node(node)
        spinning = threading.Thread(target=executor.spin, daemon=True)
        spinning.start()
        context = rclpy.Context()
        rclpy.init(context=context)
        caller = rclpy.create_node('service_guard_test_client', context=context)
        caller_executor = SingleThreadedExecutor(context=context)
        caller_executor.add_node(caller)
        yield Served(node, caller, caller_executor)
    finally:
        if caller is not None:
            caller.destroy_node()
        if context is not None:
            rclpy.shutdown(context=context)
        if executor is not None:
            executor.shutdown()
        if spinning is not None:
            spinning.join(timeout=5.0)
        if node is not None:
            node.destroy_node()
        rclpy.shutdown()
