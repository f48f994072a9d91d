"""Service calls for the demo's command-line clients (tools/*_demo.py)."""
from __future__ import annotations

import sys
import time

import rclpy


def call(node, srv_type, name, request, timeout, resend_s=30.0):
    """Call a service and wait for its answer (raises RuntimeError on a time-out).

    A request unanswered after ``resend_s`` is sent once more (within ``timeout``): a reply
    to a request made just after discovery can be lost (ros2/ros2#1017).
    """
    client = node.create_client(srv_type, name)
    if not client.wait_for_service(timeout_sec=timeout):
        raise RuntimeError(f'service {name} did not appear within {timeout:g} s')
    deadline = time.monotonic() + timeout
    while True:
        future = client.call_async(request)
        wait = min(resend_s, deadline - time.monotonic())
        rclpy.spin_until_future_complete(node, future, timeout_sec=max(wait, 0.0))
        if future.done():
            return future.result()
        client.remove_pending_request(future)
        if time.monotonic() >= deadline - 1e-3:
            raise RuntimeError(f'service {name} did not answer within {timeout:g} s')


def call_once(node_name, srv_type, name, request, timeout):
    """Start rclpy and a node ``node_name``, make one :func:`call`, and shut down again."""
    rclpy.init()
    node = rclpy.create_node(node_name)
    try:
        return call(node, srv_type, name, request, timeout)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def ask(node_name, srv_type, name, request, timeout):
    """:func:`call_once`, printing the answer's message; the answer, or None if it failed.

    A missing service or a time-out is printed to stderr; a refusal
    (``success=False``) is printed with its message like any answer.
    """
    try:
        answer = call_once(node_name, srv_type, name, request, timeout)
    except RuntimeError as exc:
        print(f'{node_name}: {exc}', file=sys.stderr)
        return None
    print(f'{name.lstrip("/")}: {answer.message}', flush=True)
    return answer if answer.success else None
