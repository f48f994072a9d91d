"""A subscriber of the test process, in its own rclpy context, spun on a thread."""
from __future__ import annotations

import threading
from contextlib import contextmanager


@contextmanager
def received_messages(msg_type, topic: str, qos, name: str = 'topic_probe'):
    """Collect ``topic``'s messages while the block runs.

    Parameters
    ----------
    msg_type : rclpy message class
    topic : str
        Absolute topic name.
    qos : rclpy.qos.QoSProfile or int
        The subscription's QoS (an int: reliable, keep last that many).
    name : str
        The probe node's name.

    Yields
    ------
    list
        ``(time.monotonic() s, message)`` pairs, appended as they arrive.
    """
    import time

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(name, context=context)
    received = []
    node.create_subscription(msg_type, topic, lambda m: received.append((time.monotonic(), m)),
                             qos)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        yield received
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
