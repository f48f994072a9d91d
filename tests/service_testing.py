"""Helpers of the packages' callback-guard tests (src/*/test/test_callback_guard.py).

A node is served in the test's process, as its ``main`` serves it (a MultiThreadedExecutor,
here on a thread), and called by a client node in a context of its own, so that requests,
answers and messages travel over DDS (loopback, the ``ROS_DOMAIN_ID`` of the run).  A package test
imports this module by path: ament_python packages share no Python package.
"""
from __future__ import annotations

import os
import threading
import time
from contextlib import contextmanager


#: How a parameter change is refused when its check raises ``injected_bug``'s error.
INJECTED_PARAMETER_BUG = ('internal error in set_parameters: RuntimeError: injected bug; no '
                          'parameter was changed')


def injected_bug(*_args, **_kwargs):
    """Stand-in for a function with a bug: raises ``RuntimeError('injected bug')``."""
    raise RuntimeError('injected bug')


class ErrorLog:
    """A logger that keeps what is logged at error level (``errors``, a list of str)."""

    def __init__(self):
        self.errors = []

    def error(self, text):
        self.errors.append(text)


def raise_once(function):
    """``function`` that raises ``RuntimeError('injected bug')`` at its first call only.

    The returned function's ``calls`` attribute counts its calls (the first one raised).
    """
    calls = []

    def patched(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            injected_bug()
        return function(*args, **kwargs)
    patched.calls = calls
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

    def set_parameter(self, name, value):
        """Set the served node's parameter ``name`` over DDS; the SetParametersResult."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        request = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
        return self.call(SetParameters, f'/{self.node.get_name()}/set_parameters',
                         request).results[0]

    def wait_for_message(self, msg_type, topic, publish=None, every_s=0.2, timeout_s=60.0):
        """The first message on ``topic`` after this call, over DDS (reliable, depth 10).

        ``publish()``, if given, is called every ``every_s`` seconds until one arrives: a
        message sent before the topic's endpoints matched is lost.
        """
        received = []
        subscription = self.caller.create_subscription(msg_type, topic, received.append, 10)
        try:
            deadline = time.monotonic() + timeout_s
            while not received and time.monotonic() < deadline:
                if publish is not None:
                    publish()
                until = min(deadline, time.monotonic() + every_s)
                while not received and time.monotonic() < until:
                    self.executor.spin_once(timeout_sec=max(0.0, until - time.monotonic()))
        finally:
            self.caller.destroy_subscription(subscription)
        assert received, f'nothing on {topic} within {timeout_s} s'
        return received[0]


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
        caller = rclpy.create_node('callback_guard_test_client', context=context)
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
